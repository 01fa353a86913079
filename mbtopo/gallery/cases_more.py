"""Gallery cases 5-10: hand-made topologies (Figs. 15-24) and the automatic pipeline (future work)."""

from __future__ import annotations

from typing import Any

from ..constants import GALLERY_SAME_COST_REL
from ..errors import MbtopoError
from ..process import Weights
from .record import process_run
from .registry import Context, case
from .shapes import cavity, high_lift_30p30n, marine_hull, nozzle_plume, williams

def _improvement_case(ctx: Context, topo: Any, n: int, what: str, paper: str,
                      view: tuple[float, float, float, float] | None = None) -> dict[str, Any]:
    runs = []
    for method in ("random", "lbfgs"):
        rec, _ = process_run(topo, Weights(), method, n, ctx.out, method, f"{what}, {method}", figures=ctx.figures,
                             view=view)
        runs.append(rec)
    r = runs[0]
    b, a = r["angles_before"], r["angles_after"]
    improves = a["mean_abs_dev"] < b["mean_abs_dev"] and r["after"]["total"] < r["before"]["total"]
    para = (f"{paper} Here ({topo.n_blocks} blocks, p = {topo.p}, random, N = {n}) C_t falls from "
            f"{r['before']['total']:.4g} to {r['after']['total']:.4g} (L-BFGS: {runs[1]['after']['total']:.4g}); the "
            f"mean |angle - 90| goes from {b['mean_abs_dev']:.2f} to {a['mean_abs_dev']:.2f} degrees and the worst "
            f"from {b['max_abs_dev']:.1f} to {a['max_abs_dev']:.1f}; {r['crossings']} crossings. The corner angles "
            f"{'improve on average' if improves else 'do not improve on average'}.")
    return {"runs": runs, "measures": {"mean_abs_dev_before": b["mean_abs_dev"], "mean_abs_dev_after": a["mean_abs_dev"]},
            "claim": "C_t falls and the mean corner angle moves towards 90 degrees", "holds": bool(improves),
            "paragraph": para}


@case("nozzle", "Nozzle and plume", "Fig. 15")
def nozzle(ctx: Context) -> dict[str, Any]:
    return _improvement_case(ctx, nozzle_plume(p=10), ctx.n(15_000), "nozzle and plume",
                             "The paper's Fig. 15 processes a hand-made nozzle-and-plume topology; ours is a 5-block "
                             "convergent nozzle (upper half) with its plume in a box (mbtopo.gallery.shapes.nozzle_plume).")


@case("cavity", "Cavity: right-angled leading edge, radiused trailing edge", "Fig. 16")
def cavity_case(ctx: Context) -> dict[str, Any]:
    return _improvement_case(ctx, cavity(p=10), ctx.n(20_000), "cavity",
                             "The paper's Fig. 16 processes a cavity with a sharp leading edge and a radiused "
                             "trailing edge; ours is a 6-block version with one free vertex in the mouth.",
                             view=(0.0, -1.2, 6.0, 2.0))


@case("high_lift", "Multi-element high-lift: 30P-30N", "Figs. 17-18")
def high_lift(ctx: Context) -> dict[str, Any]:
    topo = high_lift_30p30n(p=30)
    return _improvement_case(ctx, topo, ctx.n(20_000), "30P-30N",
                             "The paper's Figs. 17-18 process BAe's 81-block hand-made grid of a multi-element "
                             f"aerofoil; ours is a hand-made {topo.n_blocks}-block C/H-type start round the 30P-30N "
                             "section (mbtopo.gallery.shapes.high_lift_30p30n).", view=(-0.2, -0.4, 1.3, 0.3))


@case("marine", "Marine: hull section at a free surface", "Figs. 19-20")
def marine(ctx: Context) -> dict[str, Any]:
    return _improvement_case(ctx, marine_hull(p=10), ctx.n(40_000), "hull at a free surface",
                             "The paper's Figs. 19-20 start from a coarse straight-sided topology round a hull; ours "
                             "is a 6-block one round a U-shaped section piercing the free surface (the box top).")


@case("williams", "Two-element Williams geometry: starts A and B", "Figs. 21-24")
def williams_case(ctx: Context) -> dict[str, Any]:
    n = ctx.n(15_000)
    runs, final = [], {}
    for variant in ("A", "B"):
        topo = williams(variant, p=10)
        for method in ("random", "anneal", "lbfgs"):
            rec, _ = process_run(topo, Weights(), method, n, ctx.out, f"{variant}_{method}", f"start {variant}, {method}",
                                 figures=ctx.figures, view=(-0.5, -0.8, 2.0, 0.8))
            rec["variant"] = variant
            final[(variant, method)] = rec["after"]["total"]
            runs.append(rec)
    rel = {m: abs(final[("A", m)] - final[("B", m)]) / min(final[("A", m)], final[("B", m)])
           for m in ("random", "anneal", "lbfgs")}
    same = {m: r < GALLERY_SAME_COST_REL for m, r in rel.items()}
    valid = all(r["crossings"] == 0 for r in runs)
    best = min(final, key=final.get)
    para = ("The paper processes two different coarse starts (A, B) of the Williams two-element case and compares "
            "the results. Final C_t (A / B): " +
            "; ".join(f"{m} {final[('A', m)]:.4g} / {final[('B', m)]:.4g} ({rel[m]:.0%} apart, "
                      f"{'same' if same[m] else 'not the same'} within {GALLERY_SAME_COST_REL:.0%})" for m in rel) +
            f". Lowest: start {best[0]} with {best[1]}. All results free of crossings: {'yes' if valid else 'no'}. "
            "A and B share their 12-block connectivity; A's slot-inlet curve leaves both walls along their normals, "
            "B is straight-sided, with an irregularly shaped block at the flap leading edge, and starts its far-field "
            "and free vertices elsewhere (mbtopo.gallery.shapes.williams).")
    return {"runs": runs, "measures": {"final": {f"{v}_{m}": c for (v, m), c in final.items()}, "rel_diff": rel,
                                       "same_cost": same, "valid": valid},
            "claim": "A and B both process to valid topologies; same cost reported per method", "holds": valid,
            "paragraph": para}


@case("auto_pipeline", "Future work: 30P-30N from geometry alone", "§ future work")
def auto_pipeline(ctx: Context) -> dict[str, Any]:
    from ..pipeline import load_case, run_case

    spec = load_case(_auto_case_file())
    if ctx.quick:
        spec["process"]["trials_per_curve"] = ctx.n(spec["process"].get("trials_per_curve", 20_000))
        spec["grid"]["max_cells"] = min(spec["grid"].get("max_cells", 20_000), 4000)
    try:
        summary = run_case(spec, ctx.out, progress=False, echo=lambda *a: None)
    except MbtopoError as exc:
        return {"status": f"failed: {exc}", "runs": [], "measures": {}, "claim": "pipeline runs", "holds": False,
                "paragraph": f"The pipeline failed: {exc}"}
    return {"runs": [], "measures": summary, "claim": "pipeline runs end to end", "holds": True,
            "paragraph": f"Geometry to export ran end to end: {summary.get('n_blocks')} blocks, "
                         f"{summary.get('n_cells')} cells, files in this folder."}


def _auto_case_file() -> Any:
    from pathlib import Path

    return Path(__file__).resolve().parents[2] / "examples" / "cases" / "auto_30p30n.toml"

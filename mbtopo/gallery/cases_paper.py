"""Gallery cases 1-4: the paper's verification cases (Figs. 9-14)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..constants import GALLERY_EFFECT_REL, GALLERY_MONOTONE_TOL_DEG
from ..process import Weights
from ..topology import examples
from .record import process_run, vertex_corner_degrees
from .registry import Context, case, monotone
from .shapes import two_block_at

KV_SWEEP = [0.0, 1e-4, 1e-3, 1e-2]
KE_SWEEP = [0.0, 1e-4, 1e-3, 1e-2]


def _end_dev(res: Any, vertices: tuple[int, ...]) -> float:
    d = [np.abs(vertex_corner_degrees(res.final, res.topology, v) - 90.0) for v in vertices]
    return float(np.concatenate(d).max())


@case("two_block_kv", "Two blocks sharing an edge: k_v sweep", "Fig. 9")
def two_block_kv(ctx: Context) -> dict[str, Any]:
    n = ctx.n(15_000)
    runs, measures = [], {}
    for method in ("random", "lbfgs"):
        devs = []
        for kv in KV_SWEEP:
            rec, res = process_run(examples.two_block_shape(p=10), Weights(kv=kv, ks=1.0, ke=0.001), method, n,
                                   ctx.out, f"{method}_kv{kv:g}", f"{method}, k_v = {kv:g}", figures=ctx.figures)
            rec["end_angle_max_dev_deg"] = _end_dev(res, (1, 4))
            devs.append(rec["end_angle_max_dev_deg"])
            runs.append(rec)
        measures[method] = {"kv": KV_SWEEP, "end_angle_max_dev_deg": devs,
                            "monotone": monotone(devs, increasing=False, tol=GALLERY_MONOTONE_TOL_DEG)}
    r = measures["random"]
    holds = bool(r["monotone"] and r["end_angle_max_dev_deg"][-1] < r["end_angle_max_dev_deg"][0])
    devs_txt = ", ".join(f"{d:.2f}" for d in r["end_angle_max_dev_deg"])
    lb = measures["lbfgs"]
    para = (f"The paper's Fig. 9 shows the common edge meeting the walls more nearly at right angles as k_v "
            f"grows. Here (random, N = {n}) the largest deviation from 90 degrees of the corner angles at the "
            f"edge's ends is {devs_txt} degrees for k_v = {', '.join(f'{k:g}' for k in KV_SWEEP)}: the sweep "
            f"{'is' if r['monotone'] else 'is not'} monotone (slack {GALLERY_MONOTONE_TOL_DEG} degrees)"
            f"{', so the paper’s trend reproduces' if holds else ', so the paper’s trend does not reproduce here'}. "
            f"L-BFGS gives {', '.join(f'{d:.2f}' for d in lb['end_angle_max_dev_deg'])} degrees "
            f"({'monotone' if lb['monotone'] else 'not monotone'}).")
    return {"runs": runs, "measures": measures, "claim": "end-angle deviation falls monotonically with k_v",
            "holds": holds, "paragraph": para}


POSITIONS = [0.2, 0.6, 1.0, 1.4, 1.8]


def _bulge(topo: Any, x0: float) -> float:
    c = [c for c in range(topo.n_curves) if topo.curve_kind(c) == "interior"][0]
    dx = topo.points_of(c)[:, 0] - x0
    return float(dx[np.argmax(np.abs(dx))])


@case("shape_following", "Shape following: the common edge started at several positions", "Fig. 10")
def shape_following(ctx: Context) -> dict[str, Any]:
    n = ctx.n(15_000)
    runs, bulges = [], []
    for x0 in POSITIONS:
        rec, res = process_run(two_block_at(x0, p=10), Weights(), "random", n, ctx.out, f"x0_{x0:g}",
                               f"common edge started at x = {x0:g}", figures=ctx.figures)
        rec["bulge"] = _bulge(res.topology, x0)
        bulges.append(rec["bulge"])
        runs.append(rec)
    mono = monotone(bulges, increasing=True)
    holds = bool(mono and bulges[-1] > bulges[0])
    para = (f"Fig. 10 of the paper shows the processed common edge taking more of the curved wall's shape the "
            f"nearer it starts to it. Measured bulge (largest x-offset of the processed edge from its straight "
            f"start, towards the curved wall positive) for starts at x = {', '.join(f'{x:g}' for x in POSITIONS)}: "
            f"{', '.join(f'{b:.4f}' for b in bulges)}. The bulge {'grows monotonically' if mono else 'does not grow monotonically'} "
            f"with the position (straight wall at x = 0, curved wall bulging to x = 2.4).")
    return {"runs": runs, "measures": {"x0": POSITIONS, "bulge": bulges, "monotone": mono},
            "claim": "bulge grows monotonically towards the curved wall", "holds": holds, "paragraph": para}


@case("o8_ke", "Eight-block single aerofoil: k_e sweep", "Figs. 11-12")
def o8_ke(ctx: Context) -> dict[str, Any]:
    n = ctx.n(20_000)
    runs, radius, share = [], [], []
    c = np.array([0.5, 0.0])
    for ke in KE_SWEEP:
        w = Weights(kv=0.001, ks=1.0, ke=ke)
        rec, res = process_run(examples.o8_naca0012(p=20), w, "random", n, ctx.out, f"ke{ke:g}", f"k_e = {ke:g}",
                               figures=ctx.figures, view=(-2.0, -2.0, 3.0, 2.0))
        rec["ring_radius"] = float(np.hypot(*(res.topology.vertices[4:8] - c).T).mean())
        rec["ke_share"] = float(ke * res.final.ce / res.final.total) if res.final.total > 0 else 0.0
        radius.append(rec["ring_radius"])
        share.append(rec["ke_share"])
        runs.append(rec)
    rel = [abs(r - radius[0]) / radius[0] for r in radius]
    begins = next((k for k, e in zip(KE_SWEEP[1:], rel[1:]) if e > GALLERY_EFFECT_REL), None)
    dominates = share[-1] > 0.5
    reproduces = begins == 1e-3 and dominates
    para = (f"The paper reports that the k_e effect begins near 0.001 and dominates at 0.01. Here (random, N = {n}, "
            f"p = 20) the mean middle-ring radius is {', '.join(f'{r:.3f}' for r in radius)} for k_e = "
            f"{', '.join(f'{k:g}' for k in KE_SWEEP)}; the first k_e that moves it by more than "
            f"{GALLERY_EFFECT_REL:.0%} is {begins if begins is not None else 'none in the sweep'}, and k_e C_e is "
            f"{share[-1]:.0%} of C_t at k_e = 0.01. The paper's statement "
            f"{'reproduces' if reproduces else 'does not reproduce'} on this 8-block topology.")
    return {"runs": runs, "measures": {"ke": KE_SWEEP, "ring_radius": radius, "ke_share": share, "effect_begins": begins,
                                       "dominates_at_0.01": dominates, "reproduces": reproduces},
            "claim": "the k_e sweep is reported as measured", "holds": None, "paragraph": para}


@case("c3_te", "Three-block C-type: trailing-edge corners", "Figs. 13-14")
def c3_te(ctx: Context) -> dict[str, Any]:
    n = ctx.n(10_000)
    runs, te = [], {}
    t0 = examples.c3_naca0012(p=40, lean_deg=17.0)
    for method in ("random", "lbfgs"):
        rec, res = process_run(t0, Weights(), method, n, ctx.out, method, f"C3, TE lines leaning 17 deg, {method}",
                               figures=ctx.figures, view=(-1.0, -2.0, 4.0, 2.0))
        before = vertex_corner_degrees(res.initial, t0, 0)
        after = vertex_corner_degrees(res.final, res.topology, 0)
        rec["te_before_deg"], rec["te_after_deg"] = before.tolist(), after.tolist()
        te[method] = (float(np.abs(before - 90).max()), float(np.abs(after - 90).max()), after)
        runs.append(rec)
    b, a, ang = te["random"]
    holds = a < b
    para = (f"Figs. 13-14 of the paper show the trailing-edge corners of the C-type topology improving. Started "
            f"with the TE lines leaning 17 degrees aft (p = 40, random, N = {n}), the largest deviation from 90 "
            f"degrees at the trailing-edge vertex goes from {b:.1f} to {a:.1f} degrees (corners "
            f"{', '.join(f'{x:.1f}' for x in ang)}); L-BFGS: {te['lbfgs'][0]:.1f} to {te['lbfgs'][1]:.1f}. "
            f"The TE corners {'improve' if holds else 'do not improve'}.")
    return {"runs": runs, "measures": {m: {"te_max_dev_before": v[0], "te_max_dev_after": v[1]} for m, v in te.items()},
            "claim": "trailing-edge corner angles improve", "holds": bool(holds), "paragraph": para}

"""Issue 6 (a), measured: grid every gallery and automatic topology at a 1e-5 wall spacing.

``auto``: the nine cases of ``tests/test_autotopo_generate.py`` (``generate`` with its default
options; ``--o-layer`` and ``--cleanup`` for its other layouts), each as generated and after the processing of docs/automatic-topology.md (L-BFGS,
the paper's weights, sliding walls). ``gallery``: every topology the gallery starts from or
produces (``run_gallery(quick=True)``; ``--full`` for the paper's trial counts), collected by
wrapping ``mbtopo.gallery.record.process_run``. Each is gridded with
``mbtopo.grid.generate(wall_spacing=1e-5, max_cells=...)`` at 8000 and 20 000 cells and one
line is printed per grid: ``ok`` with the least corner Jacobian and sine, or the start of the
``GridError``, and the largest distance between coincident interface nodes over the grid's
extent (``UNMATCHED`` above 1e-12). ``--smoothing`` also compares each grid with its TFI grid (the same intervals,
before smoothing): the minimum Jacobian and scaled Jacobian (``quality``) must not fall and the
worst orthogonality must improve over the nodes the smoother moves, the overall worst may not
grow (where it stays, it must be at a node the smoother cannot move; until session 7 it could
grow at such a node), and the first-cell heights must be within 5 %
of the wall spacing; a line says what failed. Figures in
docs/grid.md ("Issue 6 Must show", sessions 5 and 6).
Run with ``python benchmarks/grid_validity_sweep.py auto|gallery`` (never by the tests).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import numpy as np  # noqa: E402

from mbtopo.errors import GridError  # noqa: E402
from mbtopo.grid import generate as grid  # noqa: E402
from mbtopo.grid.quality import corner_jacobians  # noqa: E402

CELLS = (8000, 20_000)


def _smoothing(topo, cells: int, g) -> str:
    """How the smoothed grid ``g`` compares with the TFI grid of the same intervals, by the
    rules of tests/test_grid_smooth_gallery.py: the minimum Jacobian and scaled Jacobian
    (``quality``) may not fall, the worst orthogonality (largest abs(angle - 90) at a node) over
    the nodes the smoother moves must fall, and the overall worst may not grow (where it stays it
    must be at a node the smoother cannot move); the first-cell height along every grid line leaving a
    wall must be within 5 % of the wall spacing."""
    from test_grid_smooth_gallery import _movable, _worst

    from mbtopo.grid import algebraic_grid, assign_intervals, quality
    from mbtopo.grid.walllayer import enforce_wall_spacing

    n = assign_intervals(topo, max_cells=cells, wall_spacing=1e-5)
    g0 = enforce_wall_spacing(algebraic_grid(topo, n, 1e-5), 1e-5)
    q0, q1 = quality(g0), quality(g)
    worse = [k for k in ("min_jacobian", "min_scaled_jacobian") if q1[k] < q0[k]]
    mov = _movable(g0)
    (m0, _), (m1, _) = _worst(g0, mov), _worst(g, mov)
    (w0, _), (w1, node) = _worst(g0), _worst(g)
    if not m1 < m0:
        worse.append("worst over the moved nodes")
    if w1 > w0 or (w1 == w0 and mov[node]):
        worse.append("overall worst grew" if w1 > w0 else "overall worst, at a moved node")
    h = (q1["min_wall_height"] / 1e-5, q1["max_wall_height"] / 1e-5)  # NaN without walls
    if h[0] < 0.95 or h[1] > 1.05:
        worse.append("wall spacing off by more than 5 %")
    return (f"; smoothing: min Jacobian {q0['min_jacobian']:.2e} -> {q1['min_jacobian']:.2e}, scaled "
            f"{q0['min_scaled_jacobian']:.2e} -> {q1['min_scaled_jacobian']:.2e}, worst orthogonality "
            f"over the moved nodes {m0:.3f} -> {m1:.3f}, overall {w0:.3f} -> {w1:.3f} deg"
            + (" (at a fixed node)" if w1 >= w0 else "")
            + ("" if h[0] != h[0] else f", first-cell heights {h[0]:.6f}-{h[1]:.6f} of 1e-5")
            + (f", WORSE: {', '.join(worse)}" if worse else ", none worse"))


def check(name: str, topo, smoothing: bool = False) -> int:
    """Grid ``topo`` at each of ``CELLS``; print one line each; the number that failed (folded
    or, with ``smoothing``, worse than its TFI grid)."""
    bad = 0
    for cells in CELLS:
        t0 = time.process_time()
        try:
            g = grid(topo, wall_spacing=1e-5, max_cells=cells)
            jac = [corner_jacobians(x) for x in g.blocks]
            r = (f"ok, least corner Jacobian {min(float(j.min()) for j, _ in jac):.2e}, "
                 f"sine {min(float(s.min()) for _, s in jac):.2e}")
            mis = g.interface_mismatch() / float(np.ptp(g.nodes(), axis=0).max())
            r += f", interfaces {mis:.1e}" + ("" if mis <= 1e-12 else " UNMATCHED")
            bad += mis > 1e-12
            if smoothing:
                r += _smoothing(topo, cells, g)
                bad += "WORSE" in r
        except GridError as exc:
            r, bad = f"FOLDED {str(exc)[:150]}", bad + 1
        print(f"{name} | {cells} | {r} | {time.process_time() - t0:.1f} s CPU", flush=True)
    return bad


def automatic(cleanup: str = "none", o_layer: bool = False) -> list[tuple[str, object]]:
    from autotopo_targets import process
    from test_autotopo_generate import CASES

    from mbtopo.topology import generate

    out = []
    for name in sorted(CASES):
        t = generate(CASES[name](), cleanup=cleanup, o_layer=o_layer)
        out += [(f"{name} generated", t), (f"{name} processed", process(t).topology)]
    return out


def gallery(quick: bool) -> list[tuple[str, object]]:
    import mbtopo.gallery.cases_more as cm
    import mbtopo.gallery.cases_paper as cp
    import mbtopo.gallery.record as rec
    from mbtopo.gallery.run import run_gallery

    kept: list[tuple[str, object]] = []
    seen: set[int] = set()
    orig = rec.process_run

    def keep(topology, weights, method, trials, out, stem, title, **kw):
        r, res = orig(topology, weights, method, trials, out, stem, title, **kw)
        if id(topology) not in seen:
            seen.add(id(topology))
            kept.append((f"{out.name}/{title}: start", topology))
        kept.append((f"{out.name}/{title}: {method}", res.topology))
        return r, res

    for m in (rec, cp, cm):
        m.process_run = keep  # type: ignore[attr-defined]
    try:
        with tempfile.TemporaryDirectory() as d:
            run_gallery(d, quick=quick)
    finally:
        for m in (rec, cp, cm):
            m.process_run = orig  # type: ignore[attr-defined]
    return kept


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=["auto", "gallery"])
    ap.add_argument("--full", action="store_true", help="the gallery with the paper's trial counts")
    ap.add_argument("--cleanup", default="none", choices=["none", "valence", "blocks"],
                    help="generate(cleanup=...) for the automatic topologies")
    ap.add_argument("--o-layer", action="store_true", help="generate(o_layer=True) for the automatic topologies")
    ap.add_argument("--smoothing", action="store_true",
                    help="also compare each grid with its TFI grid (Jacobians, worst orthogonality)")
    a = ap.parse_args()
    topos = automatic(a.cleanup, a.o_layer) if a.what == "auto" else gallery(quick=not a.full)
    bad = sum(check(name, t, a.smoothing) for name, t in topos)
    what = "valid and no worse than TFI" if a.smoothing else "valid"
    print(f"{len(topos) * len(CELLS) - bad} of {len(topos) * len(CELLS)} grids {what}")


if __name__ == "__main__":
    main()

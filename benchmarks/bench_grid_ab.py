"""Same-session A/B of the elliptic smoother: this tree against a git revision (docs/benchmarks.md,
"Grid generation").

Both versions of ``cpp/src/elliptic.cpp`` are compiled with the flags of the Release core library
(``-O3 -DNDEBUG -fno-math-errno``, no ``-march``) into a small C++ driver
(``bench_grid_ab_driver.cpp``) that runs ``mbtopo::smooth`` on a case written here: no Python in
the timed part, CPU time of the thread. Timing case: the 1001 x 1001 block of bench_grid.py
(998 001 free nodes, disturbed), 20 sweeps, omega 1, guard on and off; the two builds run
alternately so that both see the same load, and medians, bests and the median of the paired
ratios are printed. ``--check`` first compares the two builds' results (sweeps, rejected and
halved moves, a hash of every coordinate) on the gallery's grids as ``smooth_grid`` smooths them
(TFI at 8000 cells and wall spacing 1e-5, whole-line and first-layer anchors, 500 sweeps, omega
1.5; the Williams TFI grids are tangled) and on the disturbed block with the guard off.
``--scalar-lanes`` builds this tree's portable form (no vector extensions) instead.

Example::

    .venv/bin/python benchmarks/bench_grid_ab.py --base main --rounds 5 --check
"""

from __future__ import annotations

import argparse
import statistics
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from _common import ab_drivers, load_average, machine
from bench_grid import disturbed_case
from mbtopo import _core, constants
from mbtopo._atomic import atomic_write_bytes

ROOT = Path(__file__).resolve().parents[1]
DRIVER = Path(__file__).resolve().parent / "bench_grid_ab_driver.cpp"
FLAGS = ["-std=c++17", "-O3", "-DNDEBUG", "-fno-math-errno"]


def case_bytes(xy: np.ndarray, st: _core.Stencil, phi: np.ndarray | None, psi: np.ndarray | None,
               anchor: np.ndarray | None) -> bytes:
    """One smoothing call's inputs in the driver's format (anchor: per free node, or None).

    >>> xy = np.zeros((9, 2)); st = _core.Stencil(np.array([4]), np.arange(9)[np.arange(9) != 4][None])
    >>> len(case_bytes(xy, st, None, None, None)) == 8 * (4 + 18 + 1 + 8)
    True
    """
    free, nbr = np.asarray(st.free_nodes, "<i8"), np.asarray(st.nbr, "<i8")
    out = [struct.pack("<qqqq", len(xy), len(free), phi is not None, anchor is not None),
           np.ascontiguousarray(xy, "<f8").tobytes(), free.tobytes(), nbr.tobytes()]
    if phi is not None and psi is not None:
        out += [np.asarray(phi, "<f8").tobytes(), np.asarray(psi, "<f8").tobytes()]
    if anchor is not None:
        out.append(np.asarray(anchor, "<i8").tobytes())
    return b"".join(out)


def gallery_cases() -> dict[str, bytes]:
    """The gallery's TFI grids as smooth_grid passes them to the kernel (whole-line and first-layer
    anchors), in the driver's format."""
    from mbtopo.gallery import shapes
    from mbtopo.grid import algebraic_grid, assign_intervals
    from mbtopo.grid.smooth import wall_layer_anchors
    from mbtopo.grid.walllayer import enforce_wall_spacing
    from mbtopo.topology.examples import c3_naca0012, o8_naca0012, two_block_shape

    topos = {"o8": lambda: o8_naca0012(p=20), "c3": lambda: c3_naca0012(p=20), "two_block": lambda: two_block_shape(p=10),
             "nozzle": shapes.nozzle_plume, "cavity": shapes.cavity, "marine": shapes.marine_hull,
             "williams_A": lambda: shapes.williams("A"), "williams_B": lambda: shapes.williams("B")}
    out = {}
    for name, make in topos.items():
        t = make()
        g = enforce_wall_spacing(algebraic_grid(t, assign_intervals(t, max_cells=8000, wall_spacing=1e-5), 1e-5), 1e-5)
        fixed = np.zeros(g.n_nodes, dtype=np.uint8)
        fixed[g.boundary_nodes()] = 1
        xy = g.nodes()
        st = _core.build_stencil(np.ascontiguousarray(g.cells(), dtype=np.int64), g.n_nodes, fixed)
        phi, psi = _core.control_functions(xy, st, constants.CONTROL_CLIP)
        for layers in ("line", "first"):
            anchor = wall_layer_anchors(g, layers)
            anchor[fixed.astype(bool)] = -1
            out[f"{name}/{layers}"] = case_bytes(xy, st, phi, psi, anchor[np.asarray(st.free_nodes)])
    return out


def build(src: Path, exe: Path, extra: tuple[str, ...] = ()) -> None:
    """Compile the driver against the smoother under ``src`` (a tree with cpp/)."""
    cmd = ["g++", *FLAGS, *extra, f"-I{src / 'cpp' / 'include'}", f"-I{src / 'cpp' / 'src'}", "-o", str(exe), str(DRIVER),
           str(src / "cpp" / "src" / "elliptic.cpp")]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"bench_grid_ab: building the driver for {src} failed:\n{r.stderr[-2000:]}")


def run(exe: Path, case: Path, sweeps: int, omega: float, tol: float, guard: bool, repeats: int) -> tuple[list[float], str]:
    """CPU seconds of each repeat and the result line (sweeps, rejected, halved, ..., hash)."""
    out = subprocess.run([str(exe), str(case), str(sweeps), repr(omega), repr(tol), str(int(guard)), str(repeats)],
                         capture_output=True, text=True, check=True).stdout.splitlines()
    return [float(x) for x in out[0].split()[1:]], out[1]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default="main", help="git revision to compare against (default main)")
    ap.add_argument("--n", type=int, default=1001, help="nodes per side of the timing block (default 1001)")
    ap.add_argument("--sweeps", type=int, default=20)
    ap.add_argument("--rounds", type=int, default=5, help="alternations of the two builds (default 5)")
    ap.add_argument("--check", action="store_true", help="first compare the two builds' results")
    ap.add_argument("--scalar-lanes", action="store_true",
                    help="build this tree without vector extensions (-DMBTOPO_SCALAR_LANES, the portable form)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="mbtopo-grid-ab-") as tmp:
        work = Path(tmp)
        flags = ("-DMBTOPO_SCALAR_LANES",) if args.scalar_lanes else ()
        exes = ab_drivers(args.base, work, lambda src, exe, head: build(src, exe, flags if head else ()))
        xy, st, phi, psi = disturbed_case(args.n)
        bench = work / "block.bin"
        atomic_write_bytes(bench, case_bytes(xy, st, phi, psi, None))
        if args.check:
            differ, total = 0, 0
            checks = [(bench, args.sweeps, 1.0, 0.0, False, f"block {args.n} guard off")]
            for name, data in gallery_cases().items():
                f = work / (name.replace("/", "_") + ".bin")
                atomic_write_bytes(f, data)
                checks.append((f, 500, 1.5, constants.SMOOTH_TOL, True, name))
            for f, sw, om, tol, guard, label in checks:
                res = [run(e, f, sw, om, tol, guard, 1)[1] for e in exes.values()]
                total += 1
                if res[0] != res[1]:
                    differ += 1
                    print(f"differ: {label}: {res[0]} / {res[1]}")
            print(f"identical results: {total - differ} of {total} runs")
        load0 = load_average()
        times: dict[tuple[str, bool], list[float]] = {(k, g): [] for k in exes for g in (True, False)}
        lines: dict[str, str] = {}
        for _ in range(args.rounds):
            for guard in (True, False):
                for k, e in exes.items():
                    t, line = run(e, bench, args.sweeps, 1.0, 0.0, guard, 1)
                    times[(k, guard)] += t
                    if guard:
                        lines[k] = line
        work_updates = len(st.free_nodes) * args.sweeps
        print(f"{args.n} x {args.n} block, {len(st.free_nodes)} free nodes, {args.sweeps} sweeps, omega 1; {args.rounds} rounds; "
              f"{machine()}; load average {load0} -> {load_average()}")
        print("| build | guard | median M node updates/CPU-s | best | runs |\n|---|---|---|---|---|")
        for (k, g), t in times.items():
            print(f"| {k} | {'on' if g else 'off'} | {work_updates / statistics.median(t) / 1e6:.1f} | "
                  f"{work_updates / min(t) / 1e6:.1f} | {len(t)} |")
        for g in (True, False):
            tb, th = times[(args.base, g)], times[("this tree", g)]
            paired = statistics.median(b / h for b, h in zip(tb, th))
            print(f"guard {'on' if g else 'off'}: speed ratio this tree / {args.base}: of the medians "
                  f"{statistics.median(tb) / statistics.median(th):.3f}x, median of paired runs {paired:.3f}x")
        print(f"guard on, same result: {lines[args.base] == lines['this tree']} ({lines['this tree']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())

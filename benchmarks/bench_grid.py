"""Grid generation benchmark: elliptic smoothing sweeps on a 1-million-node grid and TFI.

Figures (medians of repeated runs, in one process):
- C++ Gauss-Seidel smoothing (control functions, inversion guard on and off), node updates/s;
- the same equations as one numpy-vectorised Jacobi sweep (the baseline), node updates/s;
- TFI of a 1001 x 1001 block.

Run:  .venv/bin/python benchmarks/bench_grid.py [--n 1001] [--repeat 5] [--sweeps 20]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from _common import cpu_model, median_cpu_wall
from mbtopo import _core
from mbtopo.constants import CONTROL_CLIP
from mbtopo.grid._reference import numpy_jacobi_sweep
from mbtopo.grid.distribution import cluster
from mbtopo.grid.tfi import tfi


def block_edges(n: int) -> tuple[np.ndarray, ...]:
    """A quarter annulus (r 1..10, wavy outer edge) clustered to 1e-4 at the inner wall.

    i runs outward along the radius, j counter-clockwise in angle: bottom (j = 0) is the x axis,
    top the y axis, left (i = 0) the inner arc and right the wavy outer arc.
    """
    r = 1.0 + 9.0 * cluster(n - 1, 1e-4)
    th = np.linspace(0.0, 0.5 * np.pi, n)
    bottom = np.column_stack([r, np.zeros(n)])
    top = np.column_stack([np.zeros(n), r])
    left = np.column_stack([np.cos(th), np.sin(th)])
    rr = 10.0 + 0.5 * np.sin(8 * th)
    right = np.column_stack([rr * np.cos(th), rr * np.sin(th)])
    return bottom, right, top, left


def mesh(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    b, r, t, l = block_edges(n)
    t0 = time.perf_counter()
    x = tfi(b, r, t, l)
    t_tfi = time.perf_counter() - t0
    ids = np.arange(n * n).reshape(n, n)
    cells = np.stack([ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:]], -1).reshape(-1, 4)
    fixed = np.ones(n * n, np.uint8)
    fixed[ids[1:-1, 1:-1].ravel()] = 0
    return x.reshape(-1, 2), cells, fixed, t_tfi


def disturbed_case(n: int) -> tuple[np.ndarray, _core.Stencil, np.ndarray, np.ndarray]:
    """The timing case: the n x n block's TFI nodes with the free nodes disturbed by 0.1 of the
    smallest spacing (so that every sweep does real work), its stencil and control functions."""
    xy, cells, fixed, _ = mesh(n)
    st = _core.build_stencil(cells, len(xy), fixed)
    phi, psi = _core.control_functions(xy, st, CONTROL_CLIP)
    rng = np.random.default_rng(0)
    xy0 = xy.copy()
    h = np.hypot(*np.diff(xy.reshape(n, n, 2), axis=1)[:, :, :].reshape(-1, 2).T).min()
    xy0[st.free_nodes] += 0.1 * h * rng.standard_normal((len(st.free_nodes), 2))
    return xy0, st, phi, psi


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1001, help="nodes per block side (default 1001)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--sweeps", type=int, default=20)
    a = ap.parse_args()
    n = a.n
    b, r, t, l = block_edges(n)
    t_tfi = median_cpu_wall(lambda: tfi(b, r, t, l), a.repeat)
    xy0, st, phi, psi = disturbed_case(n)
    m = len(st.free_nodes)
    rows = []
    for guard in (True, False):
        t = median_cpu_wall(lambda: _core.smooth(xy0, st, phi, psi, None, a.sweeps, 1.0, 0.0, guard), a.repeat)
        rows.append((f"C++ Gauss-Seidel, guard {'on ' if guard else 'off'}", m * a.sweeps, t))
    rows.append(("C++ Jacobi sweep", m, median_cpu_wall(lambda: _core.jacobi_sweep(xy0, st, phi, psi, 1.0), a.repeat)))
    free, nbr = st.free_nodes, st.nbr
    t_np = median_cpu_wall(lambda: numpy_jacobi_sweep(xy0, free, nbr, phi, psi, 1.0), a.repeat)
    rows.append(("numpy Jacobi sweep (baseline)", m, t_np))
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = float("nan")
    print(f"machine: {cpu_model()}, nproc {os.cpu_count()}, load average {load:.2f}, "
          f"Python {platform.python_version()}, {_core.compiler()} {_core.build_type()}")
    print(f"grid: {n} x {n} = {n * n} nodes, {m} free; {a.sweeps} sweeps per smoothing call; "
          f"medians of {a.repeat}")
    print(f"{'kernel':32s} {'M updates/s (CPU time)':>24s} {'M updates/s (wall)':>20s}")
    for name, work, (cpu, wall) in rows:
        print(f"{name:32s} {work / cpu / 1e6:24.1f} {work / wall / 1e6:20.1f}")
    gs = rows[0][1] / rows[0][2][0]
    print(f"speed-up of C++ Gauss-Seidel (guard on) over the numpy Jacobi sweep: "
          f"{gs / (m / t_np[0]):.1f}x (CPU time)")
    print(f"TFI of the {n} x {n} block: {t_tfi[0] * 1e3:.1f} ms CPU, {t_tfi[1] * 1e3:.1f} ms wall")


if __name__ == "__main__":
    main()

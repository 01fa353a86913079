"""Grid generation benchmark: elliptic smoothing sweeps on a 1-million-node grid and TFI.

Figures (medians of repeated runs, in one process):
- C++ Gauss-Seidel smoothing (control functions, inversion guard on and off), node updates/s;
- the same equations as one numpy-vectorised Jacobi sweep (the baseline), node updates/s;
- TFI of a 1001 x 1001 block.

Run:  .venv/bin/python benchmarks/bench_grid.py [--n 1001] [--repeat 5] [--sweeps 5]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np

from mbtopo import _core
from mbtopo.constants import CONTROL_CLIP
from mbtopo.grid._reference import numpy_jacobi_sweep
from mbtopo.grid.distribution import cluster
from mbtopo.grid.tfi import tfi


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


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


def median_time(fn, repeat: int) -> float:  # type: ignore[no-untyped-def]
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1001, help="nodes per block side (default 1001)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--sweeps", type=int, default=5)
    a = ap.parse_args()
    n = a.n
    xy, cells, fixed, _ = mesh(n)
    t_tfi = statistics.median(mesh(n)[3] for _ in range(a.repeat))
    st = _core.build_stencil(cells, len(xy), fixed)
    phi, psi = _core.control_functions(xy, st, CONTROL_CLIP)
    m = len(st.free_nodes)
    rng = np.random.default_rng(0)
    # disturb the free nodes a little so that every sweep does real work
    xy0 = xy.copy()
    h = np.hypot(*np.diff(xy.reshape(n, n, 2), axis=1)[:, :, :].reshape(-1, 2).T).min()
    xy0[st.free_nodes] += 0.1 * h * rng.standard_normal((m, 2))
    out = {}
    for guard in (True, False):
        t = median_time(lambda: _core.smooth(xy0, st, phi, psi, None, a.sweeps, 1.0, 0.0, guard), a.repeat)
        out[f"gs_guard_{guard}"] = m * a.sweeps / t
    t_cj = median_time(lambda: _core.jacobi_sweep(xy0, st, phi, psi, 1.0), a.repeat)
    free, nbr = st.free_nodes, st.nbr
    t_np = median_time(lambda: numpy_jacobi_sweep(xy0, free, nbr, phi, psi, 1.0), a.repeat)
    print(f"machine: {cpu_model()}, nproc {os.cpu_count()}, Python {platform.python_version()}, "
          f"{_core.compiler()} {_core.build_type()}")
    print(f"grid: {n} x {n} = {n * n} nodes, {m} free; {a.sweeps} sweeps; medians of {a.repeat}")
    print(f"C++ Gauss-Seidel, guard on : {out['gs_guard_True'] / 1e6:8.1f} M node updates/s")
    print(f"C++ Gauss-Seidel, guard off: {out['gs_guard_False'] / 1e6:8.1f} M node updates/s")
    print(f"C++ Jacobi sweep           : {m / t_cj / 1e6:8.1f} M node updates/s")
    print(f"numpy Jacobi sweep (base)  : {m / t_np / 1e6:8.1f} M node updates/s")
    print(f"speed-up of C++ GS (guard on) over numpy Jacobi: {out['gs_guard_True'] / (m / t_np):.1f}x")
    print(f"TFI of the {n} x {n} block: {t_tfi * 1e3:.1f} ms")


if __name__ == "__main__":
    main()

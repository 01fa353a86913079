"""Benchmark of topology processing (docs/benchmarks.md, "Topology processing").

Case: a 9 x 9 structured patch (81 blocks, 180 curves, 144 interior, 64 free vertices), p = 30.
Measures, in one run:
  - random search: trial moves per second at N = 20,000 per curve, and the cost it reaches;
  - L-BFGS: the time it takes to reach that cost (outer iterations swept 1..10);
  - the numpy reference doing the same kind of random trials with full re-evaluation
    (trials per second), and the kernel's speed-up over it.
Medians of repeats. Run with ``make bench`` (never by the tests); it rewrites its section of docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from _common import load_average, machine, write_section
from mbtopo.process import Weights, optimise, reference_cost
from mbtopo.process.cases import patch

ROOT = Path(__file__).resolve().parents[1]
SECTION = "## Topology processing"

def numpy_random_trials(topo, w: Weights, n: int, seed: int) -> float:
    """Trials per second of random section/point moves along normals, each judged by a full
    numpy re-evaluation (a-bar, b-bar frozen), accepted if C_t falls."""
    a = topo.kernel_arrays()
    ref0 = reference_cost(a, w)
    ab, bb = ref0["abar"], ref0["bbar"]
    pts = a["points"]
    p = pts.shape[1]
    interior = np.flatnonzero(a["curve_interior"])
    rng = np.random.default_rng(seed)
    c_now = ref0["total"]
    t0 = time.perf_counter()
    for _ in range(n):
        c = int(rng.choice(interior))
        q = pts[c]
        tang = q[2:] - q[:-2]
        nrm = np.column_stack([-tang[:, 1], tang[:, 0]]) / np.linalg.norm(tang, axis=1)[:, None]
        h = np.linalg.norm(np.diff(q, axis=0), axis=1).mean()
        jc, hw = int(rng.integers(1, p - 1)), int(rng.integers(1, p // 2 + 1))
        j = np.arange(max(1, jc - hw), min(p - 2, jc + hw) + 1)
        wt = np.cos(np.pi * (j - jc) / (2 * (hw + 1))) ** 2
        old = q[j].copy()
        q[j] += (0.05 * h * rng.uniform(-1, 1)) * wt[:, None] * nrm[j - 1]
        c_new = reference_cost(a, w, abar=ab, bbar=bb)["total"]
        if c_new < c_now:
            c_now = c_new
        else:
            q[j] = old
    return n / (time.perf_counter() - t0)

def run(repeats: int, n_per_curve: int, numpy_trials: int) -> dict[str, float]:
    topo = patch(9, 9, p=30, seed=0)
    w = Weights()
    rate, cpu_rate, secs, costs = [], [], [], []
    for r in range(repeats):
        res = optimise(topo, w, method="random", seed=r, trials_per_curve=n_per_curve, early_stop=False)
        cpu_rate.append(res.trials / res.cpu_seconds)  # the kernel call only, as res.seconds
        rate.append(res.trials / res.seconds)
        secs.append(res.seconds)
        costs.append(res.final.total)
    target = statistics.median(costs)
    reach, lb_cost, lb_secs = float("nan"), float("nan"), float("nan")
    for outer in range(1, 11):
        times = []
        for _ in range(repeats):
            res = optimise(topo, w, method="lbfgs", outer_iterations=outer)
            times.append(res.seconds)
        lb_cost, lb_secs = res.final.total, statistics.median(times)
        if lb_cost <= target:
            reach = lb_secs
            break
    np_rate = statistics.median(numpy_random_trials(topo, w, numpy_trials, seed=s) for s in range(repeats))
    return {"initial": optimise(topo, w, outer_iterations=1).initial.total, "random_rate": statistics.median(rate),
            "random_seconds": statistics.median(secs),
            "random_cpu_rate": statistics.median(cpu_rate), "random_cost": target, "lbfgs_reach": reach,
            "lbfgs_cost": lb_cost, "lbfgs_seconds": lb_secs, "numpy_rate": np_rate,
            "trials": 144 * n_per_curve}

def markdown(f: dict[str, float], command: str) -> str:
    reach = (f"{f['lbfgs_reach']:.2f} s" if np.isfinite(f["lbfgs_reach"])
             else f"not reached in 10 outer iterations (best {f['lbfgs_cost']:.5g} in {f['lbfgs_seconds']:.2f} s)")
    return "\n".join([
        SECTION, "",
        "Case: `mbtopo.process.cases.patch(9, 9, p=30)`: 81 blocks, 180 curves (144 interior), 64 free "
        "vertices, p = 30; default weights (k_v = k_e = 0.001, k_s = 1, radians). Medians of repeats, one core.",
        "",
        "| figure | value |", "|---|---|",
        f"| initial C_t | {f['initial']:.5g} |",
        f"| random search, N = 20,000 per curve ({f['trials']:,} trials): time | {f['random_seconds']:.2f} s |",
        f"| random search: trial moves per second, wall clock (target >= 2 million) | {f['random_rate'] / 1e6:.3f} million/s |",
        f"| random search: trial moves per CPU-second (calling thread, kernel call) | {f['random_cpu_rate'] / 1e6:.3f} million/s |",
        f"| random search: final C_t (a-bar, b-bar on the final shape) | {f['random_cost']:.5g} |",
        f"| L-BFGS: time to reach that C_t | {reach} |",
        f"| numpy reference, same kind of random trials with full re-evaluation | {f['numpy_rate']:.0f} trials/s |",
        f"| kernel / numpy reference trial rate | {f['random_rate'] / f['numpy_rate']:.0f}x |",
        "",
        "The trial rate includes the refreshes (every 100 accepted moves: re-spacing of the curves moved "
        "since the last refresh, checked like a move, a-bar/b-bar, full re-evaluation). Both rates time the kernel call "
        "only (`Result.seconds`, `Result.cpu_seconds`: wall clock and the calling thread's CPU time; the kernel is "
        "single-threaded and runs in that thread). On this shared machine the CPU-time rate is the one to read. "
        "What the time goes to: the next section.",
        "",
        f"Command: `{command}` (`make bench` runs it with the defaults)  ", f"Machine: {machine()}  ", f"Load average when run: {load_average()}", ""])

def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--trials-per-curve", type=int, default=20_000)
    ap.add_argument("--numpy-trials", type=int, default=200)
    ap.add_argument("--no-write-docs", dest="write_docs", action="store_false",
                    help=f"only print; by default '{SECTION}' in docs/benchmarks.md is updated")
    args = ap.parse_args(argv)
    figures = run(args.repeats, args.trials_per_curve, args.numpy_trials)
    given = sys.argv[1:] if argv is None else argv
    text = markdown(figures, " ".join([".venv/bin/python benchmarks/bench_process.py", *given]))
    print(text)
    if args.write_docs:
        write_section(SECTION, text)
    return 0

if __name__ == "__main__":
    sys.exit(main())

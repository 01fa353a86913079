"""Benchmark of the automatic topology (docs/benchmarks.md, "Automatic topology").

Case: 30P-30N (raw files of tests/data/30p30n) in a ``box:20`` far field, from the files to a
processed topology: read + medial axis + ``generate`` (p given), then ``optimise`` (L-BFGS) with
a wall-time budget (``--budget`` seconds; the run is stopped there and reported as
``interrupted`` if it has not converged). One core (the kernels are single-threaded); wall and
CPU seconds (``time.process_time``) are both reported. ``--old-rule`` processes with
``early_stop=False`` (L-BFGS to its standstill or iteration caps, the rule before the
convergence test).
Run with ``python benchmarks/bench_autotopo.py`` (never by the tests); ``--write`` appends or
rewrites its section of docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from _common import machine, write_section
from mbtopo.geometry import Domain
from mbtopo.process import Weights, optimise
from mbtopo.topology import generate

ROOT = Path(__file__).resolve().parents[1]
SECTION = "## Automatic topology"
FILES = [ROOT / "tests" / "data" / "30p30n" / f"30P-30N-{n}-raw.dat" for n in ("Slat", "Main", "Flap")]


def run(p: int, budget: float, early_stop: bool = True) -> dict:
    t0, c0 = time.perf_counter(), time.process_time()
    dom = Domain.from_files(FILES, "box:20")
    t1 = time.perf_counter()
    topo = generate(dom, p=p)
    t2, c2 = time.perf_counter(), time.process_time()

    def stop(trials: int, accepted: int, cost: float) -> bool:
        return time.perf_counter() - t2 < budget

    res = optimise(topo, Weights(), method="lbfgs", progress=stop, early_stop=early_stop)
    t3, c3 = time.perf_counter(), time.process_time()
    return {"p": p, "blocks": topo.n_blocks, "read": t1 - t0, "generate": t2 - t1, "process": t3 - t2,
            "total": t3 - t0, "status": res.status, "c0": res.initial.total, "c1": res.final.total,
            "cpu_before": c2 - c0, "cpu_process": c3 - c2, "cpu_total": c3 - c0, "iterations": res.trials,
            "early_stop": early_stop}


def section(r: dict, cmd: str) -> str:
    return (f"{SECTION}\n\n"
            f"30P-30N (raw files, box:20), files to processed topology, p = {r['p']}, one process.\n"
            f"Command: `{cmd}`. Machine: {machine()}.\n\n"
            "| blocks | read | generate | processing (L-BFGS) | total | CPU s: read + generate, processing, total "
            "| L-BFGS iterations | status | C_t before -> after |\n"
            "|---|---|---|---|---|---|---|---|---|\n"
            f"| {r['blocks']} | {r['read']:.2f} s | {r['generate']:.2f} s | {r['process']:.1f} s | {r['total']:.1f} s "
            f"| {r['cpu_before']:.2f}, {r['cpu_process']:.1f}, {r['cpu_total']:.1f} | {r['iterations']} "
            f"| {r['status']} | {r['c0']:.3f} -> {r['c1']:.3f} |\n\n"
            "Target: < 2 s in total. "
            + ("Met.\n" if r["cpu_total"] < 2.0 and r["status"] == "converged" else "**Not met** (figures above).\n"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-p", type=int, default=30)
    ap.add_argument("--budget", type=float, default=120.0, help="processing wall-time budget, seconds")
    ap.add_argument("--write", action="store_true", help="write the section of docs/benchmarks.md")
    ap.add_argument("--old-rule", action="store_true", help="process with early_stop=False")
    a = ap.parse_args()
    r = run(a.p, a.budget, early_stop=not a.old_rule)
    cmd = f"python benchmarks/bench_autotopo.py -p {a.p} --budget {a.budget:g}" + (" --old-rule" if a.old_rule else "")
    text = section(r, cmd)
    print(text)
    if a.write:
        write_section(SECTION, text)


if __name__ == "__main__":
    main()

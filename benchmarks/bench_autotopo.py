"""Benchmark of the automatic topology (docs/benchmarks.md, "Automatic topology").

Case: 30P-30N (raw files of tests/data/30p30n) in a ``box:20`` far field, from the files to a
processed topology: read + medial axis + ``generate`` (p given), then ``optimise`` (L-BFGS, the
paper's weights, sliding walls: the processing of issue 5's targets) with a wall-time budget
(``--budget`` seconds; the run is stopped there and reported as ``interrupted`` if it has not
converged). Two rows: L-BFGS with its default iteration cap (10 outer x 400 inner) and a quick
run of ``--quick`` iterations (default 1 x 100); each row also says whether the processed
topology meets issue 5's targets (valid, C_t lower, every corner at a non-singular vertex in
[30, 150] deg, mean abs(theta - 90) at 4-valent vertices under 10 deg; tests/autotopo_targets.py).
One core (the kernels are single-threaded); wall and CPU seconds (``time.process_time``) are
both reported. ``--old-rule`` processes with ``early_stop=False`` (L-BFGS to its standstill or
iteration caps, the rule before the convergence test).
Run with ``python benchmarks/bench_autotopo.py`` (never by the tests); ``--write`` appends or
rewrites its section of docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from _common import machine, write_section
from mbtopo.geometry import Domain
from mbtopo.process import Weights, optimise
from mbtopo.topology import generate

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from autotopo_targets import CORNER_RANGE, MEAN_DEV_MAX, corner_figures  # noqa: E402

SECTION = "## Automatic topology"
FILES = [ROOT / "tests" / "data" / "30p30n" / f"30P-30N-{n}-raw.dat" for n in ("Slat", "Main", "Flap")]


def run(p: int, budget: float, early_stop: bool = True, outer: int = 10, inner: int = 400) -> dict:
    t0, c0 = time.perf_counter(), time.process_time()
    dom = Domain.from_files(FILES, "box:20")
    t1 = time.perf_counter()
    topo = generate(dom, p=p)
    t2, c2 = time.perf_counter(), time.process_time()

    def stop(trials: int, accepted: int, cost: float) -> bool:
        return time.perf_counter() - t2 < budget

    res = optimise(topo, Weights(), method="lbfgs", progress=stop, early_stop=early_stop, slide_boundary=True,
                   outer_iterations=outer, inner_iterations=inner)
    t3, c3 = time.perf_counter(), time.process_time()
    f = corner_figures(res.topology)
    met = (not res.topology.errors() and res.final.total < res.initial.total and f["outside"] == 0
           and f["mean4"] < MEAN_DEV_MAX)
    return {"p": p, "blocks": topo.n_blocks, "read": t1 - t0, "generate": t2 - t1, "process": t3 - t2,
            "total": t3 - t0, "status": res.status, "c0": res.initial.total, "c1": res.final.total,
            "cpu_before": c2 - c0, "cpu_process": c3 - c2, "cpu_total": c3 - c0, "iterations": res.trials,
            "early_stop": early_stop, "cap": f"{outer} x {inner}", "corners": f, "targets": met}


def _row(r: dict) -> str:
    f = r["corners"]
    return (f"| {r['cap']} | {r['blocks']} | {r['read']:.2f} s | {r['generate']:.2f} s | {r['process']:.1f} s "
            f"| {r['total']:.1f} s | {r['cpu_before']:.2f}, {r['cpu_process']:.2f}, {r['cpu_total']:.2f} "
            f"| {r['iterations']} | {r['status']} | {r['c0']:.3f} -> {r['c1']:.3f} "
            f"| {f['min']:.1f} / {f['max']:.1f} / {f['outside']} / {f['mean4']:.2f} | {'yes' if r['targets'] else 'no'} |\n")


def section(rows: list[dict], cmd: str) -> str:
    lo, hi = CORNER_RANGE
    out = (f"{SECTION}\n\n"
           f"30P-30N (raw files, box:20), files to processed topology, p = {rows[0]['p']}, one process.\n"
           f"Command: `{cmd}`. Machine: {machine()}.\n\n"
           "| L-BFGS iterations (outer x inner) | blocks | read | generate | processing (L-BFGS) | total "
           "| CPU s: read + generate, processing, total | iterations run | status | C_t before -> after "
           f"| corners: min / max / outside [{lo:g}, {hi:g}] / mean abs(theta - 90) | issue 5 targets met |\n"
           "|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    for r in rows:
        out += _row(r)
    out += "\nTarget: < 2 s CPU in total. "
    for r in rows:
        ok = r["cpu_total"] < 2.0
        out += f"{r['cap']}: {r['cpu_total']:.2f} s CPU, {'under' if ok else 'over'} 2 s. "
    return out + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-p", type=int, default=20, help="points per curve (20: generate's default)")
    ap.add_argument("--budget", type=float, default=200.0, help="processing wall-time budget, seconds")
    ap.add_argument("--quick", default="1x100", metavar="OUTERxINNER", help="the quick run's L-BFGS iterations")
    ap.add_argument("--write", action="store_true", help="write the section of docs/benchmarks.md")
    ap.add_argument("--old-rule", action="store_true", help="process with early_stop=False")
    a = ap.parse_args()
    qo, qi = (int(v) for v in a.quick.lower().split("x"))
    rows = [run(a.p, a.budget, early_stop=not a.old_rule), run(a.p, a.budget, not a.old_rule, qo, qi)]
    cmd = (f"python benchmarks/bench_autotopo.py -p {a.p} --budget {a.budget:g} --quick {a.quick}"
           + (" --old-rule" if a.old_rule else ""))
    text = section(rows, cmd)
    print(text)
    if a.write:
        write_section(SECTION, text)


if __name__ == "__main__":
    main()

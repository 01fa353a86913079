"""Sweep throughput and topology reuse: 100 NLR 7301 + flap variants (issue 9).

A 10 x 10 grid of flap deflections and gaps round the measured configuration of the files
(tests/data/nlr7301, deflection 15.15 deg, gap 0.0265, overlap 0.0531), each case geometry ->
automatic topology (or the parent's, mapped) -> L-BFGS processing, plots off. Runs, in this
order: a 2-worker pool with reuse, the same without, and a serial loop without (and with, given
``--serial-reuse``); each into a fresh folder. Grid generation is timed on a separate, smaller
serial sweep (``--grid-cases``) because it does not depend on reuse and would double the time.

Figures: cases per second (wall), speed-ups, cases reused (as mapped or after the repair),
median stage times per case from the rows (wall time inside the worker: on a loaded machine they
include waiting for a core), the cost and iteration counts of reused against generated topologies. ``--write-docs`` replaces the
section in docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import sys
import tempfile
import time
from pathlib import Path

from _common import ROOT, load_average, machine, write_section

from mbtopo.batch import Sweep, run_sweep

NOMINAL = {"deflection_deg": 15.15, "gap": 0.0265, "overlap": 0.0531}


def base_case(p: int, grid: bool, max_cells: int) -> dict:
    data = ROOT / "tests" / "data" / "nlr7301"
    return {
        "geometry": {"elements": [str(data / "NLR7301MainECARP.dat"), str(data / "NLR7301FlapECARP.dat")],
                     "names": ["main", "flap"], "farfield": "box:5",
                     "deploy": {"flap": {"relative_to": "main", **NOMINAL}}},
        "topology": {"source": "auto", "p": p},
        "grid": {"enabled": grid, "max_cells": max_cells, "smooth": True},
        "export": {"plots": False},
    }


def sweep(n_defl: int, n_gap: int, p: int, reuse: bool, grid: bool = False, max_cells: int = 4000,
          first: int | None = None) -> Sweep:
    """The sweep; ``first`` keeps only the first deflections (a subset for the serial loop)."""
    d0, g0 = NOMINAL["deflection_deg"], NOMINAL["gap"]
    defl = [round(d0 + 0.1 * (k - (n_defl - 1) / 2), 6) for k in range(n_defl)][:first]
    gaps = [round(g0 + 0.0002 * (k - (n_gap - 1) / 2), 7) for k in range(n_gap)]
    return Sweep(base=base_case(p, grid, max_cells), grid={"geometry.deploy.flap.deflection_deg": defl,
                                                          "geometry.deploy.flap.gap": gaps},
                 reuse_topology=reuse, source=str(ROOT / "benchmarks" / "sweep"))


def rows_of(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def med(rows: list[dict], key: str) -> float:
    vals = [float(r[key]) for r in rows if r.get(key) not in (None, "")]
    return statistics.median(vals) if vals else float("nan")


def run(label: str, s: Sweep, workers: int, root: Path) -> dict:
    out = root / label
    t0, c0 = time.perf_counter(), time.process_time()
    summ = run_sweep(s, out, workers=workers)
    wall = time.perf_counter() - t0
    rows = rows_of(summ.results_csv)
    ok = [r for r in rows if r["status"] == "ok"]
    res = {"label": label, "workers": workers, "n": len(rows), "ok": len(ok), "wall": wall,
           "cases_per_s": len(rows) / wall, "rows": ok, "parent_cpu": time.process_time() - c0}
    srcs = {}
    for r in ok:
        srcs[r.get("topology_source", "")] = srcs.get(r.get("topology_source", ""), 0) + 1
    res["sources"] = srcs
    print(f"{label}: {len(ok)}/{len(rows)} ok in {wall:.1f} s wall = {res['cases_per_s']:.3f} cases/s; "
          f"sources {srcs}; median s/case topology {med(ok, 'timing.topology'):.2f} process "
          f"{med(ok, 'timing.process'):.2f} total {med(ok, 'timing.total'):.2f}; load {load_average()}", flush=True)
    return res


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--deflections", type=int, default=10)
    ap.add_argument("--gaps", type=int, default=10)
    ap.add_argument("-p", type=int, default=4)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--serial-reuse", action="store_true", help="also a serial loop with reuse")
    ap.add_argument("--serial-deflections", type=int, default=None,
                    help="serial loop over only the first N deflections (all gaps); default all")
    ap.add_argument("--grid-cases", type=int, default=4, help="cases of the serial sweep that times the grid")
    ap.add_argument("--write-docs", action="store_true")
    a = ap.parse_args()
    start_load = load_average()
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        runs = [run("pool-reuse", sweep(a.deflections, a.gaps, a.p, True), a.workers, root),
                run("pool-scratch", sweep(a.deflections, a.gaps, a.p, False), a.workers, root),
                run("serial-scratch", sweep(a.deflections, a.gaps, a.p, False, first=a.serial_deflections), 1, root)]
        if a.serial_reuse:
            runs.append(run("serial-reuse", sweep(a.deflections, a.gaps, a.p, True), 1, root))
        g = run("grid-serial", sweep(a.grid_cases, 1, a.p, False, grid=True), 1, root) if a.grid_cases else None
    by = {r["label"]: r for r in runs}
    n = a.deflections * a.gaps
    pr, ps, ss = by["pool-reuse"], by["pool-scratch"], by["serial-scratch"]
    reused = [r for r in pr["rows"] if r["topology_source"] in ("reused", "repaired")]
    repaired = sum(r["topology_source"] == "repaired" for r in reused)
    scratch_by = {r["case_id"]: r for r in ps["rows"]}

    def per_block(r: dict) -> float:
        return float(r["after.total"]) / float(r["n_blocks"])

    ratios = [per_block(r) / per_block(scratch_by[r["case_id"]]) for r in reused if r["case_id"] in scratch_by]
    table = ["| run | workers | cases | ok | wall s | cases/s | topology sources | median topology s | "
             "median process s | median L-BFGS iterations | median C_t after | median C_t / block |",
             "|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|"]
    for r in runs + ([g] if g else []):
        rows = r["rows"]
        table.append(f"| {r['label']} | {r['workers']} | {r['n']} | {r['ok']} | {r['wall']:.1f} | {r['cases_per_s']:.3f} | "
                     f"{', '.join(f'{k} {v}' for k, v in sorted(r['sources'].items()))} | "
                     f"{med(rows, 'timing.topology'):.2f} | {med(rows, 'timing.process'):.2f} | "
                     f"{med(rows, 'process_iterations'):.0f} | {med(rows, 'after.total'):.4f} | "
                     f"{statistics.median([per_block(x) for x in rows]) if rows else float('nan'):.3e} |")
    lines = [
        "## Batch sweeps and topology reuse",
        "",
        f"{n} NLR 7301 + flap variants (tests/data/nlr7301 ECARP files): flap deflection 15.15 deg +- 0.45 "
        f"in {a.deflections} steps of 0.1 deg x gap 0.0265 +- 0.0009 in {a.gaps} steps of 0.0002, overlap "
        f"0.0531 (geometry.deploy), far field box:5, automatic topology p = {a.p}, L-BFGS processing (defaults), "
        "no grid, no plots (export.plots = false). Every run starts in an empty folder.",
        "",
        f"Command: `.venv/bin/python benchmarks/bench_batch.py --write-docs` (via `make bench`).  ",
        f"Machine: {machine()}.  ",
        f"Load average (1/5/15 min) at start {start_load}, at end {load_average()} (a load above about 2 means "
        "other jobs shared the 2 cores and inflated the wall times; one run each, not medians of repeats).",
        "",
        *table,
        "",
        *([f"- The serial loop ran the first {a.serial_deflections} deflections only ({ss['n']} cases, for time); "
           "its cases/s is compared with the pool's over all cases."] if a.serial_deflections else []),
        f"- Throughput, {a.workers} workers against the serial loop (both without reuse): "
        f"{ps['cases_per_s'] / ss['cases_per_s']:.2f}x.",
        f"- Topology reuse, {a.workers} workers: {pr['cases_per_s'] / ps['cases_per_s']:.2f}x the cases/s of generating "
        f"every topology; against the serial loop {pr['cases_per_s'] / ss['cases_per_s']:.2f}x.",
        f"- Reused cases: {len(reused)} of {pr['ok']} ({len(reused) - repaired} valid as mapped, {repaired} after the "
        f"repair of the mapping); C_t per block of a reused result over that of the same "
        f"variant generated from scratch: median {statistics.median(ratios):.3f}, range "
        f"{min(ratios):.3f}-{max(ratios):.3f} ({len(ratios)} pairs)." if ratios else "- No case was reused.",
        "- Stage times are medians over the cases of each run, wall time inside the worker.",
    ]
    if g:
        lines.append(f"- Grid (max_cells 4000, wall spacing 1e-5, elliptic smoothing), {g['n']} cases serial: median "
                     f"{med(g['rows'], 'timing.grid'):.2f} s per case, against {med(g['rows'], 'timing.topology'):.2f} s "
                     f"topology and {med(g['rows'], 'timing.process'):.2f} s processing in the same cases.")
    text = "\n".join(lines) + "\n"
    print(text)
    if a.write_docs:
        write_section("## Batch sweeps and topology reuse", text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

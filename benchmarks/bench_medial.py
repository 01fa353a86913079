"""Benchmark of the medial axis (docs/benchmarks.md, "Medial axis").

Measures, in one run, on NACA sections in a [-2, 3] x [-2, 2] box from 200 to 20,000 segments:
  - CGAL's segment Delaunay graph alone (``_core.sdg_summary``),
  - the whole ``medial_axis(domain)`` (extraction, merging, contraction, pruning),
  - Boost.Polygon's segment Voronoi diagram through pyvoronoi (construction only, no filtering),
with the scaling exponent fitted to each (time ~ n^k, least squares in log-log); and the target
case, 30P-30N (raw files) in box:20 from files to pruned graph, with its split into reading, CGAL
and assembly. Medians of repeats, wall clock and CPU time. Run ``python benchmarks/bench_medial.py``
(``--write-docs`` replaces the section in docs/benchmarks.md); never run by the tests.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from _common import load_average, machine, median_cpu_wall, write_section
from mbtopo import _core, constants
from mbtopo.geometry import Domain, Loop, naca
from mbtopo.medial import PruneOptions, flatten, medial_axis
from mbtopo.medial.extract import graph_from_raw

ROOT = Path(__file__).resolve().parents[1]
SECTION = "## Medial axis"
DATA = ROOT / "tests" / "data" / "30p30n"
SIZES = (200, 500, 1000, 2000, 5000, 10000, 20000)
TARGET_REPEATS = 51


def median_time(f: Callable[[], object], repeats: int) -> float:
    f()  # warm up
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def box_domain(code: str, segments: int) -> Domain:
    box = Loop("box", [[-2, -2], [3, -2], [3, 2], [-2, 2]], kind="outer")
    return Domain(box, [naca(code, max(3, (segments - 4) // 2 + 1))])


def pyvoronoi_time(dom: Domain, repeats: int) -> float | None:
    try:
        import pyvoronoi
    except ImportError:
        return None
    xy, off = flatten(dom)
    factor = float(np.floor(2.0e9 / np.abs(xy).max()))
    segs = []
    for a, b in zip(off[:-1], off[1:]):
        p = xy[a:b].tolist()
        segs += [[p[k], p[(k + 1) % len(p)]] for k in range(len(p))]

    def run() -> None:
        pv = pyvoronoi.Pyvoronoi(factor)
        for s in segs:
            pv.AddSegment(s)
        pv.Construct()

    return median_time(run, repeats)


def target_case(repeats: int = TARGET_REPEATS) -> list[str]:
    """The issue's target: 30P-30N raw files in box:20, files to pruned MedialGraph, and its split."""
    files = [DATA / f"30P-30N-{e}-raw.dat" for e in ("Slat", "Main", "Flap")]
    dom = Domain.from_files(files, farfield="box:20")
    xy, off = flatten(dom)
    samples = constants.MEDIAL_SAMPLES_PER_EDGE
    raw = _core.medial_axis_raw(xy, off, samples, 0.0)
    opts, tol = PruneOptions(), constants.MEDIAL_MERGE_REL * dom.diagonal
    parts = {
        "files -> pruned graph (end to end)": lambda: medial_axis(Domain.from_files(files, farfield="box:20")),
        "reading: files -> Domain (parse, clean, features, far field, validate)":
            lambda: Domain.from_files(files, farfield="box:20"),
        "CGAL: _core.medial_axis_raw (SDG, edge selection, sampling)":
            lambda: _core.medial_axis_raw(xy, off, samples, 0.0),
        "assembly: raw -> pruned graph (merge, prune, contract, loops)":
            lambda: graph_from_raw(dom, raw, opts, tol),
    }
    rows = []
    for name, f in parts.items():
        c, w = median_cpu_wall(f, repeats, warmup=True)
        rows.append(f"| {name} | {w * 1e3:.1f} | {c * 1e3:.1f} |")
        print(rows[-1], flush=True)
    t_pv = pyvoronoi_time(dom, repeats)
    pv = f"{t_pv * 1e3:.1f} ms" if t_pv is not None else "n/a (pyvoronoi not installed)"
    g = medial_axis(dom)
    return [f"30P-30N (tests/data, raw files) in box:20, {len(xy)} segments, files to pruned `MedialGraph` "
            f"(`medial_axis(Domain.from_files(files, \"box:20\"))`); medians of {repeats} repeats after a "
            "warm-up, wall clock and CPU time (`time.process_time`) of the process, in ms:", "",
            "| step | wall | CPU |", "|---|---:|---:|", *rows, "",
            f"{g.n_chains} chains, {len(g.branch_points)} branch points, {len(g.pruned)} pruned. "
            f"pyvoronoi on the same input (construction only): {pv} wall. Target: under 50 ms end to end "
            "(the before/after comparison with main is in docs/medial-axis.md, \"Speed\").", ""]


def exponent(n: list[int], t: list[float]) -> float:
    return float(np.polyfit(np.log(n), np.log(t), 1)[0])


def run(sizes: tuple[int, ...], codes: tuple[str, ...]) -> str:
    start_load = load_average()
    lines = [SECTION, "",
             f"Command: `python benchmarks/bench_medial.py --write-docs`. Machine: {machine()}.",
             "Medians of 3-7 repeats (fewer for the large cases) after one warm-up run. Time in ms, wall clock.",
             "`sdg` is CGAL's segment Delaunay graph alone, `medial_axis` the whole public call (SDG,",
             "extraction with closed-form parabolas, vertex polishing, merging, contraction, pruning),",
             "`pyvoronoi` Boost.Polygon's segment Voronoi construction on the same input (snapped to",
             "int32, no medial filtering).", ""]
    for code in codes:
        lines += [f"NACA {code}, sharp TE, cosine spaced, in a [-2, 3] x [-2, 2] box:", "",
                  "| segments | sdg | medial_axis | pyvoronoi | chains | pruned |", "|---:|---:|---:|---:|---:|---:|"]
        ns, ts, tm, tp = [], [], [], []
        for n in sizes:
            dom = box_domain(code, n)
            xy, off = flatten(dom)
            rep = 7 if n <= 2000 else 3
            t_sdg = median_time(lambda: _core.sdg_summary(xy, off), rep)
            t_ma = median_time(lambda: medial_axis(dom), rep)
            t_pv = pyvoronoi_time(dom, rep)
            g = medial_axis(dom)
            ns.append(len(xy))
            ts.append(t_sdg)
            tm.append(t_ma)
            tp.append(t_pv if t_pv is not None else np.nan)
            pv = f"{t_pv * 1e3:.1f}" if t_pv is not None else "n/a"
            lines.append(f"| {len(xy)} | {t_sdg * 1e3:.1f} | {t_ma * 1e3:.1f} | {pv} | {g.n_chains} | {len(g.pruned)} |")
            print(lines[-1], flush=True)
        fit = f"Fitted exponent (time ~ n^k): sdg k = {exponent(ns, ts):.2f}, medial_axis k = {exponent(ns, tm):.2f}"
        if not np.isnan(tp).any():
            fit += f", pyvoronoi k = {exponent(ns, tp):.2f}"
        lines += ["", fit + ".", ""]
        print(fit, flush=True)
    lines += target_case()
    lines += [f"Load average (1/5/15 min) at start {start_load}, at end {load_average()}: other jobs share this machine, "
              "so the figures are upper bounds.", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write-docs", action="store_true", help="replace the section in docs/benchmarks.md")
    ap.add_argument("--quick", action="store_true", help="sizes up to 2,000 only")
    ap.add_argument("--target", action="store_true", help="only the 30P-30N target case (not with --write-docs)")
    args = ap.parse_args(argv)
    if args.target:
        if args.write_docs:
            ap.error("--target measures one case; --write-docs needs the whole run")
        print("\n".join(target_case()))
        return 0
    sizes = tuple(s for s in SIZES if s <= 2000) if args.quick else SIZES
    section = run(sizes, ("4412", "0012"))
    if args.write_docs:
        write_section(SECTION, section)
    return 0


if __name__ == "__main__":
    sys.exit(main())

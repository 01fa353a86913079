"""Benchmark of the medial axis (docs/benchmarks.md, "Medial axis").

Measures, in one run, on NACA sections in a [-2, 3] x [-2, 2] box from 200 to 20,000 segments:
  - CGAL's segment Delaunay graph alone (``_core.sdg_summary``),
  - the whole ``medial_axis(domain)`` (extraction, merging, contraction, pruning),
  - Boost.Polygon's segment Voronoi diagram through pyvoronoi (construction only, no filtering),
with the scaling exponent fitted to each (time ~ n^k, least squares in log-log); and 30P-30N
in a box (box:5) end to end. Medians of repeats. Run ``python benchmarks/bench_medial.py``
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

from _common import load_average, machine, write_section
from mbtopo import _core
from mbtopo.geometry import Domain, Loop, naca
from mbtopo.medial import flatten, medial_axis

ROOT = Path(__file__).resolve().parents[1]
SECTION = "## Medial axis"
DATA = ROOT / "tests" / "data" / "30p30n"
SIZES = (200, 500, 1000, 2000, 5000, 10000, 20000)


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


def exponent(n: list[int], t: list[float]) -> float:
    return float(np.polyfit(np.log(n), np.log(t), 1)[0])


def run(sizes: tuple[int, ...], codes: tuple[str, ...]) -> str:
    start_load = load_average()
    lines = [SECTION, "",
             f"Command: `python benchmarks/bench_medial.py --write-docs`. Machine: {machine()}.",
             "Medians of 3-7 repeats (fewer for the large cases) after one warm-up run. Time in ms.",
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
    files = [DATA / f"30P-30N-{e}-Normalized.dat" for e in ("Slat", "Main", "Flap")]
    dom = Domain.from_files(files, farfield="box:5")
    xy, off = flatten(dom)
    t_files = median_time(lambda: medial_axis(Domain.from_files(files, farfield="box:5")), 7)
    t_ma = median_time(lambda: medial_axis(dom), 7)
    t_sdg = median_time(lambda: _core.sdg_summary(xy, off), 7)
    g = medial_axis(dom)
    lines += [f"30P-30N (tests/data, normalised) in box:5, {len(xy)} segments: sdg {t_sdg * 1e3:.1f} ms, "
              f"medial_axis {t_ma * 1e3:.1f} ms, files to medial axis (read, far field, validate, medial axis) "
              f"{t_files * 1e3:.1f} ms; {g.n_chains} chains, {len(g.branch_points)} branch points, "
              f"{len(g.pruned)} pruned. Target: medial_axis under 50 ms.", ""]
    lines += [f"Load average (1/5/15 min) at start {start_load}, at end {load_average()}: other jobs share this machine, "
              "so the figures are upper bounds.", ""]
    print(lines[-4], flush=True)
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write-docs", action="store_true", help="replace the section in docs/benchmarks.md")
    ap.add_argument("--quick", action="store_true", help="sizes up to 2,000 only")
    args = ap.parse_args(argv)
    sizes = tuple(s for s in SIZES if s <= 2000) if args.quick else SIZES
    section = run(sizes, ("4412", "0012"))
    if args.write_docs:
        write_section(SECTION, section)
    return 0


if __name__ == "__main__":
    sys.exit(main())

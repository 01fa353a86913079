"""Same-session A/B of the random-search kernel: this tree against a git revision (docs/benchmarks.md,
"where the random-search time goes").

Both kernels are compiled from source with the flags of the Release core library (``-O3 -DNDEBUG
-fno-math-errno``, no ``-march``) into a small C++ driver (``process_ab_driver.cpp``) that runs
``mbtopo::process(method=random, early_stop=false)`` on kernel arrays written here from
``patch(9, 9, p=30)``: no Python in the timed part, CPU time of the thread. The two builds run
alternately (seeds 0-2 per round) so that both see the same load; medians and bests are printed.
The ratio is also given as the median of the paired ratios (the two runs of one seed in one
round, next to each other in time). ``--instructions N`` counts the instructions of one run per
build at N trials per curve under valgrind (callgrind), a figure the machine's load does not
change. ``--check`` first compares the two builds' results (accepted moves, refreshes, invalid moves, final
C_t, a hash of every coordinate) on O8 and C3 with sliding boundary vertices (random and anneal,
default step and 8 times it, seeds 0-3) and on the patch.

Example::

    .venv/bin/python benchmarks/process_ab.py --base main --trials-per-curve 3000 --rounds 3 --check \
        --instructions 300
"""

from __future__ import annotations

import argparse
import statistics
import struct
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from _common import ab_drivers, load_average, machine
from mbtopo._atomic import atomic_write_bytes
from mbtopo.process import Weights
from mbtopo.process._slide import slide_arrays
from mbtopo.process.cases import patch
from mbtopo.process.cost import prepared_arrays
from mbtopo.topology.examples import c3_naca0012, o8_naca0012

ROOT = Path(__file__).resolve().parents[1]
DRIVER = Path(__file__).resolve().parent / "process_ab_driver.cpp"
SOURCES = ["cost_model", "cost_eval", "cost_validity", "optimise_engine", "optimise_random", "optimise_lbfgs"]
FLAGS = ["-std=c++17", "-O3", "-DNDEBUG", "-fno-math-errno"]
# the order process_ab_driver.cpp reads them in
KEYS = ["points", "vertex_xy", "curve_interior", "curve_ends", "vertex_free", "block_corners", "block_sides",
        "end_tangent", "corner_target", "vertex_slide", "vertex_loop", "vertex_s", "slide_back", "slide_fwd",
        "curve_min_arc", "loop_off", "loop_xy", "loop_s"]


def case_bytes(name: str) -> bytes:
    """The kernel arrays and weights of case ``name`` in the driver's format.

    >>> case_bytes("o8")[:8] == struct.pack("<q", o8_naca0012(p=20).kernel_arrays()["points"].shape[0])
    True
    """
    cases: dict[str, Any] = {"patch": lambda: patch(9, 9, p=30, seed=0), "o8": lambda: o8_naca0012(p=20),
                             "c3": lambda: c3_naca0012(p=20)}
    if name not in cases:
        raise ValueError(f"process_ab: unknown case {name!r} (one of {', '.join(cases)})")
    topo, w = cases[name](), Weights()
    a = prepared_arrays(topo, w)
    if name != "patch":
        a.update(slide_arrays(topo))
    nc, p = a["points"].shape[:2]
    out = [struct.pack("<qqqq", nc, p, a["vertex_xy"].shape[0], a["block_corners"].shape[0]),
           struct.pack("<dddq", w.kv, w.ks_for(p), w.ke, w.flags)]
    for key in KEYS:
        v = a.get(key)
        if v is None:
            out.append(struct.pack("<q", -1))
            continue
        v = np.ascontiguousarray(v)
        kind = {"f": 0, "i": 1, "u": 2, "b": 2}[v.dtype.kind]
        out += [struct.pack("<qq", kind, v.size), v.astype({0: "<f8", 1: "<i8", 2: "u1"}[kind]).tobytes()]
    return b"".join(out)


def build(src: Path, exe: Path) -> None:
    """Compile the driver against the kernel sources under ``src`` (a tree with cpp/)."""
    files = [str(src / "cpp" / "src" / f"{s}.cpp") for s in SOURCES if (src / "cpp" / "src" / f"{s}.cpp").exists()]
    cmd = ["g++", *FLAGS, f"-I{src / 'cpp' / 'include'}", f"-I{src / 'cpp' / 'src'}", "-o", str(exe), str(DRIVER), *files]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"process_ab: building the driver for {src} failed:\n{r.stderr[-2000:]}")


def run(exe: Path, arrays: Path, n: int, seed: int, method: str = "random", step: float = 1.0) -> dict[str, str]:
    """One driver run: its printed fields (trials, cpu, rate, accepted, refreshes, invalid, ct, hash)."""
    out = subprocess.run([str(exe), str(arrays), str(n), str(seed), method, str(step)], capture_output=True,
                         text=True, check=True).stdout.split()
    return dict(zip(out[::2], out[1::2]))


def identity(exes: dict[str, Path], files: dict[str, Path]) -> tuple[int, int]:
    """Runs compared and runs that differ between the builds (everything but the timing)."""
    runs = [(c, m, st, s, 2000) for c in ("o8", "c3") for m in ("random", "anneal") for st in (1.0, 8.0)
            for s in range(4)] + [("patch", "random", 1.0, s, 1000) for s in range(3)]
    differ = 0
    for c, m, st, s, n in runs:
        res = [{k: v for k, v in run(e, files[c], n, s, m, st).items() if k not in ("cpu", "rate")}
               for e in exes.values()]
        if res[0] != res[1]:
            differ += 1
            print(f"differ: {c} {m} step x{st} seed {s}: {res[0]} / {res[1]}")
    return len(runs), differ


def instructions(exe: Path, arrays: Path, n: int, work: Path) -> float:
    """Instructions per trial of one run (seed 0) under valgrind's callgrind, start-up included."""
    r = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={work / 'callgrind.out'}", str(exe),
                        str(arrays), str(n), "0"], capture_output=True, text=True, check=True)
    total = next(int(line.split()[-1]) for line in r.stderr.splitlines() if "Collected" in line)
    return total / float(r.stdout.split()[1])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default="main", help="git revision to compare against (default main)")
    ap.add_argument("--trials-per-curve", type=int, default=3000)
    ap.add_argument("--rounds", type=int, default=3, help="alternations of seeds 0-2 (default 3)")
    ap.add_argument("--check", action="store_true", help="first compare the two builds' results")
    ap.add_argument("--instructions", type=int, default=0, metavar="N",
                    help="also count instructions per trial under callgrind at N trials per curve")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="mbtopo-ab-") as tmp:
        work = Path(tmp)
        exes = ab_drivers(args.base, work, lambda src, exe, _head: build(src, exe))
        files = {c: work / f"{c}.bin" for c in ("patch", "o8", "c3")}
        for c, f in files.items():
            atomic_write_bytes(f, case_bytes(c))
        if args.check:
            n, differ = identity(exes, files)
            print(f"identical results: {n - differ} of {n} runs")
        load0 = load_average()
        rates: dict[str, list[float]] = {k: [] for k in exes}
        for _ in range(args.rounds):
            for seed in range(3):
                for k, e in exes.items():
                    rates[k].append(float(run(e, files["patch"], args.trials_per_curve, seed)["rate"]))
        print(f"patch(9, 9, p=30), N = {args.trials_per_curve} per curve, seeds 0-2 x {args.rounds} rounds; "
              f"{machine()}; load average {load0} -> {load_average()}")
        print("| build | median M trials/CPU-s | best | runs |\n|---|---|---|---|")
        for k, r in rates.items():
            print(f"| {k} | {statistics.median(r) / 1e6:.3f} | {max(r) / 1e6:.3f} | {len(r)} |")
        b, h = (statistics.median(r) for r in rates.values())
        rb, rh = rates.values()
        paired = statistics.median(y / x for x, y in zip(rb, rh))
        print(f"ratio this tree / {args.base}: of the medians {h / b:.3f}x, median of paired runs {paired:.3f}x")
        if args.instructions > 0:
            ir = {k: instructions(e, files["patch"], args.instructions, work) for k, e in exes.items()}
            print(f"instructions per trial (callgrind, N = {args.instructions} per curve, seed 0): "
                  + ", ".join(f"{k} {v:,.0f}" for k, v in ir.items()) + f"; ratio {ir[args.base] / ir['this tree']:.3f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Shared pieces of the benchmark scripts: the machine line and docs/benchmarks.md sections."""

from __future__ import annotations

import os
import platform
import re
import statistics
import time
from collections.abc import Callable
from pathlib import Path

from mbtopo._atomic import atomic_write_text

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "benchmarks.md"


def cpu_model() -> str:
    """The CPU model name from /proc/cpuinfo."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def machine() -> str:
    """CPU, core count, OS and Python, for the figures' provenance."""
    return (f"{cpu_model()}, nproc = {os.cpu_count()}, {platform.system()} {platform.release()}, "
            f"Python {platform.python_version()}")


def load_average() -> str:
    """The 1/5/15-minute load averages: these machines are shared, so figures carry them."""
    try:
        return "/".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "n/a"


def write_section(heading: str, text: str) -> None:
    """Replace the section ``heading`` (up to the next ``## ``) of docs/benchmarks.md with ``text``,
    or append it; written atomically."""
    old = DOC.read_text() if DOC.exists() else "# Benchmarks\n\n"
    pat = re.compile(rf"^{re.escape(heading)}\n.*?(?=^## |\Z)", re.S | re.M)
    body = text.rstrip("\n") + "\n"
    new = pat.sub(lambda _m: body + "\n", old) if pat.search(old) else old.rstrip("\n") + "\n\n" + body
    atomic_write_text(DOC, new)


def median_cpu_wall(fn: Callable[[], object], repeats: int, warmup: bool = False) -> tuple[float, float]:
    """Median CPU time of this process (``time.process_time``) and median wall time of ``repeats`` calls.

    The kernels timed here are single-threaded, so CPU time is the time on one core: the figure to
    quote on a shared machine, where wall time also counts other processes. ``warmup`` makes one
    untimed call first.
    """
    if warmup:
        fn()
    cpu, wall = [], []
    for _ in range(repeats):
        c0, w0 = time.process_time(), time.perf_counter()
        fn()
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    return statistics.median(cpu), statistics.median(wall)


def ab_drivers(rev: str, work: Path, build: Callable[[Path, Path, bool], None]) -> dict[str, Path]:
    """Build the two drivers of a same-session A/B under ``work``: ``build(src, exe, is_head)``
    compiles a driver against the tree ``src`` (the ``cpp/`` of git revision ``rev``, extracted
    under ``work/base``, then this tree). Returns {rev: base driver, "this tree": head driver}."""
    import subprocess

    base = work / "base"
    base.mkdir()
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "cpp"], capture_output=True, check=True)
    subprocess.run(["tar", "-x", "-C", str(base)], input=archive.stdout, check=True)
    exes = {rev: work / "drv_base", "this tree": work / "drv_head"}
    build(base, exes[rev], False)
    build(ROOT, exes["this tree"], True)
    return exes

"""Run the UIUC robustness check (issue 5) over every aerofoil of the aerosandbox database.

Each file is read with ``read_airfoil``, put in a ``box:5`` far field and given to
``generate(p=3)`` (``tests/autotopo_cases.uiuc_outcome``, the same check as
``tests/test_autotopo_uiuc.py``), in a worker process that is killed and replaced when one file
takes longer than ``--timeout`` seconds. One JSON line per file goes to ``--out`` (name, status,
message, seconds); a rerun skips the files already there, so the run can be resumed.

    nice .venv/bin/python benchmarks/uiuc_sweep.py --out /tmp/uiuc.jsonl [--shard 0/2]
    .venv/bin/python benchmarks/uiuc_sweep.py --out /tmp/uiuc.jsonl --summary
"""

from __future__ import annotations

import argparse
import collections
import json
import multiprocessing as mp
import queue
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from autotopo_cases import uiuc_dir, uiuc_outcome  # noqa: E402


def _worker(jobs: mp.Queue, results: mp.Queue, p: int) -> None:
    while True:
        path = jobs.get()
        if path is None:
            return
        t0 = time.perf_counter()
        status, msg = uiuc_outcome(Path(path), p=p)
        results.put((path, status, msg, time.perf_counter() - t0))


def _start(p: int) -> tuple[mp.Process, mp.Queue, mp.Queue]:
    jobs: mp.Queue = mp.Queue()
    results: mp.Queue = mp.Queue()
    proc = mp.Process(target=_worker, args=(jobs, results, p), daemon=True)
    proc.start()
    return proc, jobs, results


def run(files: list[Path], out: Path, p: int, timeout: float) -> None:
    """Classify ``files`` one at a time, appending a JSON line per file to ``out``."""
    done = set(json.loads(line)["name"] for line in out.read_text().splitlines()) if out.exists() else set()
    todo = [f for f in files if f.name not in done]
    proc, jobs, results = _start(p)
    with out.open("a") as fh:
        for k, f in enumerate(todo, 1):
            jobs.put(str(f))
            t0 = time.perf_counter()
            while True:
                try:
                    _, status, msg, sec = results.get(timeout=1.0)
                    break
                except queue.Empty:
                    sec = time.perf_counter() - t0
                    if proc.is_alive() and sec < timeout:
                        continue
                    msg = (f"timeout: no result after {timeout:g} s" if proc.is_alive() else
                           f"the worker process died (exit code {proc.exitcode})")
                    status = "fail"
                    proc.kill()
                    proc.join()
                    proc, jobs, results = _start(p)
                    break
            fh.write(json.dumps({"name": f.name, "status": status, "message": msg, "seconds": round(sec, 3)}) + "\n")
            fh.flush()
            if k % 50 == 0:
                print(f"{k}/{len(todo)}", flush=True)
    jobs.put(None)
    proc.join(timeout=10)


def summary(out: Path) -> str:
    """Counts, rates and times of a finished (or partial) run."""
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    n = len(rows)
    by = collections.Counter(r["status"] for r in rows)
    secs = sorted(r["seconds"] for r in rows if r["status"] != "bad_file")
    lines = [f"{n} files: {by['valid']} valid ({100 * by['valid'] / n:.2f} %), {by['bad_file']} bad files "
             f"({100 * by['bad_file'] / n:.2f} %), {by['fail']} failures of generate ({100 * by['fail'] / n:.2f} %); "
             f"success (valid or bad file) {100 * (n - by['fail']) / n:.2f} %"]
    if secs:
        lines.append(f"generate time per readable file: median {secs[len(secs) // 2]:.2f} s, "
                     f"max {secs[-1]:.2f} s, total {sum(secs):.0f} s")
    for r in rows:
        if r["status"] == "fail":
            lines.append(f"FAIL {r['name']}: {r['message'][:300]}")
    for r in rows:
        if r["status"] == "bad_file":
            lines.append(f"BAD  {r['name']}: {r['message'].split('/')[-1][:200]}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, required=True, help="JSON-lines results file (appended to)")
    ap.add_argument("--shard", default="0/1", help="K/N: run every N-th file starting at K")
    ap.add_argument("--p", type=int, default=3)
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds per file before it counts as failed")
    ap.add_argument("--summary", action="store_true", help="print the summary of --out and exit")
    a = ap.parse_args(argv)
    if a.summary:
        print(summary(a.out))
        return 0
    db = uiuc_dir()
    if db is None:
        print("aerosandbox is not installed", file=sys.stderr)
        return 2
    k, n = (int(v) for v in a.shard.split("/"))
    files = sorted(db.glob("*.dat"))[k::n]
    t0 = time.perf_counter()
    run(files, a.out, a.p, a.timeout)
    print(f"{len(files)} files in {time.perf_counter() - t0:.0f} s")
    print(summary(a.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())

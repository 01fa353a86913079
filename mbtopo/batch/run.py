"""Run a sweep: serially, on a local process pool, or on a Dask distributed cluster."""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import csv
import functools
import importlib
import inspect
import io
import json
import math
import multiprocessing
import os
import signal
import threading
import time
import traceback
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .._atomic import atomic_write_bytes, atomic_write_text
from ..errors import MbtopoError
from .sweep import Case, Sweep, SweepError, reuse_plan

__all__ = ["run_sweep", "SweepSummary", "results_rows", "TIMING_COLUMNS", "is_timing"]

#: Columns that hold timings (they differ between runs of the same case).
TIMING_COLUMNS = ("seconds",)

#: Prefix of the runners' timing columns (the pipeline's ``timing.topology`` and so on).
TIMING_PREFIX = "timing."


def is_timing(column: str) -> bool:
    """True for a column that holds a timing (``seconds``, ``timing.*``): the rest is reproducible."""
    return column in TIMING_COLUMNS or column.startswith(TIMING_PREFIX)

#: Row columns the batch itself owns; a runner's figures of the same name get a "result." prefix.
_RESERVED = {"case_id", "status", "error", "seconds"}

#: How often a case may take its worker down before it is recorded as failed.
MAX_WORKER_DEATHS = 2

Progress = Callable[[int, int, dict], Any]


@dataclass
class SweepSummary:
    """What :func:`run_sweep` did: counts and where the results are."""

    n_cases: int
    n_ok: int
    n_failed: int
    n_skipped: int
    seconds: float
    results_csv: Path
    results_parquet: Path | None = None
    rows: list[dict[str, Any]] = field(default_factory=list, repr=False)


def _resolve(spec: str) -> Callable[[dict, Path], Mapping[str, Any]]:
    mod, _, name = spec.partition(":")
    if not mod or not name:
        raise SweepError(f"runner {spec!r}: expected 'module:function'")
    try:
        fn = getattr(importlib.import_module(mod), name)
    except (ImportError, AttributeError) as exc:
        raise SweepError(f"runner {spec!r} cannot be imported: {exc}") from exc
    return fn


def _flatten(prefix: str, obj: Any, out: dict[str, Any]) -> None:
    if isinstance(obj, Mapping):
        for k, v in obj.items():
            _flatten(f"{prefix}.{k}" if prefix else str(k), v, out)
    elif isinstance(obj, (list, tuple)):
        out[prefix] = json.dumps(obj)
    elif obj is None or isinstance(obj, (bool, int, float, str)):
        out[prefix] = obj
    else:  # paths and the like: their text
        out[prefix] = str(obj)


def run_one(runner: str, case: Case, folder: str, parent: str | None = None, reuse: bool = False) -> dict[str, Any]:
    """Run one case in ``folder`` and write its row to ``folder/row.json`` (atomically).

    With ``reuse`` the runner gets ``parent`` (the folder of the case to start from, or None
    when there is none or it failed) and the row records the planned parent's case id as
    ``topology_parent``.
    Never raises for a failing case: the error goes into the row (status ``"error"``). A case
    whose runner reports ``status == "interrupted"`` (Ctrl-C inside the optimiser) gets status
    ``"interrupted"``, so a rerun of the sweep redoes it instead of skipping it.
    """
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    row: dict[str, Any] = {"case_id": case.id, "status": "ok", "error": ""}
    _flatten("param", case.params, row)
    if reuse:
        row["topology_parent"] = Path(parent).name if parent else ""
    t0 = time.perf_counter()
    try:
        fn = _resolve(runner)
        kwargs: dict[str, Any] = {"source": case.source} if "source" in inspect.signature(fn).parameters else {}
        if reuse:  # a parent that failed (maybe leaving files of an earlier run) is no parent
            ok = parent is not None and (_read_row(Path(parent)) or {}).get("status") == "ok"
            kwargs["parent"] = Path(parent) if ok else None
        metrics = fn(dict(case.case), out, **kwargs)
        flat: dict[str, Any] = {}
        _flatten("", dict(metrics or {}), flat)
        # a runner's own "status" (say, the optimiser's) must not hide the case's
        row.update({(f"result.{k}" if k in _RESERVED else k): v for k, v in flat.items()})
        if flat.get("status") == "interrupted":  # Ctrl-C inside the optimiser: not finished work
            row.update(status="interrupted", error="interrupted (Ctrl-C) during processing; a rerun redoes it")
    except MbtopoError as exc:
        row.update(status="error", error=f"{type(exc).__name__}: {exc}")
    except Exception as exc:  # a bug in a case must not stop the sweep; keep where it was
        tb = traceback.extract_tb(exc.__traceback__)[-1]
        row.update(status="error", error=f"{type(exc).__name__}: {exc} (at {Path(tb.filename).name}:{tb.lineno})")
    row["seconds"] = round(time.perf_counter() - t0, 6)
    atomic_write_text(out / "row.json", json.dumps(row, sort_keys=True, allow_nan=True) + "\n")
    return row


def _read_row(folder: Path) -> dict[str, Any] | None:
    try:
        return json.loads((folder / "row.json").read_text())
    except (OSError, ValueError):
        return None


def results_rows(cases: list[Case], out: Path) -> list[dict[str, Any]]:
    """Rows of the finished cases, in sweep order."""
    rows = []
    for c in cases:
        r = _read_row(out / "cases" / c.id)
        if r is not None:
            rows.append(r)
    return rows


def _columns(rows: list[dict[str, Any]]) -> list[str]:
    first = ["case_id", "status", "error"]
    params, rest, timing = [], [], []
    for r in rows:
        for k in r:
            if k in first or k in TIMING_COLUMNS:
                continue
            (timing if is_timing(k) else params if k.startswith("param.") else rest).append(k)
    uniq = lambda ks: list(dict.fromkeys(ks))  # noqa: E731 - keep first-seen order
    return first + uniq(params) + sorted(set(rest)) + sorted(set(timing)) + list(TIMING_COLUMNS)


@functools.lru_cache(maxsize=1)
def _parquet() -> tuple[Any, Any] | None:
    """``pyarrow`` and ``pyarrow.parquet``, or None without them. :func:`run_sweep` imports them
    before the first case: imported on the first ``results.csv`` write, a Ctrl-C in the middle
    of that (slow) import left pyarrow half-initialised, and the final write then failed with a
    traceback instead of the interrupted exit (tests/test_batch.py, Ctrl-C test, seen once)."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as papq
    except ImportError:
        return None
    return pa, papq


def _write_results(cases: list[Case], out: Path) -> tuple[Path, Path | None, list[dict[str, Any]]]:
    rows = results_rows(cases, out)
    cols = _columns(rows)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if v is None or (isinstance(v, float) and math.isnan(v)) else v) for k, v in r.items()})
    csv_path = out / "results.csv"
    atomic_write_text(csv_path, buf.getvalue())
    pq = None
    mods = _parquet()
    if mods is not None:
        pa, papq = mods
        table = pa.Table.from_pylist([{k: r.get(k) for k in cols} for r in rows]) if rows else pa.table({})
        sink = pa.BufferOutputStream()
        papq.write_table(table, sink)
        pq = out / "results.parquet"
        atomic_write_bytes(pq, sink.getvalue().to_pybytes())
    return csv_path, pq, rows


def _finished(case: Case, out: Path) -> bool:
    r = _read_row(out / "cases" / case.id)
    return r is not None and r.get("status") == "ok"


def _record_death(case: Case, folder: Path, why: str) -> None:
    row = {"case_id": case.id, "status": "error", "error": why, "seconds": float("nan")}
    _flatten("param", case.params, row)
    folder.mkdir(parents=True, exist_ok=True)  # the worker may have died before making it
    atomic_write_text(folder / "row.json", json.dumps(row, sort_keys=True, allow_nan=True) + "\n")


@contextlib.contextmanager
def _noting_sigint() -> Iterator[list[int]]:
    """Record every SIGINT (then handle it as before) while the serial loop runs in this process."""
    seen: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield seen
        return
    prev = signal.getsignal(signal.SIGINT)

    def note(signum: int, frame: Any) -> None:
        if prev is signal.SIG_IGN:
            return
        seen.append(signum)
        if callable(prev):
            prev(signum, frame)
        else:
            raise KeyboardInterrupt

    signal.signal(signal.SIGINT, note)
    try:
        yield seen
    finally:
        signal.signal(signal.SIGINT, prev)


class _Plan:
    """Which cases may start: all at once, or (topology reuse) each after its parent has finished."""

    def __init__(self, todo: list[Case], out: Path, parents: dict[str, str | None] | None) -> None:
        self.out = out
        self.parents = parents
        self.waiting = list(todo)  # in run order
        ids = {c.id for c in todo}
        self.unfinished = set(ids)

    def args(self, c: Case) -> tuple[str, str | None, bool]:
        """(case folder, parent folder, reuse) for :func:`run_one`."""
        if self.parents is None:
            return str(self.out / "cases" / c.id), None, False
        par = self.parents.get(c.id)
        return str(self.out / "cases" / c.id), (str(self.out / "cases" / par) if par else None), True

    def ready(self) -> list[Case]:
        """Cases that may start now (each returned once)."""
        if self.parents is None:
            go, self.waiting = self.waiting, []
            return go
        go = [c for c in self.waiting if self.parents.get(c.id) not in self.unfinished]
        self.waiting = [c for c in self.waiting if c not in go]
        return go

    def finish(self, c: Case) -> None:
        self.unfinished.discard(c.id)

    def retry(self, cases: list[Case]) -> None:
        """Put cases that were running when their worker died back at the front."""
        self.waiting = list(cases) + self.waiting


def _run_local(plan: _Plan, runner: str, workers: int, done: Callable[[Case], None]) -> None:
    deaths: dict[str, int] = {}
    ctx = multiprocessing.get_context("spawn")
    while plan.unfinished:
        with cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            futs: dict[cf.Future, Case] = {}

            def submit() -> None:
                for c in plan.ready():
                    futs[pool.submit(run_one, runner, c, *plan.args(c))] = c

            submit()
            try:
                while futs:
                    finished, _ = cf.wait(list(futs), return_when=cf.FIRST_COMPLETED)
                    broken = []
                    for f in finished:
                        c = futs.pop(f)
                        if isinstance(f.exception(), cf.process.BrokenProcessPool):
                            broken.append(c)
                            continue
                        f.result()
                        plan.finish(c)
                        done(c)
                    if broken:
                        # A worker died; every case still running is resubmitted on a new pool. Each
                        # is counted, so a case that always kills its worker is recorded as failed
                        # instead of looping.
                        lost = broken + [c for f, c in futs.items() if not (f.done() and f.exception() is None)]
                        for f, c in list(futs.items()):
                            if f.done() and f.exception() is None:
                                plan.finish(c)
                                done(c)
                        futs.clear()
                        again = []
                        for d in lost:
                            deaths[d.id] = deaths.get(d.id, 0) + 1
                            if deaths[d.id] > MAX_WORKER_DEATHS:
                                _record_death(d, plan.out / "cases" / d.id,
                                              f"worker process died {deaths[d.id]} times while running this case")
                                plan.finish(d)
                                done(d)
                            else:
                                again.append(d)
                        plan.retry(again)
                        break
                    submit()
            except BaseException:
                pool.shutdown(wait=False, cancel_futures=True)
                raise


def _run_dask(plan: _Plan, runner: str, scheduler: Any, done: Callable[[Case], None]) -> None:
    try:
        from distributed import Client, as_completed
    except ImportError as exc:
        raise SweepError("--scheduler needs dask.distributed: pip install 'mbtopo[dask]'") from exc
    own = not hasattr(scheduler, "submit")
    client = Client(scheduler) if own else scheduler
    try:
        futs: dict[Any, Case] = {}

        def submit() -> list[Any]:
            new = []
            for c in plan.ready():
                f = client.submit(run_one, runner, c, *plan.args(c), pure=False, key=f"mbtopo-case-{c.id}")
                futs[f] = c
                new.append(f)
            return new

        queue = as_completed(submit())
        try:
            for f in queue:
                c = futs.pop(f)
                try:
                    f.result()
                except Exception as exc:  # KilledWorker and the like: the case could not run
                    _record_death(c, plan.out / "cases" / c.id, f"{type(exc).__name__}: {exc}")
                plan.finish(c)
                done(c)
                for g in submit():
                    queue.add(g)
        except BaseException:
            client.cancel(list(futs))
            raise
    finally:
        if own:
            client.close()


def _check_reuse(sweep: Sweep, fn: Callable[..., Any], cases: list[Case]) -> None:
    if "parent" not in inspect.signature(fn).parameters:
        raise SweepError(f"reuse_topology = true needs a runner with a 'parent' argument; {sweep.runner} has none")
    if sweep.runner == Sweep.runner:
        from ..pipeline import case_from_dict

        for c in cases:
            spec = case_from_dict(c.case, c.source or (Path.cwd() / "sweep"))
            if spec["topology"]["source"] != "auto":
                raise SweepError(f"reuse_topology = true needs topology.source = \"auto\" in every case; case "
                                 f"{c.id} ({c.params}) has {str(spec['topology']['source'])!r}")


def run_sweep(sweep: Sweep, out: str | os.PathLike[str], *, workers: int = 1, scheduler: Any = None,
              progress: Progress | None = None) -> SweepSummary:
    """Run every unfinished case of ``sweep`` into folder ``out``.

    Parameters
    ----------
    sweep : Sweep
    out : path
        Output folder: ``cases/<case id>/`` per case and ``results.csv`` (+ ``.parquet``).
    workers : int
        1 runs the cases in this process; more uses a local process pool.
    scheduler : str or distributed.Client, optional
        A Dask scheduler address (``tcp://host:8786``) or a Client: the cases run on that
        cluster instead.
    progress : callable, optional
        ``progress(done, total, row)`` after each case.

    Returns
    -------
    SweepSummary

    Examples
    --------
    >>> import tempfile
    >>> s = Sweep(base={"p": 6, "amp": 0.3}, grid={"kv": [0.0, 0.01]}, runner="mbtopo.batch.runners:shape_case")
    >>> with tempfile.TemporaryDirectory() as d:
    ...     first = run_sweep(s, d)
    ...     again = run_sweep(s, d)
    >>> (first.n_ok, first.n_skipped), (again.n_ok, again.n_skipped)
    ((2, 0), (2, 2))
    """
    t0 = time.perf_counter()
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    _parquet()  # before any case, not inside the first results write (see _parquet)
    cases = sweep.cases()
    fn = _resolve(sweep.runner)  # fail now, not in every worker, if the runner is not importable
    parents = None
    run_order = cases
    if sweep.reuse_topology:
        _check_reuse(sweep, fn, cases)
        run_order, parents = reuse_plan(cases)
    todo = [c for c in run_order if not _finished(c, folder)]
    skipped = len(cases) - len(todo)
    count = [skipped]

    def done(c: Case) -> None:
        count[0] += 1
        _write_results(cases, folder)
        if progress is not None:
            progress(count[0], len(cases), _read_row(folder / "cases" / c.id) or {})

    plan = _Plan(todo, folder, parents)
    try:
        if scheduler is not None:
            _run_dask(plan, sweep.runner, scheduler, done)
        elif workers <= 1:
            with _noting_sigint() as seen:
                for c in todo:  # run order: parents first
                    run_one(sweep.runner, c, *plan.args(c))
                    done(c)
                    if seen:  # the optimiser turns Ctrl-C into an "interrupted" result; stop here too
                        raise KeyboardInterrupt
        else:
            _run_local(plan, sweep.runner, workers, done)
    finally:
        csv_path, pq, rows = _write_results(cases, folder)
    ok = sum(r.get("status") == "ok" for r in rows)
    return SweepSummary(n_cases=len(cases), n_ok=ok, n_failed=len(rows) - ok, n_skipped=skipped,
                        seconds=time.perf_counter() - t0, results_csv=csv_path, results_parquet=pq, rows=rows)

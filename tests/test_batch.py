"""Sweeps: serial, local pool and Dask give the same rows; resumable; failures and dead workers."""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest

from mbtopo.batch import Sweep, load_sweep, run_sweep
from mbtopo.batch.run import TIMING_COLUMNS
from mbtopo.batch.sweep import SweepError

HERE = Path(__file__).parent


@pytest.fixture(autouse=True)
def _workers_find_test_runners(monkeypatch):
    # Spawned workers (process pool, Dask) import the runner by module name.
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")]))
    monkeypatch.setenv("MBTOPO_TEST_PARENT_PID", str(os.getpid()))
    if str(HERE) not in sys.path:
        monkeypatch.syspath_prepend(str(HERE))


def _sweep(**extra) -> Sweep:
    overrides = extra.pop("overrides", [])
    return Sweep(base={"p": 8, "kv": 1e-3}, grid={"amp": [0.1, 0.2, 0.3, 0.4]}, overrides=overrides,
                 runner="batch_runners:flaky_case", **extra)


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        for k in TIMING_COLUMNS:
            r.pop(k)
    return rows


def test_serial_run_writes_one_row_per_case(tmp_path):
    s = run_sweep(_sweep(), tmp_path)
    rows = _rows(s.results_csv)
    assert [float(r["param.amp"]) for r in rows] == [0.1, 0.2, 0.3, 0.4]
    assert all(r["status"] == "ok" and r["crossings"] == "0" for r in rows)
    bulges = [float(r["bulge"]) for r in rows]
    assert bulges == sorted(bulges) and 0 < bulges[0] < 0.1  # a larger wall bulge pulls the curve further
    for r in rows:
        assert (tmp_path / "cases" / r["case_id"] / "processed.json").is_file()
    assert s.results_parquet is not None and s.results_parquet.is_file()


def test_local_pool_and_dask_give_the_serial_rows(tmp_path):
    serial = _rows(run_sweep(_sweep(), tmp_path / "serial").results_csv)
    pool = _rows(run_sweep(_sweep(), tmp_path / "pool", workers=2).results_csv)
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cl:
        with distributed.Client(cl) as client:
            dask_rows = _rows(run_sweep(_sweep(), tmp_path / "dask", scheduler=client).results_csv)
    assert pool == serial
    assert dask_rows == serial


def test_rerun_skips_finished_cases_and_keeps_their_rows(tmp_path):
    first = run_sweep(_sweep(), tmp_path)
    stamp = {p: p.stat().st_mtime_ns for p in (tmp_path / "cases").glob("*/row.json")}
    again = run_sweep(_sweep(), tmp_path)
    assert (again.n_skipped, again.n_ok) == (4, 4)
    assert {p: p.stat().st_mtime_ns for p in (tmp_path / "cases").glob("*/row.json")} == stamp
    assert _rows(again.results_csv) == _rows(first.results_csv)
    # A grown sweep runs only the new case.
    grown = run_sweep(_sweep(overrides=[{"amp": 0.5}]), tmp_path)
    assert (grown.n_cases, grown.n_skipped, grown.n_ok) == (5, 4, 5)


def test_a_failing_case_is_recorded_and_the_sweep_carries_on(tmp_path):
    s = run_sweep(_sweep(overrides=[{"amp": 0.25, "fail": True}]), tmp_path, workers=2)
    rows = {float(r["param.amp"]): r for r in _rows(s.results_csv)}
    assert rows[0.25]["status"] == "error"
    assert "MbtopoError: case asked to fail (amp=0.25)" in rows[0.25]["error"]
    assert sum(r["status"] == "ok" for r in rows.values()) == 4 and (s.n_ok, s.n_failed) == (4, 1)


def test_a_killed_worker_loses_nothing(tmp_path):
    sw = _sweep(overrides=[{"amp": 0.35, "crash_once": True}])
    s = run_sweep(sw, tmp_path, workers=2)
    rows = _rows(s.results_csv)
    assert len(rows) == 5 and all(r["status"] == "ok" for r in rows)
    crashed = [r for r in rows if r["param.amp"] == "0.35"][0]
    assert (tmp_path / "cases" / crashed["case_id"] / ".crashed").exists()  # it did die once
    ref = _rows(run_sweep(_sweep(), tmp_path / "ref").results_csv)
    others = [{k: r[k] for k in ref[0]} for r in rows if r["param.amp"] != "0.35"]
    assert others == ref and all(r["param.crash_once"] == "" for r in rows if r["param.amp"] != "0.35")


def test_a_killed_dask_worker_loses_nothing(tmp_path):
    distributed = pytest.importorskip("distributed")
    sw = _sweep(overrides=[{"amp": 0.35, "crash_once": True}])
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cl:
        with distributed.Client(cl) as client:
            rows = _rows(run_sweep(sw, tmp_path, scheduler=client).results_csv)
    assert len(rows) == 5 and all(r["status"] == "ok" for r in rows)


def test_sweep_file_and_cli(tmp_path):
    (tmp_path / "base.toml").write_text('p = 8\nkv = 0.001\n')
    (tmp_path / "sweep.toml").write_text(
        '[sweep]\nbase_file = "base.toml"\nrunner = "batch_runners:flaky_case"\n'
        '[sweep.grid]\namp = [0.2, 0.4]\n')
    sw = load_sweep(tmp_path / "sweep.toml")
    assert [c.case for c in sw.cases()] == [{"p": 8, "kv": 0.001, "amp": 0.2}, {"p": 8, "kv": 0.001, "amp": 0.4}]
    env = dict(os.environ)
    out = subprocess.run([sys.executable, "-m", "mbtopo", "batch", str(tmp_path / "sweep.toml"),
                          "--out", str(tmp_path / "runs"), "--workers", "2"],
                         capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr
    assert "2 cases: 2 ok, 0 failed, 0 skipped" in out.stdout
    assert len(_rows(tmp_path / "runs" / "results.csv")) == 2


@pytest.mark.parametrize("text, message", [
    ("[other]\n", "expected one \\[sweep\\] table"),
    ("[sweep]\nbogus = 1\n", "unknown key\\(s\\) in \\[sweep\\]: bogus"),
    ("[sweep]\n[sweep.grid]\namp = 3\n", "sweep grid key 'amp': expected a non-empty list"),
    ("[sweep\n", "not valid TOML"),
    ('[sweep]\nbase_file = "missing.toml"\n', "missing.toml: no such file"),
    ('[sweep]\nrunner = "nowhere:nothing"\n', "runner 'nowhere:nothing' cannot be imported"),
])
def test_bad_sweep_files(tmp_path, text, message):
    f = tmp_path / "s.toml"
    f.write_text(text)
    with pytest.raises(SweepError, match=message):
        sw = load_sweep(f)
        sw.cases()
        run_sweep(sw, tmp_path / "out")


def test_ctrl_c_leaves_a_consistent_results_file(tmp_path):
    import signal
    import time

    (tmp_path / "sweep.toml").write_text(
        '[sweep]\nrunner = "batch_runners:flaky_case"\n[sweep.base]\np = 8\n'
        '[sweep.grid]\namp = [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4]\n')
    out = tmp_path / "runs"
    proc = subprocess.Popen([sys.executable, "-m", "mbtopo", "batch", str(tmp_path / "sweep.toml"), "--out", str(out),
                             "--workers", "1"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (out / "results.csv").exists():
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    rows = _rows(out / "results.csv")
    assert 1 <= len(rows) < 8
    assert all((out / "cases" / r["case_id"] / "row.json").is_file() for r in rows)
    assert not list(out.rglob(".*.tmp"))
    again = run_sweep(load_sweep(tmp_path / "sweep.toml"), out)
    assert (again.n_cases, again.n_ok, again.n_skipped) == (8, 8, len(rows))


def test_pipeline_sweep_over_a_case_file(tmp_path):
    # The default runner is the whole pipeline (mbtopo run); paths resolve from the sweep file.
    (tmp_path / "base.toml").write_text(
        '[topology]\nsource = "example:two_block_shape"\np = 8\n[grid]\nmax_cells = 300\n'
        '[export]\nformats = ["vtk"]\n')
    (tmp_path / "sweep.toml").write_text('[sweep]\nbase_file = "base.toml"\n[sweep.grid]\n"process.kv" = [0.0, 0.01]\n')
    s = run_sweep(load_sweep(tmp_path / "sweep.toml"), tmp_path / "runs")
    rows = _rows(s.results_csv)
    assert [r["status"] for r in rows] == ["ok", "ok"], [r["error"] for r in rows]
    assert [r["param.process.kv"] for r in rows] == ["0.0", "0.01"]
    for r in rows:
        assert float(r["after.total"]) < float(r["before.total"])
        assert (tmp_path / "runs" / "cases" / r["case_id"] / "grid.vtm").is_file()


def test_an_interrupted_case_is_not_finished_work_and_a_rerun_redoes_it(tmp_path):
    s = Sweep(base={"p": 8, "kv": 1e-3}, grid={"amp": [0.1, 0.2]}, runner="batch_runners:interrupted_once")
    first = run_sweep(s, tmp_path)
    rows = _rows(first.results_csv)
    assert [r["status"] for r in rows] == ["interrupted", "interrupted"] and first.n_ok == 0
    assert all("interrupted" in r["error"] and r["result.status"] == "interrupted" for r in rows)
    again = run_sweep(s, tmp_path)
    assert again.n_skipped == 0 and again.n_ok == 2
    assert [r["status"] for r in _rows(again.results_csv)] == ["ok", "ok"]


def test_a_death_before_the_case_folder_exists_is_recorded(tmp_path):
    """A worker can die before it makes its case folder (a spawned process that fails to start);
    the death is still recorded as an error row instead of the sweep stopping on the missing folder."""
    import json

    from mbtopo.batch.run import _record_death
    from mbtopo.batch.sweep import Case

    folder = tmp_path / "cases" / "abc"
    _record_death(Case(params={"amp": 0.1}, case={}, id="abc"), folder, "worker died")
    row = json.loads((folder / "row.json").read_text())
    assert row["status"] == "error" and row["error"] == "worker died" and row["param.amp"] == 0.1

"""``mbtopo process``: files in, processed topology out, a before/after table printed."""

from __future__ import annotations

from pathlib import Path

import pytest

from mbtopo.cli import main
from mbtopo.process import cost, diagnostics
from mbtopo.topology import load
from mbtopo.topology.examples import c3_naca0012


@pytest.mark.parametrize("method", ["lbfgs", "random", "anneal"])
def test_process_command(tmp_path: Path, capsys: pytest.CaptureFixture[str], method: str) -> None:
    src = c3_naca0012(p=12, n=40, lean_deg=17.0)
    src.save(tmp_path / "c3.json")
    out = tmp_path / "c3p.json"
    rc = main(["process", str(tmp_path / "c3.json"), "--out", str(out), "--method", method,
               "--trials-per-curve", "500", "--seed", "3", "--ke", "0.01", "--expansion", "log",
               "--normalise-cs"])
    assert rc == 0
    text = capsys.readouterr().out
    for label in ("C_t", "C_v", "C_s", "C_e", "corner angle min (deg)", f"{method}: "):
        assert label in text
    done = load(out)
    assert cost(done).total != cost(src).total
    assert diagnostics(done)["crossings"] == 0


def test_process_command_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    c3_naca0012(p=12, n=40).save(tmp_path / "c3.json")
    assert main(["process", str(tmp_path / "missing.json"), "--out", str(tmp_path / "o.json")]) == 2
    assert "cannot read topology file" in capsys.readouterr().err
    assert main(["process", str(tmp_path / "c3.json"), "--out", str(tmp_path / "o.json"), "--kv", "-1"]) == 1
    assert "weight kv must be a finite number >= 0" in capsys.readouterr().err
    assert not (tmp_path / "o.json").exists()


def test_process_command_resamples_to_p_and_shows_progress(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = c3_naca0012(p=12, n=40, lean_deg=17.0)
    src.save(tmp_path / "c3.json")
    out = tmp_path / "c3p.json"
    assert main(["process", str(tmp_path / "c3.json"), "--out", str(out), "--p", "20"]) == 0
    cap = capsys.readouterr()
    assert "processing (lbfgs)" in cap.err  # the progress bar, on stderr
    done = load(out)
    assert done.p == 20 and done.n_blocks == src.n_blocks and done.errors() == []
    q = tmp_path / "q.json"
    assert main(["process", str(tmp_path / "c3.json"), "--out", str(q), "--no-progress",
                 "--outer-iterations", "1", "--inner-iterations", "7"]) == 0
    cap = capsys.readouterr()
    assert "processing (" not in cap.err and "lbfgs: budget, 7 trials" in cap.out
    assert main(["process", str(tmp_path / "c3.json"), "--out", str(q), "--inner-iterations", "0"]) == 1
    assert "inner_iterations must be an integer >= 1, got 0" in capsys.readouterr().err
    assert main(["process", str(tmp_path / "c3.json"), "--out", str(tmp_path / "r.json"), "--p", "1"]) == 2
    assert "with_p: p must be an integer of at least 2, got 1" in capsys.readouterr().err
    assert not (tmp_path / "r.json").exists()

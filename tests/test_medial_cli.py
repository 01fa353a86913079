"""The ``mbtopo medial`` command."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from test_medial_cases import DATA, REAL

from mbtopo.cli import main

FILES = [str(DATA / f) for f in REAL["nlr7301"]]


def test_medial_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    out = tmp_path / "ma.json"
    assert main(["medial", *FILES, "--farfield", "box:5", "--out", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["format"] == "mbtopo-medial-axis/1" and d["loops"][0] == "farfield"
    assert sum(n["degree"] for n in d["nodes"]) == 2 * len(d["chains"])
    assert len(d["pruned"]) == 99 and set(d["hole_loops"]) == set(d["loops"][1:])
    assert all(len(c["xy"]) == len(c["radius"]) for c in d["chains"])
    assert "99 pruned" in capsys.readouterr().out


def test_medial_png_and_no_overwrite(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    out = tmp_path / "ma.png"
    assert main(["medial", FILES[0], "--farfield", "circle:5", "--out", str(out), "--no-prune"]) == 0
    assert out.read_bytes()[:4] == b"\x89PNG"
    assert main(["medial", FILES[0], "--out", str(out)]) != 0
    assert "file exists" in capsys.readouterr().err


def test_medial_bad_input_messages(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    assert main(["medial", FILES[0], "--out", str(tmp_path / "ma.txt")]) != 0
    assert "unknown output type '.txt'" in capsys.readouterr().err
    assert main(["medial", str(tmp_path / "missing.dat"), "--out", str(tmp_path / "ma.json")]) != 0
    assert "missing.dat" in capsys.readouterr().err
    assert main(["medial", FILES[0], "--samples", "1", "--out", str(tmp_path / "ma.json")]) != 0
    assert "samples_per_edge must be an integer >= 2, got 1" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())

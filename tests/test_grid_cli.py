"""The `mbtopo grid` command."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mbtopo.cli import main
from mbtopo.grid import MultiBlockGrid
from mbtopo.topology.examples import c3_naca0012


@pytest.fixture()
def topo_file(tmp_path: Path) -> Path:
    path = tmp_path / "c3.json"
    c3_naca0012(p=10).save(path)
    return path


def test_grid_command_writes_grid_and_prints_quality(topo_file: Path, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "g.npz"
    assert main(["grid", str(topo_file), "--out", str(out), "--max-cells", "2000", "--json",
                 "--plot", str(tmp_path / "g.png")]) == 0
    rep = json.loads(capsys.readouterr().out)
    g = MultiBlockGrid.load(out)
    assert rep["n_cells"] == g.n_cells <= 2000 and rep["min_jacobian"] > 0
    assert (tmp_path / "g.png").stat().st_size > 0


def test_grid_command_reports_conflicting_counts(topo_file: Path, tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["grid", str(topo_file), "--out", str(tmp_path / "g.npz"), "--count", "1=10",
               "--count", "3=12"])
    assert rc == 2
    assert "curve 1 was given 10 and curve 3 12" in capsys.readouterr().err
    assert not (tmp_path / "g.npz").exists()


def test_grid_command_bad_count_syntax(topo_file: Path, tmp_path: Path,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["grid", str(topo_file), "--out", str(tmp_path / "g.npz"), "--count", "x"]) == 2
    assert "expected CURVE=N" in capsys.readouterr().err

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


def test_check_command_reports_grid_quality(topo_file: Path, tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    from mbtopo.grid import quality

    out = tmp_path / "g.npz"
    assert main(["grid", str(topo_file), "--out", str(out), "--max-cells", "2000"]) == 0
    capsys.readouterr()
    assert main(["check", str(out), "--json", "--histograms", str(tmp_path / "h.png")]) == 0
    rep = json.loads(capsys.readouterr().out)
    q = quality(MultiBlockGrid.load(out))
    assert rep["valid"] is True and rep["folded_cells_by_block"] == {} and rep["interface_mismatch"] == 0.0
    assert {k: rep[k] for k in q} == q
    assert (tmp_path / "h.png").stat().st_size > 0
    w = rep["worst"]
    assert {k: w[k]["value"] for k in w} == {k: q[k] for k in w}
    assert main(["check", str(out)]) == 0
    text = capsys.readouterr().out
    assert "valid: 3 blocks" in text and "max_non_orthogonality_deg" in text
    b, (i, j) = w["max_skewness"]["block"], w["max_skewness"]["cell"]
    assert f"block {b} cell ({i}, {j}) near (" in next(ln for ln in text.splitlines() if "max_skewness" in ln)


def test_check_command_names_folded_cells_and_unreadable_grids(tmp_path: Path,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    import numpy as np

    from mbtopo.grid.multiblock import Patch

    b = np.stack(np.meshgrid([0.0, 1.0, 2.0], [0.0, 1.0], indexing="ij"), axis=-1)
    b[1, 1] = [2.5, 1.0]  # past the second cell's top right corner: that cell is folded
    g = MultiBlockGrid([b], [np.arange(6).reshape(3, 2)], [], [Patch("w", "wall", 0, 0, 0)])
    path = g.save(tmp_path / "folded.npz")
    assert main(["check", str(path)]) == 1
    assert "INVALID" in (text := capsys.readouterr().out) and "folded cells (a corner Jacobian <= 0): block 0: 1" in text
    (tmp_path / "junk.npz").write_text("not a grid")
    assert main(["check", str(tmp_path / "junk.npz")]) == 2
    assert "cannot read grid file" in capsys.readouterr().err
    assert main(["check", str(tmp_path / "missing.npz")]) == 2
    assert "no such grid file" in capsys.readouterr().err

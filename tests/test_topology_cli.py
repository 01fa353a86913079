"""mbtopo check and mbtopo plot on topology files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mbtopo.cli import main
from mbtopo.topology import Topology, examples
from mbtopo.topology.jsonio import to_dict


def test_check_valid_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = examples.o8_naca0012(p=20, n=40).save(tmp_path / "o8.json")
    assert main(["check", str(f), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["valid"] is True and rep["errors"] == []
    assert (rep["n_blocks"], rep["n_curves"], rep["n_vertices"], rep["n_free_vertices"]) == (8, 20, 12, 4)
    assert rep["valence_histogram"] == {"3": 8, "4": 4}
    ang = rep["corner_angles_deg"]
    assert set(ang) == {"min", "max", "mean_abs_dev_from_90", "max_abs_dev_from_90"}
    assert 0 < ang["min"] <= ang["max"] < 360 and ang["mean_abs_dev_from_90"] <= ang["max_abs_dev_from_90"]
    # O8: no free vertex of valence other than 4; the trailing edge (two blocks in about 344 deg)
    # is the one singular boundary vertex
    assert rep["singularities"] == []
    assert [(d["vertex"], d["blocks"]) for d in rep["boundary_singularities"]] == [(0, 2)]
    assert rep["boundary_singularities"][0]["xy"] == [1.0, 0.0]
    assert main(["check", str(f)]) == 0
    assert "1 singular: fixed vertices with other than round(angle/90) blocks (0 at (1, 0), blocks 2)" in \
        capsys.readouterr().out


def test_check_invalid_exit_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    t = examples.two_block_shape(p=4)
    bad = Topology.from_blocks(t.domain, t.vertices, t.blocks[:1], p=4)
    f = bad.save(tmp_path / "gap.json")
    assert main(["check", str(f), "--json"]) == 1
    rep = json.loads(capsys.readouterr().out)
    assert rep["valid"] is False
    assert any(e.startswith("blocks do not tile the domain") for e in rep["errors"])
    assert main(["check", str(f)]) == 1
    out = capsys.readouterr().out
    assert "INVALID" in out and "error: blocks do not tile the domain" in out


def test_check_unreadable_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(tmp_path / "none.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "none.json: cannot read topology file" in err[0]
    d = to_dict(examples.two_block_shape(p=4))
    del d["curves"][0]["ends"]
    f = tmp_path / "broken.json"
    f.write_text(json.dumps(d))
    assert main(["check", str(f), "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "field 'curves[0].ends': missing" in captured.err


def test_plot_command_writes_png_and_svg(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = examples.c3_naca0012(p=12, n=30).save(tmp_path / "c3.json")
    assert main(["plot", str(f), "--angles", "--labels"]) == 0
    png = tmp_path / "c3.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    svg = tmp_path / "zoom.svg"
    assert main(["plot", str(f), "-o", str(svg), "--before", str(f), "--view=-0.5,-1,2,1"]) == 0
    assert svg.read_text().lstrip().startswith("<?xml") and svg.stat().st_size > 1000
    assert main(["plot", str(f), "-o", str(tmp_path / "x.pdf")]) == 1
    assert "figure format must be .png or .svg" in capsys.readouterr().err

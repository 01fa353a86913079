"""`mbtopo run`: case files, the pipeline from a topology file, and clear errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mbtopo.cli import main
from mbtopo.pipeline import CaseFileError, load_case, run_case
from mbtopo.topology import examples, load

CASES = Path(__file__).resolve().parents[1] / "examples" / "cases"


def _write(tmp_path, text):
    f = tmp_path / "case.toml"
    f.write_text(text)
    return f


def test_run_from_a_topology_file(tmp_path):
    examples.o8_naca0012(p=10, n=30).save(tmp_path / "t.json")
    f = _write(tmp_path, '[topology]\nsource = "t.json"\n[process]\nmethod = "lbfgs"\n'
                         '[grid]\nmax_cells = 1500\nwall_spacing = 1e-3\n[export]\nformats = ["blockmesh", "su2"]\n')
    s = run_case(f, tmp_path / "out", progress=False, echo=lambda *a: None)
    out = tmp_path / "out"
    for name in ("domain.png", "topology.json", "topology.png", "topology_near.png", "processed.json",
                 "processed.png", "processed_near.png", "grid.npz", "summary.json"):
        assert (out / name).is_file(), name
    assert (out / s["exports"]["su2"]).is_file() and (out / s["exports"]["blockmesh"]).is_file()
    assert s["after"]["total"] < s["before"]["total"] and 0 < s["n_cells"] <= 1500
    from mbtopo.grid import MultiBlockGrid, quality

    q = quality(MultiBlockGrid.load(out / "grid.npz"))
    assert [s[k] for k in ("max_skewness", "max_aspect_ratio", "max_non_orthogonality_deg")] == \
        [q[k] for k in ("max_skewness", "max_aspect_ratio", "max_non_orthogonality_deg")]
    assert {k: w["value"] for k, w in s["worst"].items()} == {k: q[k] for k in s["worst"]} and len(s["worst"]) == 3
    assert json.loads((out / "summary.json").read_text())["n_blocks"] == 8


def test_a_blockmesh_export_blockmesh_would_reject_is_skipped_with_the_reason(tmp_path):
    """One valid block whose corners are a dart blockMesh refuses: the run goes on and the
    summary (and the echo) say why there is no blockMeshDict."""
    from io_cases import dart

    dart(0.4).save(tmp_path / "t.json")
    f = _write(tmp_path, '[topology]\nsource = "t.json"\n[process]\nenabled = false\n'
                         '[grid]\nenabled = false\n[export]\nformats = ["blockmesh"]\n')
    lines: list[str] = []
    s = run_case(f, tmp_path / "out", progress=False, echo=lambda *a: lines.append(" ".join(map(str, a))))
    why = s["export_skipped"]["blockmesh"]
    assert why.startswith("not written: blockMesh would reject 1 processed blocks (first 0")
    assert f"blockmesh: {why}" in lines
    assert s["exports"] == {} and not (tmp_path / "out" / "blockmesh").exists()
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["export_skipped"] == {"blockmesh": why}


@pytest.mark.parametrize("text, msg", [
    ('[topology]\nsource = "example:o8_naca0012"\ncolour = 1\n', "unknown key topology.colour"),
    ('[topology]\nsource = "example:o8_naca0012"\n[process]\nkv = "big"\n', "process.kv = 'big' has the wrong type"),
    ('[topology]\nsource = "example:o8_naca0012"\n[process]\nmethod = "magic"\n', "process.method = 'magic'"),
    ('[topology]\nsource = "example:o8_naca0012"\n[process]\nslide_boundary = 1\n',
     "process.slide_boundary = 1 has the wrong type"),
    ('[topology]\nsource = "example:o8_naca0012"\n[export]\nformats = ["fluent"]\n', "export.formats has 'fluent'"),
    ('[topo]\n', "unknown table [topo]"),
    ('[topology]\np = 10\n', "missing key topology.source"),
    ('[topology\n', "not valid TOML"),
])
def test_bad_case_files_name_the_key_and_the_file(tmp_path, text, msg):
    f = _write(tmp_path, text)
    with pytest.raises(CaseFileError) as e:
        load_case(f)
    assert msg in str(e.value) and str(f) in str(e.value)


def test_run_cli_error_is_one_line_with_nonzero_exit(tmp_path, capsys):
    f = _write(tmp_path, '[topology]\nsource = "example:o8_naca0012"\n[grid]\ncells = 3\n')
    assert main(["run", str(f), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown key grid.cells" in err
    assert main(["run", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "o")]) == 2


def test_every_example_case_file_loads():
    files = sorted(CASES.glob("*.toml"))
    assert len(files) == 10
    for f in files:
        assert load_case(f)["topology"]["source"] is not None


def test_auto_topology_from_geometry_alone(tmp_path):
    data = Path(__file__).parent / "data" / "uiuc_single" / "naca0012.dat"
    case = tmp_path / "auto.toml"
    case.write_text(f'[geometry]\nelements = ["{data}"]\nfarfield = "box:5"\n'
                    '[topology]\nsource = "auto"\np = 8\n[process]\nenabled = false\n'
                    '[grid]\nenabled = false\n[export]\nformats = []\n')
    s = run_case(case, tmp_path / "out", progress=False, echo=lambda *a: None)
    topo = load(tmp_path / "out" / "topology.json")
    assert topo.n_blocks == s["n_blocks"] > 0
    topo.validate()


def test_near_figures_only_where_the_far_field_dwarfs_the_elements() -> None:
    """The close-up of the elements is written for a box far field (o8: a square of side 10
    round a unit chord), not for a domain the elements fill (two_block_shape: none)."""
    from mbtopo.pipeline import _near_window

    w = _near_window(examples.o8_naca0012(p=5, n=30).domain)
    assert w is not None and w[0] < 0.0 < 1.0 < w[2] and w[1] < 0.0 < w[3]
    assert _near_window(examples.two_block_shape(p=5).domain) is None


def test_a_bad_figure_window_is_refused() -> None:
    from mbtopo import plot
    from mbtopo.errors import ExportError

    with pytest.raises(ExportError, match=r"figure window must be \(x0, y0, x1, y1\) with x1 > x0"):
        plot.topology(examples.two_block_shape(p=5), window=(1.0, 0.0, 0.0, 1.0))


def test_case_file_slide_boundary(tmp_path):
    """process.slide_boundary = true lets the loop vertices slide (false, the default, keeps them)."""
    import numpy as np

    base = ('[topology]\nsource = "example:c3_naca0012"\np = 12\n[grid]\nenabled = false\n'
            '[export]\nplots = false\n[process]\nmethod = "lbfgs"\n')
    run_case(_write(tmp_path, base), tmp_path / "f", progress=False, echo=lambda *a: None)
    src, fixed = load(tmp_path / "f" / "topology.json"), load(tmp_path / "f" / "processed.json")
    run_case(_write(tmp_path, base + "slide_boundary = true\n"), tmp_path / "s", progress=False,
             echo=lambda *a: None)
    slid = load(tmp_path / "s" / "processed.json")
    on_loops = src.vertex_fixed
    assert np.array_equal(fixed.vertices[on_loops], src.vertices[on_loops])
    assert not np.array_equal(slid.vertices[on_loops], src.vertices[on_loops]) and slid.errors() == []

"""The gallery at reduced N: every case runs and its qualitative claim is checked on what it measured."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from mbtopo.cli import main
from mbtopo.gallery import CASES, run_gallery


#: The two 30P-30N cases: the pipeline runs the automatic topology (minutes), and high_lift's
#: 82-block hand-made start takes about 30 s even with --quick (most of it L-BFGS at p = 30), so
#: both run behind the slow marker (tests/test_gallery_highlift.py checks high_lift's start and a
#: reduced-N run by default); every other case runs by default.
SLOW_CASES = ("high_lift", "auto_pipeline")
FAST_CASES = [name for name in CASES if name not in SLOW_CASES]


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("gallery")
    return out, run_gallery(out, quick=True, cases=FAST_CASES, echo=lambda *a: None)


def _case(res, name):
    return next(c for c in res["cases"] if c["name"] == name)


def test_every_case_ran_and_wrote_the_index(quick):
    out, res = quick
    assert [c["name"] for c in res["cases"]] == FAST_CASES
    assert json.loads((out / "results.json").read_text())["quick"] is True
    page = (out / "index.html").read_text()
    for c in res["cases"]:
        assert not c["status"].startswith("failed"), c["status"]
        for r in c["runs"]:
            for f in r["figures"]:
                assert (out / c["name"] / f).is_file()
                assert f"src='{c['name']}/{f}'" in page


def test_kv_sweep_is_monotone_in_the_end_angle(quick):
    m = _case(quick[1], "two_block_kv")["measures"]["random"]
    d = m["end_angle_max_dev_deg"]
    assert m["monotone"] and d[-1] < d[0]


def test_shape_following_bulge_grows_towards_the_curved_wall(quick):
    b = _case(quick[1], "shape_following")["measures"]["bulge"]
    assert all(y >= x for x, y in zip(b, b[1:])) and b[-1] > b[0]


def test_c3_trailing_edge_corners_improve(quick):
    m = _case(quick[1], "c3_te")["measures"]["random"]
    assert m["te_max_dev_after"] < m["te_max_dev_before"]


@pytest.mark.parametrize("name", ["nozzle", "cavity", "marine"])
def test_hand_made_cases_improve(quick, name):
    c = _case(quick[1], name)
    assert c["holds"] and all(r["crossings"] == 0 for r in c["runs"])


def test_williams_starts_both_valid(quick):
    c = _case(quick[1], "williams")
    assert {r["variant"] for r in c["runs"]} == {"A", "B"} and c["measures"]["valid"]


def test_paragraphs_quote_the_measured_numbers(quick):
    c = _case(quick[1], "o8_ke")
    for r in c["measures"]["ring_radius"]:
        assert f"{r:.3f}" in c["paragraph"]


@pytest.mark.slow
def test_30p30n_cases_run(tmp_path):
    res = run_gallery(tmp_path, quick=True, cases=list(SLOW_CASES), echo=lambda *a: None)
    for c in res["cases"]:
        assert not c["status"].startswith("failed"), c["status"]
        assert c["status"] != "needs the automatic topology"
    hl = _case(res, "high_lift")
    assert hl["holds"] and all(r["crossings"] == 0 for r in hl["runs"])
    n_blocks = int(re.search(r"Here \((\d+) blocks", hl["paragraph"]).group(1))
    assert 70 <= n_blocks <= 90


def test_gallery_cli_unknown_case_is_one_line(tmp_path, capsys):
    assert main(["gallery", "--out", str(tmp_path), "--case", "nope"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown gallery case(s) nope" in err


def test_williams_data_ships_inside_the_package(monkeypatch, tmp_path):
    # an installed wheel has no tests/ folder: the gallery reads mbtopo/data/williams
    import mbtopo
    from mbtopo.errors import InvalidGeometryError
    from mbtopo.gallery.shapes import williams, williams_files

    monkeypatch.delenv("MBTOPO_WILLIAMS_DIR", raising=False)
    files = williams_files()
    package = Path(mbtopo.__file__).resolve().parent
    assert all(f.is_file() and package in f.parents for f in files)
    assert (files[0].parent / "LICENSE").is_file()
    monkeypatch.setenv("MBTOPO_WILLIAMS_DIR", str(tmp_path))
    assert williams_files()[0] == tmp_path / "williams_main.dat"
    with pytest.raises(InvalidGeometryError, match="williams_main.dat not found"):
        williams("A")

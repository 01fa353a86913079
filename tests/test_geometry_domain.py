"""Domain construction from files, validation on construction, the ``mbtopo domain`` command."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from mbtopo.cli import main as cli_main
from mbtopo.errors import InvalidGeometryError
from mbtopo.geometry import Domain, Loop, box, circle, naca, read_airfoil

DATA = Path(__file__).parent / "data"
P30 = [DATA / "30p30n" / f"30P-30N-{e}-raw.dat" for e in ("Slat", "Main", "Flap")]
NLR = [DATA / "nlr7301" / "NLR7301MainECARP.dat", DATA / "nlr7301" / "NLR7301FlapECARP.dat"]
WIL = [DATA / "williams" / "williams_main.dat", DATA / "williams" / "williams_flap.dat"]


@pytest.mark.parametrize("files", [P30, NLR, WIL, [DATA / "30p30n" / f"30P-30N-{e}-Normalized.dat"
                                                   for e in ("Slat", "Main", "Flap")]], ids=["30p30n", "nlr", "williams", "30p30n-norm"])
@pytest.mark.parametrize("ff", [box(20), circle(20), "c:20"], ids=str)
def test_real_multi_element_configurations_are_valid_domains(files: list[Path], ff: object) -> None:
    dom = Domain.from_files(files, farfield=ff)  # type: ignore[arg-type]
    assert [e.name for e in dom.elements] == [f.stem for f in files]
    assert dom.outer.name == "farfield" and dom.outer.kind == "outer"
    assert dom.area == pytest.approx(dom.outer.area - sum(read_airfoil(f).area for f in files), rel=1e-12)


def test_names_and_default_farfield() -> None:
    dom = Domain.from_files(NLR, names=["main", "flap"])
    assert [lp.name for lp in dom.loops] == ["farfield", "main", "flap"]
    assert len(dom.outer) == 4  # default: box(chords=20)
    with pytest.raises(InvalidGeometryError, match="1 names for 2 files"):
        Domain.from_files(NLR, names=["main"])
    with pytest.raises(InvalidGeometryError, match="no files given"):
        Domain.from_files([])
    with pytest.raises(InvalidGeometryError, match=r"unknown kind 'hexagon'"):
        Domain.from_files(NLR, farfield="hexagon:3")
    with pytest.raises(InvalidGeometryError, match=r"loop names must be unique; repeated: NLR7301MainECARP"):
        Domain.from_files([NLR[0], NLR[0]])


def test_the_same_element_twice_overlaps() -> None:
    with pytest.raises(InvalidGeometryError, match=r"elements 'a' and 'b' (overlap|touch)"):
        Domain.from_files([NLR[0], NLR[0]], names=["a", "b"])


@pytest.mark.parametrize(("deg", "scale", "offset"), [(0, 1, (0, 0)), (37, 2.5, (10, -3)), (-90, 1e-2, (0, 1e2))])
def test_domain_area_is_invariant_under_similarity(deg: float, scale: float, offset: tuple) -> None:
    els = [read_airfoil(f) for f in P30]
    moved = [e.transformed(scale=scale, angle_deg=deg, offset=offset) for e in els]
    a = Domain.with_farfield(els, circle(20))
    b = Domain.with_farfield(moved, circle(20))
    # The circle's polygon is rotation invariant only up to its vertex phase; compare the
    # element parts and the circle's exact scaling.
    assert b.outer.area == pytest.approx(scale ** 2 * a.outer.area, rel=1e-9)
    for e, m in zip(a.elements, b.elements):
        # Moving an element far from the origin rounds each coordinate to eps * |x|max, which
        # changes the area by up to perimeter * eps * |x|max; allow 10 times that.
        rel = 10 * np.finfo(float).eps * max(1.0, np.abs(m.points).max()) * m.length / m.area
        assert m.area == pytest.approx(scale ** 2 * e.area, rel=rel)
        assert m.features.tolist() == e.features.tolist()


def test_element_called_farfield_is_rejected() -> None:
    with pytest.raises(InvalidGeometryError, match="may not be called 'farfield'"):
        Domain.with_farfield([naca("0012", 20, name="farfield")])


def test_constructor_validates() -> None:
    outer = Loop("farfield", [[-1, -1], [1, -1], [1, 1], [-1, 1]], kind="outer")
    with pytest.raises(InvalidGeometryError, match=r"element 'naca0012' crosses the far field 'farfield' at \(1, "):
        Domain(outer, [naca("0012", 30).transformed(offset=(0.5, 0))])


def test_cli_domain_text(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli_main(["domain", *map(str, P30), "--farfield", "circle:15"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("domain: 3 element(s) in far field circle:15, flow area ")
    for f in P30:
        assert f.stem in out


def test_cli_domain_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli_main(["domain", *map(str, NLR), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["farfield"] == "box:20"
    assert [lp["name"] for lp in d["loops"]] == ["farfield", "NLR7301MainECARP", "NLR7301FlapECARP"]
    dom = Domain.from_files(NLR)
    assert d["area"] == pytest.approx(dom.area, rel=1e-15)
    assert [lp["points"] for lp in d["loops"]] == [len(lp) for lp in dom.loops]
    assert d["loops"][1]["features"] == dom.elements[0].features.tolist()
    assert np.allclose(d["bbox"], dom.bbox)


def test_cli_domain_errors(capsys: pytest.CaptureFixture[str]) -> None:
    bad = DATA / "bad" / "non_numeric.dat"
    assert cli_main(["domain", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mbtopo domain: error: ") and f"{bad}:5: non-numeric line" in err
    assert cli_main(["domain", str(NLR[0]), "--farfield", "box:x"]) == 2
    assert "size 'x' is not a number" in capsys.readouterr().err

"""Far-field specifications: parsing, sizing by overall chord, centring, shapes."""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo.errors import InvalidGeometryError
from mbtopo.geometry import FarField, box, c_shape, circle, naca, overall_chord, parse_farfield
from mbtopo.geometry.farfield import _diameter


@pytest.mark.parametrize(("text", "kind", "chords"), [("box:20", "box", 20.0), ("circle:15", "circle", 15.0),
                                                      ("c:30", "c", 30.0), (" BOX : 2.5 ", "box", 2.5)])
def test_parse(text: str, kind: str, chords: float) -> None:
    ff = parse_farfield(text)
    assert (ff.kind, ff.chords) == (kind, chords)
    assert parse_farfield(str(ff)) == ff


@pytest.mark.parametrize(("text", "msg"), [
    ("square:20", r"unknown kind 'square'"), ("box", r"missing size"), ("box:", r"size '' is not a number"),
    ("box:abc", r"size 'abc' is not a number"), ("circle:-3", r"size must be a finite number of chords >= 1"),
    ("c:nan", r"finite number"), ("box:0.5", r">= 1"), ("", r"unknown kind ''"), ("box:20:3", r"not a number"),
])
def test_parse_errors(text: str, msg: str) -> None:
    with pytest.raises(InvalidGeometryError, match=r"^far field .*: .*" + msg):
        parse_farfield(text)


def test_bad_specs() -> None:
    with pytest.raises(InvalidGeometryError, match="far-field kind must be"):
        FarField("oval")  # type: ignore[arg-type]
    with pytest.raises(InvalidGeometryError, match="positive number of chords"):
        box(0)
    with pytest.raises(InvalidGeometryError, match="n must be at least 8"):
        circle(10, n=4)
    with pytest.raises(InvalidGeometryError, match="at least one element"):
        box().build([])


def test_overall_chord_equals_brute_force() -> None:
    rng = np.random.default_rng(1)
    a = naca("4412", 60).transformed(angle_deg=33)
    b = naca("0012", 40, chord=0.3).transformed(offset=(0.9, -0.2), name="b")
    pts = np.vstack([a.points, b.points])
    d = pts[:, None] - pts[None]
    assert overall_chord([a, b]) == pytest.approx(float(np.sqrt((d ** 2).sum(-1).max())), rel=1e-14)
    for _ in range(50):  # rotating calipers against brute force on random convex polygons
        t = np.sort(rng.random(int(rng.integers(3, 40))) * 2 * np.pi)
        H = np.column_stack([np.cos(t) * rng.uniform(0.2, 3), np.sin(t)])
        dd = H[:, None] - H[None]
        assert _diameter(H) == pytest.approx(float(np.sqrt((dd ** 2).sum(-1).max())), rel=1e-14)


@pytest.mark.parametrize("ff", [box(20), circle(20), c_shape(20), c_shape(10, wake=4)], ids=str)
def test_build_sizes_and_centres_by_overall_chord(ff: FarField) -> None:
    els = [naca("2412", 50, chord=2.0).transformed(offset=(3, 1), name="m"),
           naca("0012", 30, chord=0.6).transformed(angle_deg=-25, offset=(5.1, 0.8), name="f")]
    c = overall_chord(els)
    allp = np.vstack([e.points for e in els])
    centre = 0.5 * (allp.min(0) + allp.max(0))
    lp = ff.build(els)
    assert (lp.name, lp.kind) == ("farfield", "outer") and not lp.is_clockwise
    x0, y0, x1, y1 = lp.bbox
    R = ff.chords * c
    assert y0 == pytest.approx(centre[1] - R, rel=1e-12) and y1 == pytest.approx(centre[1] + R, rel=1e-12)
    assert x0 == pytest.approx(centre[0] - R, rel=1e-12)
    wake = R if ff.kind != "c" or ff.wake is None else ff.wake * c
    assert x1 == pytest.approx(centre[0] + wake, rel=1e-12)
    r = np.hypot(*(lp.points - centre).T)
    if ff.kind == "circle":
        assert np.allclose(r, R, rtol=1e-12) and len(lp) == ff.n and len(lp.features) == 0
    if ff.kind == "box":
        assert len(lp) == 4 and len(lp.features) == 4
    if ff.kind == "c":
        upstream = lp.points[:, 0] < centre[0] - 1e-9 * R
        assert np.allclose(r[upstream], R, rtol=1e-12)
        assert len(lp.features) == 2  # the two downstream corners; the arc joins the sides tangentially


def test_invariance_under_moving_the_elements() -> None:
    a = naca("0012", 40)
    ff = circle(10)
    one = ff.build([a])
    moved = ff.build([a.transformed(scale=3.0, offset=(7, -2))])
    assert moved.area == pytest.approx(9.0 * one.area, rel=1e-12)

"""Element placement and flap/slat deployment by deflection, gap and overlap."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mbtopo.errors import InvalidGeometryError
from mbtopo.geometry import (chord_angle, deploy, leading_edge, measure_deployment, naca, place, read_airfoil,
                             trailing_edge, validate_loops)

DATA = Path(__file__).parent / "data"


def test_place_positive_angle_is_clockwise_trailing_edge_down() -> None:
    flap = naca("0012", 40)
    out = place(flap, angle_deg=30.0, hinge=(0.0, 0.0))
    te = trailing_edge(out).point
    assert te == pytest.approx((np.cos(np.radians(30)), -np.sin(np.radians(30))), abs=1e-14)
    assert chord_angle(out) == pytest.approx(-30.0, abs=1e-12)


@pytest.mark.parametrize(("scale", "angle", "hinge", "offset"), [
    (1.0, 0.0, (0, 0), (0, 0)), (0.3, 25.0, (0.25, 0.0), (0.9, -0.1)), (4.0, -70.0, (1, 2), (-3, 5)),
    (1e-3, 180.0, (0, 0), (1e3, 0))])
def test_place_keeps_area_and_features(scale: float, angle: float, hinge: tuple, offset: tuple) -> None:
    lp = read_airfoil(DATA / "uiuc_single" / "naca0012.dat")  # blunt: two features
    out = place(lp, scale=scale, angle_deg=angle, hinge=hinge, offset=offset, name="moved")
    assert out.name == "moved"
    assert out.area == pytest.approx(scale ** 2 * lp.area, rel=1e-12)
    assert out.features.tolist() == lp.features.tolist()
    # The hinge maps to itself plus the offset.
    c, s = np.cos(np.radians(-angle)), np.sin(np.radians(-angle))
    p0 = lp.points[0]
    want = (np.array([[c, -s], [s, c]]) @ (p0 - hinge)) * scale + np.asarray(hinge) + offset
    assert out.points[0] == pytest.approx(want, abs=1e-12 * max(1.0, scale * 1e3))
    assert chord_angle(out) == pytest.approx(((chord_angle(lp) - angle + 180) % 360) - 180, abs=1e-9)


def test_place_rejects_bad_numbers() -> None:
    with pytest.raises(InvalidGeometryError, match="scale must be positive"):
        place(naca("0012", 20), scale=-1)
    with pytest.raises(InvalidGeometryError, match="angle_deg must be finite"):
        place(naca("0012", 20), angle_deg=float("nan"))


CASES = [(deflection, gap, overlap) for deflection in (0.0, 10.0, 32.5) for gap, overlap in
         ((0.01, 0.0), (0.026, 0.053), (0.05, 0.02), (0.015, -0.01))]


@pytest.mark.parametrize(("deflection", "gap", "overlap"), CASES)
def test_deploy_flap_gives_requested_gap_overlap_deflection(deflection: float, gap: float, overlap: float) -> None:
    main = read_airfoil(DATA / "nlr7301" / "NLR7301MainECARP.dat", name="main")
    flap = read_airfoil(DATA / "nlr7301" / "NLR7301FlapECARP.dat", name="flap")
    out = deploy(flap, main, deflection, gap, overlap)
    m = measure_deployment(out, main, "flap")
    assert abs(m.deflection_deg - deflection) < 1e-9
    assert abs(m.gap - gap) < 1e-9
    assert abs(m.overlap - overlap) < 1e-9
    assert out.area == pytest.approx(flap.area, rel=1e-12)
    assert trailing_edge(out).point[1] < trailing_edge(main).point[1]  # flap below the main TE
    validate_loops(None, [main, out])  # a real configuration: no overlap


@pytest.mark.parametrize(("deflection", "gap", "overlap"), [(20.0, 0.02, 0.03), (35.0, 0.03, 0.05), (0.0, 0.01, 0.0)])
def test_deploy_slat(deflection: float, gap: float, overlap: float) -> None:
    main = naca("2412", 80, name="main")
    slat = naca("0012", 40, chord=0.15, name="slat")
    out = deploy(slat, main, deflection, gap, overlap, kind="slat")
    m = measure_deployment(out, main, "slat")
    assert abs(m.deflection_deg - deflection) < 1e-9
    assert abs(m.gap - gap) < 1e-9
    assert abs(m.overlap - overlap) < 1e-9
    assert trailing_edge(out).point[1] > 0  # above the main element
    validate_loops(None, [main, out])


def test_measured_nlr7301_gap_matches_the_literature() -> None:
    # The literature gives a 2.6 % chord gap for this configuration; measured from the files as given.
    main = read_airfoil(DATA / "nlr7301" / "NLR7301MainECARP.dat")
    flap = read_airfoil(DATA / "nlr7301" / "NLR7301FlapECARP.dat")
    m = measure_deployment(flap, main)
    assert m.gap == pytest.approx(0.026, abs=0.001)
    assert leading_edge(flap)[0] < trailing_edge(main).point[0]  # positive overlap


def test_deploy_errors() -> None:
    main = naca("2412", 60, name="main")
    flap = naca("0012", 30, chord=0.3, name="flap")
    with pytest.raises(InvalidGeometryError, match="gap must be positive"):
        deploy(flap, main, 20, 0.0, 0.01)
    with pytest.raises(InvalidGeometryError, match="kind must be 'flap' or 'slat'"):
        deploy(flap, main, 20, 0.01, 0.01, kind="aileron")  # type: ignore[arg-type]
    with pytest.raises(InvalidGeometryError, match=r"gap 0\.001 cannot be reached at overlap -0\.2; the smallest "
                       r"gap possible is 0\.2"):
        deploy(flap, main, 0, 0.001, -0.2)
    with pytest.raises(InvalidGeometryError, match="overlap must be finite"):
        deploy(flap, main, 20, 0.01, float("inf"))

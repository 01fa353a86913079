"""Plane sections of surface meshes (trimesh) as element loops."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from mbtopo.errors import InvalidGeometryError
from mbtopo.geometry import Domain, Loop, mesh_section, naca, trailing_edge
from mbtopo.geometry.section import extrude, plane_basis


def _on_polyline(q: np.ndarray, lp: Loop) -> np.ndarray:
    """Distance of each point of q to the closed polyline lp."""
    return np.array([lp.project(p)[1] for p in q])


# The section of a prism by a plane across its axis is its cross-section exactly: a cut point
# is a + t (b - a) on a mesh edge whose ends a, b share (x, y) (vertical edges) or lie on one
# straight side segment (the side diagonals), so it is off the polyline *of the stored vertices*
# only by the rounding of that interpolation, a few float64 ulps: EXACT = 1e-13 at chord ~1.
# STL and PLY store vertices as float32 (OBJ as 8 decimals), so against the true aerofoil each
# coordinate is off by up to half a float32 ulp: F32 = sqrt(2) * spacing(float32(|x|max)) / 2.
EXACT = 1e-13


def _f32(lp: Loop) -> Loop:
    return Loop(lp.name, lp.points.astype(np.float32).astype(np.float64), kind=lp.kind)


def _tol32(lp: Loop) -> float:
    return float(np.sqrt(2.0) * np.spacing(np.float32(np.abs(lp.points).max())) / 2.0)


@pytest.mark.parametrize("suffix", [".stl", ".obj", ".ply"])
def test_section_of_extruded_naca0012_is_the_aerofoil(tmp_path: Path, suffix: str) -> None:
    foil = naca("0012", 80, name="wing")
    f = tmp_path / f"wing{suffix}"
    extrude(foil, span=3.0).export(f)
    (lp,) = mesh_section(f, (0.0, 0.0, 0.37), (0.0, 0.0, 1.0))
    assert lp.name == "wing" and lp.kind == "element"
    tol = _tol32(foil)
    assert _on_polyline(lp.points, foil).max() <= tol          # every section point on the aerofoil
    assert _on_polyline(foil.points, lp).max() <= tol          # and every aerofoil vertex on the section
    if suffix != ".obj":  # float32 vertices: exact against the float32-rounded aerofoil
        assert _on_polyline(lp.points, _f32(foil)).max() < EXACT
        assert _on_polyline(_f32(foil).points, lp).max() < EXACT
    assert lp.area == pytest.approx(foil.area, abs=foil.length * tol)
    assert trailing_edge(lp).point == pytest.approx((1.0, 0.0), abs=tol)


def test_section_of_a_swept_mesh_uses_the_documented_basis(tmp_path: Path) -> None:
    # Span along global x: the mesh is the z-extrusion mapped by (x, y, z) -> (z, x, y).
    # Normal +x gives u = y (x is too close to the normal), v = n x u = z, so the 2-D
    # section coordinates are the aerofoil's own (x, y).
    foil = naca("4412", 60, name="w")
    mesh = extrude(foil, span=2.0)
    mesh.vertices = mesh.vertices[:, [2, 0, 1]]
    f = tmp_path / "w.stl"
    mesh.export(f)
    u, v, n = plane_basis((2.0, 0.0, 0.0))
    assert u.tolist() == [0.0, 1.0, 0.0] and v.tolist() == [0.0, 0.0, 1.0]
    (lp,) = mesh_section(f, (0.1, 0.0, 0.0), (1.0, 0.0, 0.0))
    assert _on_polyline(lp.points, _f32(foil)).max() < EXACT
    # The opposite normal mirrors the section (v = -z).
    (mir,) = mesh_section(f, (0.1, 0.0, 0.0), (-1.0, 0.0, 0.0))
    assert _on_polyline(mir.points * [1.0, -1.0], _f32(foil)).max() < EXACT


def test_origin_shifts_the_in_plane_coordinates(tmp_path: Path) -> None:
    foil = naca("0012", 40)
    f = tmp_path / "w.stl"
    extrude(foil, span=2.0).export(f)
    (lp,) = mesh_section(f, (0.25, -0.5, 0.0), (0.0, 0.0, 1.0))
    assert _on_polyline(lp.points + [0.25, -0.5], _f32(foil)).max() < EXACT


def test_two_bodies_give_two_elements_ordered_by_x(tmp_path: Path) -> None:
    main = naca("2412", 60, name="main")
    flap = naca("0012", 30, chord=0.3).transformed(angle_deg=-20, offset=(1.02, -0.06), name="flap")
    f = tmp_path / "twin.stl"
    trimesh.util.concatenate([extrude(flap, 2.0), extrude(main, 2.0)]).export(f)
    a, b = mesh_section(f, (0, 0, 0.1), (0, 0, 1))
    assert (a.name, b.name) == ("twin-0", "twin-1")
    assert _on_polyline(a.points, _f32(main)).max() < EXACT and _on_polyline(b.points, _f32(flap)).max() < EXACT
    dom = Domain.from_mesh_section(f, (0, 0, 0.1), (0, 0, 1), farfield="circle:10", names=["main", "flap"])
    assert [e.name for e in dom.elements] == ["main", "flap"]
    assert dom.area == pytest.approx(dom.outer.area - a.area - b.area, rel=1e-12)
    assert a.area == pytest.approx(main.area, abs=main.length * _tol32(flap))


def test_section_errors(tmp_path: Path) -> None:
    foil = naca("0012", 30)
    f = tmp_path / "w.stl"
    extrude(foil, span=2.0).export(f)
    with pytest.raises(InvalidGeometryError, match=r"w\.stl: the plane through \(0\.0, 0\.0, 5\.0\) .* does not cut"):
        mesh_section(f, (0, 0, 5), (0, 0, 1))
    with pytest.raises(InvalidGeometryError, match=r"nothere\.stl: no such file"):
        mesh_section(tmp_path / "nothere.stl", (0, 0, 0), (0, 0, 1))
    txt = tmp_path / "w.dat"
    txt.write_text("1 0\n")
    with pytest.raises(InvalidGeometryError, match=r"w\.dat: not a surface mesh file"):
        mesh_section(txt, (0, 0, 0), (0, 0, 1))
    with pytest.raises(InvalidGeometryError, match=r"plane normal must be three finite numbers, not all zero"):
        mesh_section(f, (0, 0, 0), (0, 0, 0))
    with pytest.raises(InvalidGeometryError, match=r"plane origin must be three finite numbers"):
        mesh_section(f, (0, 0), (0, 0, 1))
    junk = tmp_path / "junk.stl"
    junk.write_bytes(b"solid junk\nthis is not an stl\n")
    with pytest.raises(InvalidGeometryError, match=r"junk\.stl: (cannot be read as a mesh|contains no triangles)"):
        mesh_section(junk, (0, 0, 0), (0, 0, 1))
    with pytest.raises(InvalidGeometryError, match=r"1 names given, but the section has 2 curves"):
        mesh_section(_two(tmp_path), (0, 0, 0), (0, 0, 1), names=["x"])


def _two(tmp_path: Path) -> Path:
    a = naca("0012", 20)
    f = tmp_path / "two.stl"
    trimesh.util.concatenate([extrude(a, 1.0), extrude(a.transformed(offset=(2, 0)), 1.0)]).export(f)
    return f


def test_hole_in_the_mesh_is_an_open_section(tmp_path: Path) -> None:
    mesh = extrude(naca("0012", 30), span=2.0)
    m = len(naca("0012", 30))
    # Remove both side triangles of one panel: the plane z = 0 now cuts an open curve.
    keep = np.ones(len(mesh.faces), dtype=bool)
    keep[[5, m + 5]] = False
    holed = trimesh.Trimesh(mesh.vertices, mesh.faces[keep], process=False)
    f = tmp_path / "holed.stl"
    holed.export(f)
    with pytest.raises(InvalidGeometryError, match=r"holed\.stl: the section is not a set of closed curves: 1 "
                       r"section edge\(s\) meet at"):
        mesh_section(f, (0, 0, 0.0), (0, 0, 1))

"""Quality metrics on shapes with known answers (ALGORITHMS.md 6.4 definitions)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mbtopo.grid import MultiBlockGrid, quality
from mbtopo.grid.multiblock import Interface
from mbtopo.grid.quality import cell_metrics, corner_jacobians, face_metrics, interface_smoothness


def _block(xs: np.ndarray, ys: np.ndarray, shear: float = 0.0) -> np.ndarray:
    x, y = np.meshgrid(xs, ys, indexing="ij")
    return np.stack([x + shear * y, y], -1)


def _one(b: np.ndarray) -> MultiBlockGrid:
    return MultiBlockGrid([b], [np.arange(b.shape[0] * b.shape[1]).reshape(b.shape[:2])], [], [])


def test_parallelogram_scaled_jacobian_is_sine_of_angle() -> None:
    theta = math.radians(60.0)
    b = _block(np.arange(4.0), np.arange(3.0) * math.sin(theta), shear=1 / math.tan(theta))
    jac, sine = corner_jacobians(b)
    np.testing.assert_allclose(jac, math.sin(theta), rtol=1e-12)
    np.testing.assert_allclose(sine.min(-1), math.sin(theta), rtol=1e-12)
    m = cell_metrics(b)
    np.testing.assert_allclose(m["min_angle"], 60.0, rtol=1e-12)
    np.testing.assert_allclose(m["max_angle"], 120.0, rtol=1e-12)
    np.testing.assert_allclose(m["equiangle_skewness"], 1 / 3, rtol=1e-12)
    q = quality(_one(b))
    assert q["max_orthogonality_deg"] == pytest.approx(30.0, rel=1e-9)


def test_sheared_grid_openfoam_non_orthogonality_and_skewness() -> None:
    # shear by tan(20 deg): faces between rows are horizontal, the owner-neighbour line is
    # tilted 20 degrees from their normal; vertical-ish faces are tilted 20 degrees too
    t = math.tan(math.radians(20.0))
    b = _block(np.arange(5.0), np.arange(4.0), shear=t)
    m = face_metrics(_one(b))
    np.testing.assert_allclose(m["non_orthogonality"], 20.0, atol=1e-9)
    # a uniform sheared grid: the owner-neighbour line passes through every internal face centre
    np.testing.assert_allclose(m["skewness"][: len(m["non_orthogonality"])], 0.0, atol=1e-12)


def test_rectangle_aspect_ratios_and_expansion() -> None:
    b = _block(np.array([0.0, 10.0, 30.0]), np.array([0.0, 1.0]))
    m = cell_metrics(b)
    assert m["edge_aspect"].tolist() == [[10.0], [20.0]]
    assert m["expansion_i"].tolist() == [[2.0, 2.0]]
    fm = face_metrics(_one(b))
    np.testing.assert_allclose(fm["aspect_ratio"], [10.0, 20.0])
    np.testing.assert_allclose(fm["area"], [10.0, 20.0])


def test_interface_kink_and_spacing_ratio() -> None:
    # two blocks meeting at x = 1; the right block's first column is 2x wider and its lines
    # leave the interface at 45 degrees
    left = _block(np.array([0.0, 0.5, 1.0]), np.arange(4.0))
    x, y = np.meshgrid(np.array([1.0, 2.0, 3.0]), np.arange(4.0), indexing="ij")
    right = np.stack([x, y + (x - 1.0)], -1)
    ids_l = np.arange(12).reshape(3, 4)
    ids_r = np.arange(8, 20).reshape(3, 4)
    g = MultiBlockGrid([left, right], [ids_l, ids_r], [Interface(0, 1, 1, 3, True, 0)], [])
    assert g.interface_mismatch() == 0.0
    kink, ratio = interface_smoothness(g)
    np.testing.assert_allclose(kink, 45.0, atol=1e-9)
    np.testing.assert_allclose(ratio, math.sqrt(2) / 0.5, rtol=1e-12)


def test_inverted_cell_has_negative_minimum() -> None:
    b = _block(np.arange(3.0), np.arange(3.0))
    b[1, 1] = [2.5, 2.5]  # pulled past its neighbours: the cell at (0, 0) folds
    q = quality(_one(b))
    assert q["min_jacobian"] < 0 and q["min_scaled_jacobian"] < 0


def test_wall_normal_height_of_a_sheared_block() -> None:
    """Lines leaving a straight wall at 60 deg, first segment 0.01 long: height along the line
    0.01, wall-normal height 0.01 sin 60 deg (also rotated: the measure is the wall's own)."""
    from mbtopo.grid.multiblock import MultiBlockGrid, Patch
    from mbtopo.grid.quality import first_layer_heights, quality

    h, ang = 0.01, np.radians(60.0)
    i, j = np.meshgrid(np.arange(5.0), np.array([0.0, 1.0, 3.0]), indexing="ij")
    x = np.stack([i + j * h * np.cos(ang), j * h * np.sin(ang)], axis=-1)
    c, s = np.cos(0.7), np.sin(0.7)
    for blk in (x, x @ np.array([[c, s], [-s, c]])):
        g = MultiBlockGrid([blk], [np.arange(15).reshape(5, 3)], [], [Patch("wall", "wall", 0, 0, 0)])
        np.testing.assert_allclose(first_layer_heights(g), h, rtol=1e-12)
        np.testing.assert_allclose(first_layer_heights(g, normal=True), h * np.sin(ang), rtol=1e-12)
        q = quality(g)
        assert q["min_wall_height"] == pytest.approx(h, rel=1e-12)
        assert q["min_wall_normal_height"] == pytest.approx(h * np.sin(ang), rel=1e-12)


def test_worst_cells_are_where_the_worst_values_are() -> None:
    """worst_cells gives quality()'s worst values, and each at a cell that has it: the cell
    metrics recomputed on that cell's block, the face metrics on a face of that cell (its
    centre within the cell's box)."""
    from mbtopo.grid import generate
    from mbtopo.grid.quality import cell_metrics, worst_cells
    from mbtopo.topology.examples import c3_naca0012

    g = generate(c3_naca0012(p=10, n=40, lean_deg=17.0), wall_spacing=1e-4, max_cells=3000)
    q, w = quality(g), worst_cells(g)
    assert set(w) == {"min_scaled_jacobian", "min_angle_deg", "max_angle_deg", "max_edge_aspect_ratio",
                      "max_expansion_ratio", "max_non_orthogonality_deg", "max_skewness", "max_aspect_ratio"}
    assert {k: v["value"] for k, v in w.items()} == {k: q[k] for k in w}
    for key, metric in (("min_scaled_jacobian", "scaled_jacobian"), ("min_angle_deg", "min_angle"),
                        ("max_angle_deg", "max_angle"), ("max_edge_aspect_ratio", "edge_aspect")):
        i, j = w[key]["cell"]
        assert cell_metrics(g.blocks[w[key]["block"]])[metric][i, j] == w[key]["value"]
    for key in ("max_non_orthogonality_deg", "max_skewness", "max_aspect_ratio"):
        (i, j), x = w[key]["cell"], g.blocks[w[key]["block"]]
        corners = np.stack([x[i, j], x[i + 1, j], x[i + 1, j + 1], x[i, j + 1]])
        lo, hi = corners.min(0), corners.max(0)
        assert np.all(lo - 1e-12 <= w[key]["xy"]) and np.all(np.asarray(w[key]["xy"]) <= hi + 1e-12)

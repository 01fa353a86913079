"""Degenerate and hard input: no crash, no abort, a valid graph (or a clear error)."""

from __future__ import annotations

import numpy as np
import pytest
from test_medial_cases import check_defining_property, outer

from mbtopo import _core
from mbtopo.errors import InternalError, InvalidGeometryError, MedialAxisError
from mbtopo.geometry import Domain, Loop, naca
from mbtopo.medial import MedialGraph, PruneOptions, medial_axis


def assert_valid(g: MedialGraph, dom: Domain, tol: float) -> None:
    """Structure consistent, every sample on the medial axis."""
    assert g.node_degree.sum() == 2 * g.n_chains
    assert np.isfinite(g.sample_xy).all() and np.isfinite(g.sample_radius).all()
    assert (g.sample_radius >= -tol).all()
    assert len(g.loops) == len(dom.elements) and all(len(lp) for lp in g.loops)
    res = check_defining_property(dom, *g.samples(), tol)
    assert res["worst"] <= tol and res["single"] == 0, res


def test_collinear_points_kept_as_features():
    # Every side of a 2 x 1 rectangle split into 10 collinear pieces, kept as feature vertices.
    t = np.linspace(0, 1, 11)[:-1]
    pts = np.vstack([np.c_[2 * t, 0 * t], np.c_[2 + 0 * t, t], np.c_[2 - 2 * t, 1 + 0 * t], np.c_[0 * t, 1 - t]])
    dom = Domain(Loop("box", pts, kind="outer", features=range(len(pts))))
    assert len(dom.outer) == 40
    g = medial_axis(dom, prune=False)
    assert_valid(g, dom, 1e-12)
    # The same medial axis as the plain rectangle: 2 branch points, 4 corner leaves.
    assert sorted(g.node_degree.tolist()) == [1, 1, 1, 1, 3, 3]
    np.testing.assert_allclose(np.sort(g.node_xy[g.branch_points, 0]), [0.5, 1.5], atol=1e-12)


@pytest.mark.parametrize("n", [4, 8, 64, 256])
def test_co_circular_regular_polygons(n: int):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    dom = Domain(outer(np.c_[np.cos(t), np.sin(t)]))
    g = medial_axis(dom, prune=False)
    assert_valid(g, dom, 1e-12)
    assert len(g.leaves) == n and len(g.branch_points) == 1
    assert g.node_degree[g.branch_points[0]] == n
    np.testing.assert_allclose(g.node_xy[g.branch_points[0]], [0, 0], atol=1e-12)


def test_co_circular_square_hole_in_a_square():
    hole = Loop("diamond", [[1, 0], [0, 1], [-1, 0], [0, -1]])
    dom = Domain(outer([[-2, -2], [2, -2], [2, 2], [-2, 2]]), [hole])
    g = medial_axis(dom, prune=False)
    assert_valid(g, dom, 1e-12)
    assert len(g.loops[0]) >= 1


def test_duplicated_vertices_are_removed_by_the_loop():
    pts = [[0, 0], [0, 0], [2, 0], [2, 1], [2, 1], [2, 1], [0, 1], [0, 0]]
    g = medial_axis(Domain(outer(pts)), prune=False)
    np.testing.assert_allclose(np.sort(g.node_xy[g.branch_points, 0]), [0.5, 1.5], atol=1e-12)


def test_duplicated_point_across_loops_is_an_error_at_the_core():
    xy = np.array([[0, 0], [4, 0], [4, 4], [0, 4], [1, 1], [1, 2], [4, 4]], dtype=float)
    with pytest.raises(InvalidGeometryError, match=r"point 6 \(4\.0+, 4\.0+\) repeats point 2"):
        _core.medial_axis_raw(xy, np.array([0, 4, 7]), 3)


def test_non_finite_point_is_an_error_at_the_core():
    xy = np.array([[0, 0], [1, 0], [np.nan, 1]], dtype=float)
    with pytest.raises(InvalidGeometryError, match="point 2 is not finite"):
        _core.medial_axis_raw(xy, np.array([0, 3]), 3)


def test_bad_arrays_are_contract_errors():
    xy = np.array([[0, 0], [1, 0], [1, 1]], dtype=float)
    with pytest.raises(InternalError, match="offsets must start at 0"):
        _core.medial_axis_raw(xy, np.array([1, 3]), 3)
    with pytest.raises(InternalError, match="samples_per_edge must be >= 2"):
        _core.medial_axis_raw(xy, np.array([0, 3]), 1)
    with pytest.raises(InternalError, match=r"xy must be \(n, 2\)"):
        _core.medial_axis_raw(np.zeros((3, 3)), np.array([0, 3]), 3)


def test_bad_parameters_raise_medial_axis_error():
    dom = Domain(outer([[0, 0], [1, 0], [1, 1]]))
    with pytest.raises(MedialAxisError, match="needs a mbtopo.geometry.Domain, got list"):
        medial_axis([[0, 0], [1, 0], [1, 1]])  # type: ignore[arg-type]
    with pytest.raises(MedialAxisError, match="samples_per_edge must be an integer >= 2, got 1"):
        medial_axis(dom, samples_per_edge=1)
    with pytest.raises(MedialAxisError, match="prune must be True, False or a PruneOptions, got 'yes'"):
        medial_axis(dom, prune="yes")  # type: ignore[arg-type]
    with pytest.raises(MedialAxisError, match="sample_tol must be >= 0 or None, got -1"):
        medial_axis(dom, sample_tol=-1)
    with pytest.raises(MedialAxisError, match="lambda_rel must be positive or None, got 0"):
        PruneOptions(lambda_rel=0)


def test_very_thin_gap_between_two_elements():
    gap = 1e-4
    main = naca("0012", 100, name="main")
    flap = naca("0012", 60, chord=0.3, name="flap").transformed(offset=(1.0 + gap, 0.0))
    dom = Domain(outer([[-2, -2], [3, -2], [3, 2], [-2, 2]], "box"), [main, flap])
    for prune in (False, True):
        g = medial_axis(dom, prune=prune)
        assert_valid(g, dom, 1e-9)
        # The gap is resolved: a medial sample half way between the TE point and the flap nose.
        near = np.hypot(*(g.sample_xy - [1.0 + gap / 2, 0.0]).T)
        k = int(np.argmin(near))
        assert near[k] < 1e-9 and g.sample_radius[k] == pytest.approx(gap / 2, rel=1e-6)


def test_a_tiny_and_a_huge_domain_give_the_same_graph():
    base = Domain(outer([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]))
    ref = medial_axis(base)
    for s in (1e-6, 1e6):
        dom = Domain(Loop("L", base.outer.points * s, kind="outer"))
        g = medial_axis(dom)
        assert g.n_nodes == ref.n_nodes and g.n_chains == ref.n_chains
        np.testing.assert_allclose(np.sort(g.node_radius), np.sort(ref.node_radius) * s, rtol=1e-12, atol=1e-14 * s)


@pytest.mark.slow
def test_20000_segment_loop():
    dom = Domain(outer([[-2, -2], [3, -2], [3, 2], [-2, 2]], "box"), [naca("4412", 10000)])
    assert len(dom.elements[0]) > 19_990
    g = medial_axis(dom)
    assert g.node_degree.sum() == 2 * g.n_chains and len(g.loops[0]) >= 4
    pts, r = g.samples()
    sub = np.arange(0, len(r), 7)
    res = check_defining_property(dom, pts[sub], r[sub], 1e-9, chunk=200)
    assert res["worst"] <= 1e-9 and res["single"] == 0, res

"""Known medial axes of simple shapes (ALGORITHMS.md section 3.3 table)."""

from __future__ import annotations

import numpy as np
import pytest
from test_medial_cases import channel_with_hole, disc, l_shape, naca_in_box, rectangle

from mbtopo.medial import MedialGraph, medial_axis

TOL = 1e-12


def sorted_rows(a: np.ndarray) -> np.ndarray:
    return a[np.lexsort(a.T[::-1])]


def test_rectangle_has_two_branch_points_at_half_width():
    g = medial_axis(rectangle(), prune=False)
    bp = sorted_rows(g.node_xy[g.branch_points])
    np.testing.assert_allclose(bp, [[0.5, 0.5], [1.5, 0.5]], atol=TOL)
    np.testing.assert_allclose(g.node_radius[g.branch_points], 0.5, atol=TOL)
    assert len(g.leaves) == 4 and g.n_chains == 5
    # The four leaves are the corners, radius 0.
    np.testing.assert_allclose(sorted_rows(g.node_xy[g.leaves]), [[0, 0], [0, 1], [2, 0], [2, 1]], atol=TOL)
    np.testing.assert_allclose(g.node_radius[g.leaves], 0, atol=TOL)
    assert len(g.normal_xy) == 0 and (g.piece_kind == 0).all()


def test_rectangle_branch_point_touches_three_sides():
    g = medial_axis(rectangle(), prune=False)
    b = int(g.branch_points[np.argmin(g.node_xy[g.branch_points, 0])])
    xy, site = g.touching(b)
    np.testing.assert_allclose(sorted_rows(xy), [[0, 0.5], [0.5, 0], [0.5, 1]], atol=TOL)
    assert sorted(g.site_location(int(s))[1] for s in site) == ["segment"] * 3


def test_unit_square_merges_into_one_4_valent_node():
    g = medial_axis(rectangle(1.0, 1.0), prune=False)
    assert g.n_nodes == 5 and g.n_chains == 4
    np.testing.assert_allclose(g.node_xy[g.branch_points], [[0.5, 0.5]], atol=TOL)
    assert g.node_degree[g.branch_points].tolist() == [4]
    assert len(g.touching(int(g.branch_points[0]))[0]) == 4


def test_l_shape_normals_parabolas_and_branch_point():
    g = medial_axis(l_shape(), prune=False)
    # The two normals at the reflex corner (1, 1), into the domain.
    n = sorted_rows(g.normal_xy.reshape(-1, 4))
    np.testing.assert_allclose(n, [[1, 1, 0.5, 1], [1, 1, 1, 0.5]], atol=TOL)
    assert (g.piece_kind == 1).sum() == 2 and (g.piece_kind == 0).sum() == 7
    c = 2 - np.sqrt(2)
    bp = g.node_xy[g.branch_points]
    k = np.argmin(np.hypot(*(bp - c).T))
    np.testing.assert_allclose(bp[k], [c, c], atol=TOL)
    assert g.node_radius[g.branch_points][k] == pytest.approx(c, abs=TOL)
    # The parabola pieces are equidistant from the corner (1, 1) and their segment.
    for ch in range(g.n_chains):
        x, r = g.chain(ch)
        kinds = g.piece_kind[g.chain_piece_offsets[ch]:g.chain_piece_offsets[ch + 1]]
        if 1 in kinds:
            d = np.hypot(*(x - 1.0).T)
            on = np.abs(d - r) < 1e-12
            assert on.sum() >= 5


def test_polygonised_disc_prunes_to_the_centre():
    raw = medial_axis(disc(32), prune=False)
    assert len(raw.leaves) == 32
    g = medial_axis(disc(32))
    assert g.n_nodes == 1 and g.n_chains == 0
    np.testing.assert_allclose(g.node_xy, [[0, 0]], atol=1e-12)
    assert g.node_radius[0] == pytest.approx(np.cos(np.pi / 32), rel=1e-12)
    assert len(g.pruned) == 32 and set(g.pruned.rule.tolist()) == {"angle"}
    np.testing.assert_allclose(g.pruned.angle_deg, 180 - 360 / 32)


def test_channel_with_hole_loops_round_the_hole_without_spurious_branches():
    dom = channel_with_hole()
    for prune in (False, True):
        g = medial_axis(dom, prune=prune)
        assert sorted(g.node_degree.tolist()) == [1, 1, 1, 1, 3, 3, 3, 3]
        np.testing.assert_allclose(np.sort(g.node_xy[g.branch_points, 0]), [0.5, 1.2, 2.8, 3.5], atol=1e-9)
        assert len(g.loops) == 1 and len(g.loops[0]) == 2
        assert len(g.normal_xy) == 64
        # The loop's chains join the two branch points at x = 1.2 and 2.8, one above, one below.
        for c in g.loops[0]:
            ends = g.node_xy[g.chain_nodes[c]]
            np.testing.assert_allclose(np.sort(ends[:, 0]), [1.2, 2.8], atol=1e-9)
        ys = [np.mean(g.chain(int(c))[0][:, 1]) for c in g.loops[0]]
        assert min(ys) < 0.5 < max(ys)


def test_naca_in_box_loop_round_the_aerofoil_and_corner_branches():
    g = medial_axis(naca_in_box(), prune=False)
    assert sorted(g.node_degree.tolist()) == [1, 1, 1, 1, 3, 3, 3, 3]
    corners = {(-2.0, -2.0), (3.0, -2.0), (3.0, 2.0), (-2.0, 2.0)}
    assert {tuple(p) for p in np.round(g.node_xy[g.leaves], 12).tolist()} == corners
    assert len(g.loops) == 1 and len(g.loops[0]) == 4


def test_medial_graph_is_a_dataclass_of_arrays():
    g = medial_axis(rectangle())
    assert isinstance(g, MedialGraph)
    pts, r = g.samples()
    assert pts.shape == (len(r), 2)
    assert g.chain_offsets[-1] == len(r) and g.touch_offsets[-1] == len(g.touch_site)
    assert g.node_degree.sum() == 2 * g.n_chains

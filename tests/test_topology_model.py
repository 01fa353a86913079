"""Topology model: accessors, derived tables, kernel arrays, with_points, known answers."""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo.errors import TopologyError
from mbtopo.geometry import Domain, Loop, naca
from mbtopo.topology import Topology, examples
from mbtopo.topology.report import corner_angles, valence_histogram
from mbtopo.topology.validate import block_exact_areas, euler_sums


@pytest.fixture(scope="module")
def two_block() -> Topology:
    return examples.two_block_shape(p=10, amp=0.4)


@pytest.fixture(scope="module")
def o8() -> Topology:
    return examples.o8_naca0012(p=20, n=60)


@pytest.fixture(scope="module")
def c3() -> Topology:
    return examples.c3_naca0012(p=40, lean_deg=17.0)


def test_accessors_agree_with_each_other(o8: Topology) -> None:
    t = o8
    assert t.vertices.shape == (t.n_vertices, 2) and t.vertex_fixed.shape == (t.n_vertices,)
    assert t.blocks.shape == (t.n_blocks, 4)
    for b in range(t.n_blocks):
        for s, (c, rev) in enumerate(t.block_sides(b)):
            a, z = t.blocks[b, s], t.blocks[b, (s + 1) % 4]
            assert t.curve_ends(c) == ((z, a) if rev else (a, z))
            pts = t.points_of(c)
            assert pts.shape == (t.p, 2)
            np.testing.assert_array_equal(t.side_points(b, s)[0], t.vertices[a])
            assert (b, s) in t.curve_blocks(c)
    for c in range(t.n_curves):
        v0, v1 = t.curve_ends(c)
        assert np.array_equal(t.points_of(c)[0], t.vertices[v0])
        assert np.array_equal(t.points_of(c)[-1], t.vertices[v1])
        ref = t.curve_loop(c)
        assert (ref is None) == (t.curve_kind(c) == "interior")


def test_exterior_curves_lie_on_their_loop_at_equal_arclength(o8: Topology) -> None:
    t = o8
    tol = 1e-12 * t.domain.diagonal
    for c in range(t.n_curves):
        ref = t.curve_loop(c)
        if ref is None:
            continue
        lp = t.domain.loops[ref[0]]
        dist = [lp.project(q)[1] for q in t.points_of(c)]
        assert max(dist) < tol
        s = np.array([lp.project(q)[0] for q in t.points_of(c)[1:-1]])
        gaps = np.diff(np.concatenate([[ref[1]], np.unwrap(s, period=lp.length)]))
        np.testing.assert_allclose(np.mod(gaps, lp.length), lp.arc_length(ref[1], ref[2]) / (t.p - 1), rtol=1e-9)


def test_interior_points_are_resampled_equal_arclength(o8: Topology) -> None:
    # The middle ring starts as circular arcs: equal chords, all on the circle.
    t = o8
    r = np.sqrt(0.5 * 5.0)
    ring = [c for c in range(t.n_curves) if set(t.curve_ends(c)) <= {4, 5, 6, 7}]
    assert len(ring) == 4
    for c in ring:
        q = t.points_of(c)
        rad = np.hypot(q[:, 0] - 0.5, q[:, 1])
        assert np.abs(rad - r).max() < 2e-3 * r  # chords of a 33-point circle, resampled
        # Equal arclength along the 33-point source polyline: chords that straddle one of its
        # corners are a little shorter, by far less than 0.1 %.
        seg = np.hypot(*np.diff(q, axis=0).T)
        assert seg.std() / seg.mean() < 1e-3


def test_resample_is_equal_arclength_on_the_source_polyline() -> None:
    from mbtopo.topology import resample

    src = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 1.0]])
    q = resample(src, 9)
    np.testing.assert_allclose(q[:4, 1], 0.0)
    np.testing.assert_allclose(q[:, 0] + q[:, 1], np.linspace(0.0, 4.0, 9), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(q[[0, -1]], src[[0, -1]])


def test_known_counts_two_block(two_block: Topology) -> None:
    t = two_block.validate()
    assert (t.n_blocks, t.n_curves, t.n_vertices) == (2, 7, 6)
    assert valence_histogram(t) == {"2": 4, "3": 2}
    assert euler_sums(t) == {"singularity": 4, "v_e_f": 1, "chi": 1}
    assert t.n_chord_classes == 3
    assert not (~t.vertex_fixed).any()


def test_two_block_areas_match_the_analytic_bulge() -> None:
    amp = 0.4
    t = examples.two_block_shape(p=10, amp=amp, n_wall=2001).validate()
    areas = block_exact_areas(t)
    assert areas[0] == pytest.approx(1.0, rel=1e-14)
    # Right block: unit square plus the bulge, integral of amp*sin(pi y) = 2 amp / pi.
    assert areas[1] - 1.0 == pytest.approx(2 * amp / np.pi, rel=1e-6)
    assert areas.sum() == pytest.approx(t.domain.area, rel=1e-13)


def test_known_counts_o8(o8: Topology) -> None:
    t = o8.validate()
    assert (t.n_blocks, t.n_curves, t.n_vertices) == (8, 20, 12)
    assert valence_histogram(t) == {"3": 8, "4": 4}
    assert valence_histogram(t, "free") == {"4": 4}
    assert euler_sums(t) == {"singularity": 0, "v_e_f": 0, "chi": 0}
    # One circumferential class per sector, one radial class per ring.
    assert t.n_chord_classes == 6
    assert sum(t.curve_kind(c) == "interior" for c in range(t.n_curves)) == 12


def test_known_counts_c3_pinched_block(c3: Topology) -> None:
    t = c3.validate()
    assert (t.n_blocks, t.n_curves, t.n_vertices) == (3, 9, 6)
    c_af, rev = t.block_sides(0)[0]
    assert t.curve_ends(c_af) == (0, 0) and t.curve_kind(c_af) == "exterior" and not rev
    lp_index, s0, s1 = t.curve_loop(c_af)
    assert t.domain.loops[lp_index].name == "naca0012" and s0 == s1
    np.testing.assert_array_equal(t.points_of(c_af)[0], t.points_of(c_af)[-1])
    # The trailing-edge vertex carries 4 block corners (2 of the C-block) and 5 curve ends.
    assert t.vertex_corner_count[0] == 4 and t.vertex_valence[0] == 5
    assert valence_histogram(t) == {"2": 2, "3": 3, "5": 1}
    assert euler_sums(t) == {"singularity": 0, "v_e_f": 0, "chi": 0}
    assert t.n_chord_classes == 3
    # Upper wake block is a trapezoid: (t, W, TR, T_top) with the TE line leaning 17 deg.
    lean = np.tan(np.radians(17.0))
    want = 5.0 * (4.5 + (4.5 - 5.0 * lean)) / 2.0
    assert block_exact_areas(t)[1] == pytest.approx(want, rel=1e-13)
    assert block_exact_areas(t).sum() == pytest.approx(t.domain.area, rel=1e-12)


def test_c3_trailing_edge_corners_split_the_te_angle() -> None:
    t = examples.c3_naca0012(p=40, lean_deg=0.0)
    ang = corner_angles(t)
    # The four TE corners (C-block corners 0, 1; wake corners 0) fill 360 degrees minus the TE wedge.
    te = ang[0, 0] + ang[0, 1] + ang[1, 0] + ang[2, 0]
    # The solid wedge of the sampled aerofoil curve at the TE, from its first and last segments.
    q = t.points_of(t.block_sides(0)[0][0])
    d_out, d_in = q[1] - q[0], q[-2] - q[-1]
    wedge = np.degrees(np.arccos(d_out @ d_in / np.hypot(*d_out) / np.hypot(*d_in)))
    assert 5.0 < wedge < 30.0
    assert te == pytest.approx(360.0 - wedge, abs=1e-9)
    assert ang[1, 0] == pytest.approx(90.0) and ang[2, 0] == pytest.approx(90.0)


def test_chord_classes_join_opposite_and_shared_sides(o8: Topology) -> None:
    t = o8
    ch = t.chord_of_side
    for b in range(t.n_blocks):
        assert ch[b, 0] == ch[b, 2] and ch[b, 1] == ch[b, 3]
    for c in range(t.n_curves):
        assert len({int(ch[b, s]) for b, s in t.curve_blocks(c)}) == 1
        assert t.curve_chord(c) == ch[t.curve_blocks(c)[0]]
    np.testing.assert_array_equal(t.opposite_sides[:, 0], t.kernel_arrays()["block_sides"][:, 2])


def test_kernel_arrays_contract(c3: Topology) -> None:
    k = c3.kernel_arrays()
    want = {"points": (np.float64, (9, 40, 2)), "curve_interior": (np.uint8, (9,)),
            "curve_ends": (np.int64, (9, 2)), "vertex_xy": (np.float64, (6, 2)),
            "vertex_free": (np.uint8, (6,)), "block_corners": (np.int64, (3, 4)),
            "block_sides": (np.int64, (3, 4, 2))}
    assert set(k) == set(want)
    for name, (dtype, shape) in want.items():
        assert k[name].dtype == dtype and k[name].shape == shape and k[name].flags.c_contiguous, name
    ends = k["curve_ends"]
    np.testing.assert_array_equal(k["points"][:, 0], k["vertex_xy"][ends[:, 0]])
    np.testing.assert_array_equal(k["points"][:, -1], k["vertex_xy"][ends[:, 1]])
    # Fresh copies: writing to them leaves the topology alone.
    k["points"][:] = 0.0
    assert c3.curve_points.any()


def test_with_points_moves_free_vertices_and_shares_structure(o8: Topology) -> None:
    t = o8
    pts = t.kernel_arrays()["points"]
    free = np.flatnonzero(~t.vertex_fixed)
    shift = np.array([0.01, -0.02])
    for c in range(t.n_curves):
        if t.curve_kind(c) != "interior":
            continue
        pts[c, 1:-1] += 0.001
        for end, v in ((0, t.curve_ends(c)[0]), (-1, t.curve_ends(c)[1])):
            if v in free:
                pts[c, end] = t.vertices[v] + shift
    t2 = t.with_points(pts)
    np.testing.assert_array_equal(t2.vertices[free], t.vertices[free] + shift)
    np.testing.assert_array_equal(t2.vertices[t.vertex_fixed], t.vertices[t.vertex_fixed])
    np.testing.assert_array_equal(t2.curve_points, pts)
    assert t2.chord_of_side is t.chord_of_side
    assert t2 != t and t2.with_points(t.curve_points) == t
    t2.validate()


def test_with_points_rejects_moved_fixed_points(o8: Topology) -> None:
    t = o8
    ext = next(c for c in range(t.n_curves) if t.curve_kind(c) == "exterior")
    pts = t.kernel_arrays()["points"]
    pts[ext, 3] += 1e-9
    with pytest.raises(TopologyError, match=f"exterior curve {ext} changed"):
        t.with_points(pts)
    spoke = next(c for c in range(t.n_curves) if t.curve_kind(c) == "interior" and t.vertex_fixed[t.curve_ends(c)[0]])
    pts = t.kernel_arrays()["points"]
    pts[spoke, 0] += 1e-6
    with pytest.raises(TopologyError, match=f"curve {spoke} moved its end at fixed vertex {t.curve_ends(spoke)[0]}"):
        t.with_points(pts)
    pts = t.kernel_arrays()["points"]
    pts[spoke, 3] = (1e300, 0.0)
    with pytest.raises(TopologyError, match=f"with_points: curve {spoke} has non-finite points or points beyond"):
        t.with_points(pts)
    with pytest.raises(TopologyError, match=r"points must have shape \(20, 20, 2\)"):
        t.with_points(pts[:, :5])


def test_with_points_rejects_disagreeing_free_vertex(o8: Topology) -> None:
    t = o8
    v = int(np.flatnonzero(~t.vertex_fixed)[0])
    cs = [c for c in range(t.n_curves) if v in t.curve_ends(c)]
    pts = t.kernel_arrays()["points"]
    c = cs[-1]
    end = 0 if t.curve_ends(c)[0] == v else -1
    pts[c, end] += 1e-3
    with pytest.raises(TopologyError, match=f"free vertex {v}"):
        t.with_points(pts)


def test_constructor_checks_structure(two_block: Topology) -> None:
    t = two_block
    args = dict(domain=t.domain, vertices=t.vertices, vertex_loop=t.vertex_loop, vertex_s=t.vertex_s,
                curve_points=t.curve_points, curve_ends=t.kernel_arrays()["curve_ends"],
                curve_loop=[-1 if t.curve_loop(c) is None else t.curve_loop(c)[0] for c in range(t.n_curves)],
                curve_s=[(np.nan, np.nan) if t.curve_loop(c) is None else t.curve_loop(c)[1:]
                         for c in range(t.n_curves)],
                blocks=t.blocks, block_sides=t.kernel_arrays()["block_sides"])
    assert Topology(**args) == t
    bad = t.kernel_arrays()["block_sides"]
    bad[0, 1, 1] = 1
    with pytest.raises(TopologyError, match=r"block 0 side 1 \(vertices 1 -> 4\) uses curve 1"):
        Topology(**{**args, "block_sides": bad})
    bad = np.array(t.curve_points)
    bad[1, 0] += 0.5
    with pytest.raises(TopologyError, match="curve 1: end points differ"):
        Topology(**{**args, "curve_points": bad})
    with pytest.raises(TopologyError, match=r"block 1: corner 2 is vertex 9, out of range"):
        Topology(**{**args, "blocks": [[0, 1, 4, 5], [1, 2, 9, 4]]})


def test_accessors_reject_bad_ids(two_block: Topology) -> None:
    with pytest.raises(TopologyError, match=r"curve 7 out of range 0..6"):
        two_block.points_of(7)
    with pytest.raises(TopologyError, match=r"block -1 out of range"):
        two_block.block_sides(-1)


def test_single_block_annulus_with_seam_is_valid() -> None:
    # One block [a, a, b, b]: outer loop a -> a, cut a -> b, inner loop b -> b, cut back.
    outer = Loop("ff", [[-2, -2], [2, -2], [2, 2], [-2, 2]], kind="outer")
    hole = Loop("hole", [[-1, -1], [1, -1], [1, 1], [-1, 1]])
    t = Topology.from_blocks(Domain(outer, [hole]), [[2, 0], [1, 0]], [[0, 0, 1, 1]], p=9)
    t.validate()
    assert t.n_curves == 3 and len(t.curve_blocks(1)) == 2
    assert euler_sums(t) == {"singularity": 0, "v_e_f": 0, "chi": 0}


def test_repr_and_equality() -> None:
    a = examples.two_block_shape(p=6)
    b = examples.two_block_shape(p=6)
    assert a == b and a is not b
    assert a != examples.two_block_shape(p=6, amp=0.3)
    assert a != examples.two_block_shape(p=7)
    assert repr(a) == "Topology(blocks=2, curves=7, vertices=6, p=6)"
    assert naca("0012", n=20) != a

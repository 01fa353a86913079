"""Validation: a corpus of broken topologies, each with its message; crossings against brute force."""

from __future__ import annotations

import time

import numpy as np
import pytest

from mbtopo import _core
from mbtopo.errors import InternalError, TopologyError
from mbtopo.geometry import Domain, Loop, naca
from mbtopo.topology import Topology, examples
from mbtopo.topology.validate import count_hairpins, diagnostics, find_crossings


def _two_block_parts(amp: float = 0.0) -> tuple[Domain, list[list[float]], list[list[int]]]:
    t = examples.two_block_shape(p=4, amp=amp)
    return t.domain, t.vertices.tolist(), t.blocks.tolist()


def test_examples_are_valid() -> None:
    for t in (examples.two_block_shape(), examples.o8_naca0012(), examples.c3_naca0012(),
              examples.c3_naca0012(lean_deg=17.0), examples.c3_naca0012(lean_deg=-10.0, p=12),
              examples.o8_naca0012(p=10, half=20.0), examples.block_grid(4, 3, jitter=0.2)):
        assert t.errors() == []
        d = t.diagnostics()
        assert d["crossings"] == 0 and d["hairpins"] == 0 and d["negative_blocks"] == 0 and d["min_block_area"] > 0


def test_duplicate_corner() -> None:
    dom, xy, _ = _two_block_parts()
    t = Topology.from_blocks(dom, xy, [[0, 1, 4, 4], [1, 2, 3, 4]], p=4)
    with pytest.raises(TopologyError, match=r"block 0: corner 2 and corner 3 are the same vertex 4, and side 2"):
        t.validate()


def test_non_neighbour_repeated_corner() -> None:
    dom, xy, _ = _two_block_parts()
    t = Topology.from_blocks(dom, xy, [[0, 1, 0, 5], [1, 2, 3, 4]], p=4)
    with pytest.raises(TopologyError, match=r"block 0: corner 0 and corner 2 are the same vertex 0, corners that "
                                            r"are not neighbours"):
        t.validate()


def test_pinch_needs_a_closed_exterior_side() -> None:
    # C3 with a second vertex on the aerofoil (its leading edge): the side 0 -> 0 is no longer
    # the whole loop, so the repeated trailing-edge corner is an error.
    c3 = examples.c3_naca0012(p=10, n=30)
    xy = np.vstack([c3.vertices, [[0.0, 0.0]]])
    t = Topology.from_blocks(c3.domain, xy, c3.blocks, p=10)
    with pytest.raises(TopologyError, match=r"block 0: corner 0 and corner 1 are the same vertex 0, and side 0 "
                                            r"between them is not a closed exterior curve"):
        t.validate()


def test_clockwise_block() -> None:
    box = Loop("box", [[0, 0], [1, 0], [1, 1], [0, 1]], kind="outer")
    t = Topology.from_blocks(Domain(box), [[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 3, 2, 1]], p=5)
    with pytest.raises(TopologyError, match=r"block 0 has signed area -1 <= 0: its corners are not "
                                            r"counter-clockwise"):
        t.validate()


def test_curve_in_three_blocks() -> None:
    dom, xy, blocks = _two_block_parts()
    t = Topology.from_blocks(dom, xy, blocks + [[1, 2, 3, 4]], p=4)
    errs = t.errors()
    assert any("interior curve 1 (vertices 1 -> 4) lies in 3 block sides (block 0 side 1, block 1 side 3, "
               "block 2 side 3)" in e for e in errs)
    assert any("exterior curve 4 (vertices 1 -> 2) lies in 2 block sides" in e for e in errs)
    with pytest.raises(TopologyError, match=r"interior curve 1 \(vertices 1 -> 4\) lies in 3 block sides"):
        t.validate()


def test_gap_blocks_do_not_tile() -> None:
    dom, xy, blocks = _two_block_parts(amp=0.4)
    t = Topology.from_blocks(dom, xy, blocks[:1], p=4)
    with pytest.raises(TopologyError, match=r"blocks do not tile the domain: block areas sum to 1, the domain "
                                            r"area is 2\.25"):
        t.validate()
    assert any("an interior curve must lie in exactly 2 (a gap" in e for e in t.errors())


def test_element_left_out_does_not_tile() -> None:
    # One block over the whole far field, ignoring the aerofoil inside it.
    box = Loop("ff", [[-2, -2], [3, -2], [3, 2], [-2, 2]], kind="outer")
    dom = Domain(box, [naca("0012", n=30)])
    t = Topology.from_blocks(dom, [[-2, -2], [3, -2], [3, 2], [-2, 2]], [[0, 1, 2, 3]], p=5)
    errs = t.errors()
    assert any(e.startswith("blocks do not tile the domain") for e in errs)
    assert any("loop 'naca0012' has no topology vertex on it" in e for e in errs)


def test_crossing_curves() -> None:
    dom, xy, blocks = _two_block_parts()
    bent = np.array([[1.0, 0.0], [1.2, 1.2], [1.0, 1.0]])
    t = Topology.from_blocks(dom, xy, blocks, p=21, interior_points={(1, 4): bent})
    with pytest.raises(TopologyError, match=r"curves 1 and \d+ cross \(segments \d+ and \d+\) near"):
        t.validate()
    assert t.diagnostics()["crossings"] >= 1


def test_self_crossing_curve() -> None:
    dom, xy, blocks = _two_block_parts()
    knot = np.array([[1.0, 0.0], [1.0, 0.6], [1.3, 0.4], [0.8, 0.4], [1.0, 1.0]])
    t = Topology.from_blocks(dom, xy, blocks, p=101, interior_points={(1, 4): knot})
    with pytest.raises(TopologyError, match=r"curve 1 crosses itself"):
        t.validate()


def test_euler_violation_from_an_unused_vertex() -> None:
    # A free vertex that no block uses: areas, curves and crossings are all fine, only the
    # Euler counts see it.
    dom, xy, blocks = _two_block_parts()
    t = Topology.from_blocks(dom, xy + [[0.5, 0.5]], blocks, p=4)
    errs = t.errors()
    assert len(errs) == 2
    assert errs[0] == ("Euler identity fails: sum of (4 - valence) over interior vertices plus (2 - blocks) over "
                       "boundary vertices is 8, expected 4*chi = 4 (vertices [6] are corners of no block)")
    with pytest.raises(TopologyError, match=r"V - E \+ F = 7 - 7 \+ 2 = 2, expected chi = 1"):
        t.validate()


def _brute_force_crossings(t: Topology) -> set[tuple[int, int, int, int]]:
    """O(n^2) reference with the same contact rules, written independently of find_crossings."""
    pts = t.curve_points
    nc, p = pts.shape[:2]
    segs = [(c, k, pts[c, k], pts[c, k + 1]) for c in range(nc) for k in range(p - 1)]

    def orient(a, b, q):
        return (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0])

    def on(a, b, q):
        return min(a[0], b[0]) <= q[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= q[1] <= max(a[1], b[1])

    def boxes_meet(a1, b1, a2, b2):
        return all(min(a1[d], b1[d]) <= max(a2[d], b2[d]) and min(a2[d], b2[d]) <= max(a1[d], b1[d]) for d in (0, 1))

    out = set()
    for i in range(len(segs)):
        ci, ki, a1, b1 = segs[i]
        for j in range(i + 1, len(segs)):
            cj, kj, a2, b2 = segs[j]
            shared = [q for q in (a1, b1) if any(np.array_equal(q, r) for r in (a2, b2))]
            allowed = False
            if ci == cj:
                closed = t.curve_ends(ci)[0] == t.curve_ends(ci)[1]
                allowed = kj - ki == 1 or (closed and ki == 0 and kj == p - 2)
            elif len(shared) == 1:
                q = shared[0]
                end_i = (ki == 0 and np.array_equal(q, a1)) or (ki == p - 2 and np.array_equal(q, b1))
                end_j = (kj == 0 and np.array_equal(q, a2)) or (kj == p - 2 and np.array_equal(q, b2))
                allowed = end_i and end_j
            if allowed:
                q = shared[0] if shared else a2
                u = (b1 if np.array_equal(a1, q) else a1) - q
                v = (b2 if np.array_equal(a2, q) else a2) - q
                if u[0] * v[1] - u[1] * v[0] == 0 and u @ v > 0:
                    out.add((ci, ki, cj, kj))
                continue
            o1, o2, o3, o4 = orient(a1, b1, a2), orient(a1, b1, b2), orient(a2, b2, a1), orient(a2, b2, b1)
            if ((o1 > 0 > o2 or o1 < 0 < o2) and (o3 > 0 > o4 or o3 < 0 < o4) and boxes_meet(a1, b1, a2, b2)) or \
               (o1 == 0 and on(a1, b1, a2)) or (o2 == 0 and on(a1, b1, b2)) or \
               (o3 == 0 and on(a2, b2, a1)) or (o4 == 0 and on(a2, b2, b1)):
                out.add((ci, ki, cj, kj))
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_crossings_match_brute_force_on_scrambled_grids(seed: int) -> None:
    t = examples.block_grid(3, 3, p=7)
    rng = np.random.default_rng(seed)
    pts = t.kernel_arrays()["points"]
    inner = np.array([t.curve_kind(c) == "interior" for c in range(t.n_curves)])
    pts[inner, 1:-1] += rng.normal(scale=0.35, size=pts[inner, 1:-1].shape)
    t2 = t.with_points(pts)
    got = {(a, ka, b, kb) for a, ka, b, kb, _ in find_crossings(t2)}
    want = _brute_force_crossings(t2)
    assert len(want) > 0
    assert got == want


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(3, 23))
def test_crossings_match_brute_force_exhaustive(seed: int) -> None:
    rng = np.random.default_rng(seed)
    t = examples.block_grid(int(rng.integers(1, 5)), int(rng.integers(1, 5)), p=int(rng.integers(3, 12)))
    pts = t.kernel_arrays()["points"]
    inner = np.array([t.curve_kind(c) == "interior" for c in range(t.n_curves)])
    if inner.any():
        pts[inner, 1:-1] += rng.normal(scale=float(rng.uniform(0.05, 0.6)), size=pts[inner, 1:-1].shape)
    t2 = t.with_points(pts)
    got = {(a, ka, b, kb) for a, ka, b, kb, _ in find_crossings(t2)}
    assert got == _brute_force_crossings(t2)


def _contacts(segs: list) -> list:
    """The contact pairs the core finds among segments given as one-segment open curves."""
    pts = np.array(segs, dtype=float)
    return _core.topology_contacts(pts, np.zeros(len(pts), dtype=np.uint8), 100).tolist()


def test_collinear_disjoint_segments_do_not_cross() -> None:
    # Two segments on one line, apart (from the UIUC ames03 topology: a half of one split edge and
    # a half of the next): the orientations are round-off (1e-21) with opposite signs both ways.
    a1, b1 = [0.000287175287463121, -0.001609904661518256], [-0.004413176715291988, -0.00048567740452869733]
    a2, b2 = [-0.013813880720802205, 0.00176277710945042], [-0.018514232723557313, 0.0028870043664399785]
    assert _contacts([[a1, b1], [a2, b2]]) == []
    # The same segments moved so that they cross are still found.
    assert _contacts([[a1, b1], [[-0.002, -0.002], [-0.002, 0.002]]]) == [[0, 1]]


def test_contact_rules_of_shared_points() -> None:
    # Curves of one segment each: every segment is its curve's first and last, so a shared point
    # is the legitimate meeting of two curve ends unless the two run along one line from it.
    assert _contacts([[[0, 0], [1, 0]], [[0, 0], [0, 1]]]) == []  # an L at a shared end
    assert _contacts([[[0, 0], [1, 0]], [[0, 0], [2, 0]]]) == [[0, 1]]  # overlapping from the shared end
    assert _contacts([[[0, 0], [1, 0]], [[0, 0], [-1, 0]]]) == []  # in line, opposite ways
    assert _contacts([[[0, 0], [2, 0]], [[1, 0], [1, 1]]]) == [[0, 1]]  # an end on the other's middle: a touch
    # Two segments of one open curve share a joint only if consecutive: a closed polyline
    # that is not a closed curve touches itself where it returns to its start.
    square = [[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]]
    pts = np.array([square], dtype=float)
    assert _core.topology_contacts(pts, np.zeros(1, dtype=np.uint8), 100).tolist() == [[0, 3]]
    assert _core.topology_contacts(pts, np.ones(1, dtype=np.uint8), 100).tolist() == []
    # The core refuses what it cannot bin (a Topology never holds such points).
    with pytest.raises(InternalError, match="topology_contacts: points must be finite"):
        _core.topology_contacts(np.array([[[0.0, 0.0], [np.nan, 1.0]]]), np.zeros(1, dtype=np.uint8), 10)
    # The search stops at the limit.
    star = np.array([[[np.cos(a), np.sin(a)], [-np.cos(a), -np.sin(a)]] for a in np.linspace(0, 3, 6)])
    assert len(_core.topology_contacts(star, np.zeros(6, dtype=np.uint8), 100)) == 15
    assert len(_core.topology_contacts(star, np.zeros(6, dtype=np.uint8), 4)) == 4


def test_hairpins_are_counted() -> None:
    t = examples.two_block_shape(p=6, amp=0.0)
    c = t.block_sides(0)[1][0]
    pts = t.kernel_arrays()["points"]
    assert count_hairpins(t) == 0
    pts[c, 2] = (1.0, 0.9)  # the curve runs up to 0.9, back down to 0.6, then up again: 2 reversals
    d = diagnostics(t.with_points(pts))
    assert d["hairpins"] == 2
    assert d["crossings"] >= 1


def test_validate_is_fast_on_100_blocks() -> None:
    t = examples.block_grid(10, 10, p=40, jitter=0.2)
    assert t.n_blocks == 100
    t.errors()
    start = time.perf_counter()
    for _ in range(5):
        assert t.errors() == []
    per_call = (time.perf_counter() - start) / 5
    # Measured about 0.02 s on the development machine; the bound only guards against a
    # quadratic search creeping back in (a brute-force pair test takes tens of seconds here).
    assert per_call < 0.5


def test_collapsed_topology_is_reported_quickly() -> None:
    # Every interior point on one spot: quadratically many contacts, a bounded, quick answer.
    from mbtopo import constants

    t = examples.block_grid(10, 10, p=40)
    pts = t.kernel_arrays()["points"]
    free = ~t.vertex_fixed
    inner = np.array([t.curve_kind(c) == "interior" for c in range(t.n_curves)])
    ends = t.kernel_arrays()["curve_ends"]
    for c in np.flatnonzero(inner):
        keep0, keep1 = pts[c, 0].copy(), pts[c, -1].copy()
        pts[c] = (5.0, 5.0)
        if not free[ends[c, 0]]:
            pts[c, 0] = keep0
        if not free[ends[c, 1]]:
            pts[c, -1] = keep1
    bad = t.with_points(pts)
    start = time.perf_counter()
    d = bad.diagnostics()
    errs = bad.errors()
    assert time.perf_counter() - start < 10.0
    assert d["crossings"] == constants.MAX_CROSSINGS_LISTED
    assert any(e.startswith("...") and "more crossing segment pairs" in e for e in errs)


def test_one_long_curve_among_short_ones() -> None:
    # A fine grid of short segments plus one curve straight across the domain: the grid
    # search must stay bounded and still find every crossing.
    t = examples.block_grid(2, 1, p=400)
    c = t.block_sides(0)[1][0]  # the shared curve x = 1
    pts = t.kernel_arrays()["points"]
    pts[c, t.p // 2] = (1.5, 1.5)  # one point poked through the top wall: two long segments
    crossings = find_crossings(t.with_points(pts))
    top = next(e for e in range(t.n_curves) if t.curve_kind(e) == "exterior"
               and (t.points_of(e)[:, 1] == 1.0).all() and t.points_of(e)[:, 0].max() > 1.0)
    assert {(a, b) for a, _, b, *_ in crossings} == {(min(c, top), max(c, top))}
    # Two segments of c cross the top wall once each.
    assert len(crossings) == 2

"""Topology.from_blocks: the exterior/interior rule, explicit exterior sides, given interior points, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo.errors import TopologyError
from mbtopo.geometry import Domain, Loop, naca
from mbtopo.topology import Topology, examples

BOX = Loop("box", [[0, 0], [2, 0], [2, 1], [0, 1]], kind="outer")
XY = [[0, 0], [1, 0], [2, 0], [2, 1], [1, 1], [0, 1]]
BLOCKS = [[0, 1, 4, 5], [1, 2, 3, 4]]


def test_vertices_near_a_loop_are_fixed_and_snapped() -> None:
    eps = 0.5e-7 * Domain(BOX).diagonal
    xy = np.array(XY, dtype=float)
    xy[1, 1] += eps          # within ON_LOOP_REL of the bottom wall
    xy[3] += (eps, -eps)     # near the loop corner (2, 1): takes it exactly
    t = Topology.from_blocks(Domain(BOX), xy, BLOCKS, p=5)
    assert t.vertex_fixed.all()
    assert t.vertices[1].tolist() == [1.0, 0.0]
    assert t.vertices[3].tolist() == [2.0, 1.0]
    assert t.vertex_s[3] == 3.0 and t.vertex_loop[3] == 0


def test_vertex_off_the_loop_is_free() -> None:
    box = Loop("box", [[0, 0], [3, 0], [3, 1], [0, 1]], kind="outer")
    xy = [[0, 0], [1.5, 0], [3, 0], [3, 1], [1.5, 1], [0, 1], [1.5, 0.5]]
    t = Topology.from_blocks(Domain(box), xy, [[0, 1, 6, 5], [1, 2, 3, 6], [6, 3, 4, 5]], p=4)
    assert t.vertex_fixed.tolist() == [True] * 6 + [False]
    assert np.isnan(t.vertex_s[6]) and t.vertex_loop[6] == -1
    # Triangle-like region split into 3 quads around one 3-valent interior vertex.
    t.validate()
    assert t.vertex_valence[6] == 3


def test_side_between_loop_neighbours_against_the_loop_direction_is_interior() -> None:
    # The chord 1 -> 0 runs against the loop (0 -> 1 is the loop direction), so it is an
    # interior straight curve, not the arc.
    t = Topology.from_blocks(Domain(BOX), XY, [[1, 0, 5, 4], [1, 2, 3, 4]], p=4)
    c = t.block_sides(0)[0][0]
    assert t.curve_kind(c) == "interior"


def test_explicit_exterior_checks_via_and_loop() -> None:
    t = Topology.from_blocks(Domain(BOX), XY, BLOCKS, p=5, exterior=[(2, 3, "box", (2.0, 0.5)), (5, 0, "box", (0, 0.5))])
    assert t == Topology.from_blocks(Domain(BOX), XY, BLOCKS, p=5)
    with pytest.raises(TopologyError, match=r"block 1 side 1 \(2 -> 3\): via point \[1.0, 0.0\] is not on the arc "
                                            r"of loop 'box' from vertex 2 forward to vertex 3"):
        Topology.from_blocks(Domain(BOX), XY, BLOCKS, p=5, exterior=[(2, 3, "box", (1.0, 0.0))])
    with pytest.raises(TopologyError, match=r"exterior side 2 -> 3: no loop named 'farfield'"):
        Topology.from_blocks(Domain(BOX), XY, BLOCKS, p=5, exterior=[(2, 3, "farfield", None)])
    box = Loop("box", [[0, 0], [3, 0], [3, 1], [0, 1]], kind="outer")
    xy = [[0, 0], [1.5, 0], [3, 0], [3, 1], [1.5, 1], [0, 1], [1.5, 0.5]]
    with pytest.raises(TopologyError, match=r"exterior side 6 -> 3: vertex 6 is not on loop 'box'"):
        Topology.from_blocks(Domain(box), xy, [[0, 1, 6, 5]], p=4, exterior=[(6, 3, "box", None)])
    with pytest.raises(TopologyError, match=r"block 0 side 0 \(0 -> 2\): the arc of loop 'box' from vertex 0 "
                                            r"forward to vertex 2 passes vertex 1"):
        Topology.from_blocks(Domain(box), xy, [[0, 2, 3, 5]], p=4, exterior=[(0, 2, "box", None)])
    with pytest.raises(TopologyError, match=r"exterior side 3 -> 2: no block has a side from vertex 3 to vertex 2"):
        Topology.from_blocks(Domain(BOX), XY, BLOCKS, p=5, exterior=[(3, 2, "box", None)])
    with pytest.raises(TopologyError, match=r"via loop point 9 out of range 0..3"):
        Topology.from_blocks(Domain(BOX), XY, BLOCKS, p=5, exterior=[(2, 3, "box", 9)])


def test_explicit_closed_side_must_be_the_only_vertex() -> None:
    c3 = examples.c3_naca0012(p=8, n=30)
    xy = np.vstack([c3.vertices, [[0.0, 0.0]]])
    with pytest.raises(TopologyError, match=r"a closed side needs vertex 0 to be the only vertex on loop "
                                            r"'naca0012', but vertex 6 is on it too"):
        Topology.from_blocks(c3.domain, xy, c3.blocks, p=8, exterior=[(0, 0, "naca0012", None)])
    ok = Topology.from_blocks(c3.domain, c3.vertices, c3.blocks, p=8, exterior=[(0, 0, "naca0012", (0.0, 0.0))])
    assert ok == c3
    # The far-field side T_top -> T_bot passes the loop's top-left corner (loop point 3).
    ok = Topology.from_blocks(c3.domain, c3.vertices, c3.blocks, p=8, exterior=[(1, 2, "farfield", 3)])
    assert ok == c3
    with pytest.raises(TopologyError, match=r"via point \[5.5, 5.0\] is not on the arc of loop 'farfield'"):
        Topology.from_blocks(c3.domain, c3.vertices, c3.blocks, p=8, exterior=[(1, 2, "farfield", 2)])


def test_interior_points_either_direction() -> None:
    arc = np.array([[1.0, 0.0], [1.2, 0.5], [1.0, 1.0]])
    a = Topology.from_blocks(Domain(BOX), XY, BLOCKS, p=9, interior_points={(1, 4): arc})
    b = Topology.from_blocks(Domain(BOX), XY, BLOCKS, p=9, interior_points={(4, 1): arc[::-1]})
    assert a == b
    c = a.block_sides(0)[1][0]
    assert a.points_of(c)[4].tolist() == pytest.approx([1.2, 0.5])


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"interior_points": {(0, 1): [[0, 0], [1, 0]]}}, r"interior_points \(0, 1\): no interior curve joins"),
    ({"interior_points": {(1, 4): [[1, 0.1], [1, 1]]}}, r"interior_points \(1, 4\): polyline end \[1.0, 0.1\] is "
                                                        r"not at vertex 1"),
    ({"interior_points": {(1, 4): [[1, 0]]}}, r"interior_points \(1, 4\): need a finite \(m >= 2, 2\) array"),
    ({"interior_points": {(1, 4): [[1, 0], [np.nan, 1], [1, 1]]}}, r"interior_points \(1, 4\): need a finite"),
    ({"interior_points": {7: [[1, 0], [1, 1]]}}, r"interior_points key 7: expected a vertex pair"),
    ({"exterior": [(1, 2)]}, r"exterior entry \(1, 2\): expected \(a, b, loop_name, via\)"),
])
def test_bad_optional_arguments(kwargs: dict, match: str) -> None:
    with pytest.raises(TopologyError, match=match):
        Topology.from_blocks(Domain(BOX), XY, BLOCKS, p=5, **kwargs)


@pytest.mark.parametrize(("vertices", "blocks", "p", "match"), [
    (XY, BLOCKS, 1, r"p must be an integer of at least 2, got 1"),
    (XY, BLOCKS, 2.5, r"p must be an integer of at least 2, got 2.5"),
    ([[0, 0, 0]], BLOCKS, 4, r"vertices must be an \(nv, 2\) array, got shape \(1, 3\)"),
    ([[0, 0], [np.inf, 1]], BLOCKS, 4, r"vertex 1: coordinates not finite"),
    ([[0, 0], [1e200, 1]], BLOCKS, 4, r"vertex 1: coordinate beyond constants.MAX_COORDINATE = 1e\+100"),
    (XY, [[0, 1, 4]], 4, r"blocks must be an \(nb, 4\) array of corner ids, got shape \(1, 3\)"),
    (XY, [[0, 1, 4, 5.5]], 4, r"blocks must hold integer vertex ids"),
    (XY, [[0, 1, 4, 6]], 4, r"block 0: corner 3 is vertex 6, out of range 0..5"),
    (XY, [], 4, r"blocks must be an \(nb, 4\) array"),
    ([["a", "b"]], BLOCKS, 4, r"vertices and blocks must be numeric arrays"),
])
def test_bad_input(vertices, blocks, p, match) -> None:
    with pytest.raises(TopologyError, match=match):
        Topology.from_blocks(Domain(BOX), vertices, blocks, p=p)


def test_coinciding_vertices_on_a_loop() -> None:
    with pytest.raises(TopologyError, match=r"vertices 1 and 6 coincide on loop 'box'"):
        Topology.from_blocks(Domain(BOX), XY + [[1, 0]], BLOCKS, p=4)


def test_domain_type_is_checked() -> None:
    with pytest.raises(TopologyError, match=r"domain must be a mbtopo.geometry.Domain, not Loop"):
        Topology.from_blocks(BOX, XY, BLOCKS, p=4)  # type: ignore[arg-type]


def test_example_parameters_are_checked() -> None:
    with pytest.raises(TopologyError, match=r"lean_deg = 60.0 puts the trailing-edge lines outside the far field"):
        examples.c3_naca0012(lean_deg=60.0)
    with pytest.raises(TopologyError, match=r"far-field half-width must be positive"):
        examples.o8_naca0012(half=0.0)


def test_o8_vertices_are_where_documented() -> None:
    t = examples.o8_naca0012(p=10, half=8.0, n=40)
    af = t.domain.elements[0]
    assert t.vertices[0].tolist() == [1.0, 0.0] and t.vertices[2].tolist() == [0.0, 0.0]
    assert t.vertices[1, 0] == pytest.approx(0.3) and t.vertices[1, 1] > 0 > t.vertices[3, 1]
    assert all(af.project(t.vertices[k])[1] < 1e-12 for k in range(4))
    np.testing.assert_allclose(np.hypot(t.vertices[4:8, 0] - 0.5, t.vertices[4:8, 1]), np.sqrt(4.0))
    np.testing.assert_allclose(t.vertices[8:], [[8.5, 0], [0.5, 8], [-7.5, 0], [0.5, -8]], atol=1e-15)
    assert naca("0012", n=40) == af

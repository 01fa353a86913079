"""The medial graph does not depend on placement, scale, loop start or loop orientation."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from scipy.spatial import cKDTree
from test_medial_cases import channel_with_hole, graph_segments, hausdorff, l_shape, real_domain

from mbtopo.geometry import Domain, Loop
from mbtopo.medial import MedialGraph, medial_axis

ANGLE, SCALE, SHIFT = 37.0, 2.5, np.array([10.0, -3.0])


def _map(dom: Domain, f: Callable[[Loop], np.ndarray]) -> Domain:
    loops = [Loop(lp.name, f(lp), kind=lp.kind) for lp in dom.loops]
    return Domain(loops[0], loops[1:])


def _rot(p: np.ndarray) -> np.ndarray:
    c, s = np.cos(np.radians(ANGLE)), np.sin(np.radians(ANGLE))
    return p @ np.array([[c, -s], [s, c]]).T


TRANSFORMS: dict[str, tuple[Callable[[Loop], np.ndarray], Callable[[np.ndarray], np.ndarray], float]] = {
    "rotate": (lambda lp: _rot(lp.points), _rot, 1.0),
    "translate": (lambda lp: lp.points + SHIFT, lambda p: p + SHIFT, 1.0),
    "scale": (lambda lp: lp.points * SCALE, lambda p: p * SCALE, SCALE),
    "shift start": (lambda lp: np.roll(lp.points, 3, axis=0), lambda p: p, 1.0),
    "reverse": (lambda lp: lp.points[::-1], lambda p: p, 1.0),
}


def assert_same_graph(a: MedialGraph, b: MedialGraph, move: Callable[[np.ndarray], np.ndarray], scale: float,
                      tol: float) -> None:
    assert a.n_nodes == b.n_nodes and a.n_chains == b.n_chains
    assert sorted(a.node_degree.tolist()) == sorted(b.node_degree.tolist())
    assert len(a.normal_xy) == len(b.normal_xy)
    assert [len(x) for x in a.loops] == [len(x) for x in b.loops]
    moved = move(a.node_xy)
    d, k = cKDTree(b.node_xy).query(moved)
    assert d.max() <= tol, d.max()
    assert len(set(k.tolist())) == a.n_nodes  # a bijection
    np.testing.assert_allclose(b.node_radius[k], a.node_radius * scale, atol=tol)
    np.testing.assert_array_equal(b.node_degree[k], a.node_degree)
    # The sampled axes coincide as curves (Hausdorff distance of the chain polylines).
    pa, pb = move(a.samples()[0]), b.samples()[0]
    sa = move(graph_segments(a).reshape(-1, 2)).reshape(-1, 2, 2)
    assert hausdorff(pa, sa, pb, graph_segments(b)) <= tol


CASES = {"L-shape": l_shape, "channel with hole": channel_with_hole, "NLR 7301 + flap": lambda: real_domain("nlr7301")}


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("how", sorted(TRANSFORMS))
@pytest.mark.parametrize("prune", [False, True])
def test_invariance(case: str, how: str, prune: bool):
    dom = CASES[case]()
    f, move, scale = TRANSFORMS[how]
    a = medial_axis(dom, prune=prune)
    b = medial_axis(_map(dom, f), prune=prune)
    assert_same_graph(a, b, move, scale, 1e-9 * dom.diagonal * scale)

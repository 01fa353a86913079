"""Pruning discretisation artefacts (ALGORITHMS.md 3.8): what goes, what stays, what is returned."""

from __future__ import annotations

import numpy as np
import pytest
from test_medial_cases import outer, real_domain

from mbtopo.geometry import Domain
from mbtopo.medial import MedialGraph, PruneOptions, medial_axis
from mbtopo.medial.prune import Boundary


def length(g: MedialGraph) -> float:
    return sum(float(np.hypot(*np.diff(g.chain(c)[0], axis=0).T).sum()) for c in range(g.n_chains))


def pruned_length(g: MedialGraph) -> float:
    p = g.pruned
    return sum(float(np.hypot(*np.diff(p.sample_xy[p.sample_offsets[i]:p.sample_offsets[i + 1]], axis=0).T).sum())
               for i in range(len(p)))


def leaf_angles(g: MedialGraph, dom: Domain) -> np.ndarray:
    """Interior angle of the boundary vertex at every leaf (nan for an interior leaf)."""
    from mbtopo.medial import flatten

    xy, off = flatten(dom)
    bd = Boundary.from_loops(xy, off)
    out = []
    for u in g.leaves:
        _, site = g.touching(int(u))
        pts = site[site < len(xy)]
        out.append(bd.angle_deg[pts[0]] if g.node_radius[u] < 1e-9 and pts.size else np.nan)
    return np.array(out)


def test_dipped_wall_vertex_leaf_is_pruned_bumped_one_has_none():
    dipped = Domain(outer([[0, 0], [1, -0.02], [2, 0], [2, 1], [0, 1]]))
    raw = medial_axis(dipped, prune=False)
    assert len(raw.leaves) == 5  # 4 corners + the spurious leaf from the dipped vertex
    g = medial_axis(dipped)
    assert len(g.leaves) == 4 and len(g.pruned) == 1
    assert g.pruned.boundary_vertex.tolist() == [1]
    assert g.pruned.angle_deg[0] == pytest.approx(180 - 2 * np.degrees(np.arctan(0.02)))
    # The pruned chain starts at the dipped vertex.
    np.testing.assert_allclose(g.pruned.sample_xy[0], [1, -0.02], atol=1e-12)
    bumped = Domain(outer([[0, 0], [1, 0.02], [2, 0], [2, 1], [0, 1]]))
    g = medial_axis(bumped, prune=False)
    assert len(g.leaves) == 4 and len(g.normal_xy) == 2
    assert 1 in g.piece_kind  # a parabola between the bumped vertex and the top wall


@pytest.mark.parametrize("name, expected", [("nlr7301", 99), ("30p30n", 157)])
def test_real_sections_keep_no_leaf_at_a_smooth_convex_vertex(name: str, expected: int):
    dom = real_domain(name)
    raw = medial_axis(dom, prune=False)
    g = medial_axis(dom)
    # The count is a measurement on these files; the prototype removed 99 (NLR) and 156 (30P-30N).
    assert len(g.pruned) == expected
    assert (g.pruned.angle_deg >= 135).all() and (g.pruned.angle_deg < 180).all()
    ang = leaf_angles(g, dom)
    assert not ((ang >= 135) & (ang < 180)).any(), ang
    assert len(leaf_angles(raw, dom)) > len(ang)
    # Nothing is lost: the kept and the pruned chains add up to the unpruned medial axis.
    assert length(g) + pruned_length(g) == pytest.approx(length(raw), rel=1e-12)
    assert [len(lp) > 0 for lp in g.loops] == [True] * len(dom.elements)


def teeth(n: int = 20) -> Domain:
    """A 4 x 1 channel whose bottom wall carries n small triangular teeth (90 degree tips)."""
    w = 4.0 / n
    bottom = []
    for k in range(n):
        bottom += [[k * w, 0.0], [k * w + w / 2, w / 2]]
    pts = np.array(bottom + [[4.0, 0.0], [4.0, 1.0], [0.0, 1.0]])
    return Domain(outer(pts))


def test_lambda_rule_removes_small_teeth_that_the_angle_rule_keeps():
    dom = teeth(n=200)
    by_angle = medial_axis(dom)
    tips = np.flatnonzero(np.isclose(leaf_angles(by_angle, dom), 90.0))
    assert len(tips) >= 200  # every tooth tip (90 deg) keeps its leaf
    lam = medial_axis(dom, prune=PruneOptions(lambda_rel=0.05 / dom.diagonal))
    assert set(lam.pruned.rule.tolist()) >= {"lambda"}
    assert (lam.pruned.rule == "lambda").sum() >= 199
    assert len(lam.leaves) <= 4  # the channel corners (or fewer: the end tooth merges a corner)


def test_prune_false_returns_nothing_pruned():
    g = medial_axis(real_domain("williams"), prune=False)
    assert len(g.pruned) == 0 and g.pruned.sample_offsets.tolist() == [0]


def test_stricter_angle_prunes_less():
    dom = real_domain("30p30n")
    a = medial_axis(dom, prune=PruneOptions(min_angle_deg=135.0))
    b = medial_axis(dom, prune=PruneOptions(min_angle_deg=170.0))
    assert 0 < len(b.pruned) < len(a.pruned)

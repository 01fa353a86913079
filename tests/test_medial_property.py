"""The defining property of the medial axis on real aerofoils, checked with a numpy oracle.

Every sample of every medial edge is at its stored radius from the boundary, and that distance
is attained on at least two distinct boundary points.
"""

from __future__ import annotations

import pytest
from test_medial_cases import REAL, channel_with_hole, check_defining_property, chord_of, l_shape, real_domain

from mbtopo.medial import medial_axis

REL = 1e-9  # relative to the chord


@pytest.mark.parametrize("name", sorted(REAL))
@pytest.mark.parametrize("prune", [False, True])
def test_every_sample_is_equidistant_from_two_boundary_points(name: str, prune: bool):
    dom = real_domain(name)
    g = medial_axis(dom, prune=prune)
    tol = REL * chord_of(dom)
    res = check_defining_property(dom, *g.samples(), tol)
    assert res["worst"] <= tol, res
    assert res["single"] == 0, res
    assert res["corner"] < 0.05 * res["n"], res


@pytest.mark.parametrize("make", [l_shape, channel_with_hole])
def test_defining_property_on_shapes_with_parabolas(make):
    dom = make()
    g = medial_axis(dom, prune=False, samples_per_edge=17)
    res = check_defining_property(dom, *g.samples(), 1e-12)
    assert res["worst"] <= 1e-12 and res["single"] == 0, res


def test_node_radii_and_spokes_match_the_oracle():
    dom = real_domain("30p30n")
    g = medial_axis(dom, prune=False)
    tol = REL * chord_of(dom)
    res = check_defining_property(dom, g.node_xy, g.node_radius, tol)
    assert res["worst"] <= tol and res["single"] == 0, res
    import numpy as np
    for i in range(g.n_nodes):
        xy, _ = g.touching(i)
        np.testing.assert_allclose(np.hypot(*(xy - g.node_xy[i]).T), g.node_radius[i], atol=tol)

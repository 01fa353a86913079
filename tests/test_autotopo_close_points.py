"""generate on a loop with two points closer than the triangulation can resolve: a clear
TopologyError at once, not an edge recovery that doubles its points every round (UIUC
rhodesg34r: a trailing-edge base of 1e-6 chord hung generate)."""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo.errors import TopologyError
from mbtopo.geometry import Domain, Loop, naca
from mbtopo.topology import generate


def test_a_trailing_edge_base_below_the_triangulation_precision_is_a_clear_error() -> None:
    pts = naca("0012", n=60).points
    lp = Loop("tiny_base", np.vstack([pts, pts[0] + [0.0, -1e-6]]))  # a base 1e-6 long at the trailing edge
    assert len(lp) == len(pts) + 1
    with pytest.raises(TopologyError, match=r"on loop 'tiny_base' is [0-9.e-]+ from the point .*too close for the "
                       r"triangulation \(Qhull left it out\), so the edge to .* cannot be recovered"):
        generate(Domain.with_farfield([lp], "box:5"), p=3)

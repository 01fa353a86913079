"""The processing targets of the automatic topology (issue 5) and the processing that aims at them."""

from __future__ import annotations

import numpy as np

from mbtopo.process import Weights, optimise
from mbtopo.topology.generate.report import boundary_singular_vertices, regular_corner_mask, singular_vertices
from mbtopo.topology.report import corner_angles

#: Every block corner at a non-singular vertex must lie in this range (degrees) ...
CORNER_RANGE = (30.0, 150.0)
#: ... and the mean abs(theta - 90) over corners at free 4-valent vertices must be below this.
MEAN_DEV_MAX = 10.0


def process(topo):
    """The processing of docs/automatic-topology.md: the paper's weights, L-BFGS, sliding walls."""
    return optimise(topo, Weights(), method="lbfgs", slide_boundary=True)


def corner_figures(topo) -> dict:
    """min, max and count outside ``CORNER_RANGE`` of the corners at non-singular vertices; mean4.

    Singular: free vertices of valence other than 4 and fixed vertices whose number of blocks
    is not the regular one for the domain's angle there (``boundary_singular_vertices``).
    ``outside_at_fixed`` counts the corners outside the range with every fixed vertex counted as
    non-singular (the rule of sessions before the boundary one), for the record.
    """
    ang = corner_angles(topo)
    free_sing = singular_vertices(topo)
    a = ang[~(free_sing | boundary_singular_vertices(topo, ang))[topo.blocks]]
    strict = ang[~free_sing[topo.blocks]]
    reg = ang[regular_corner_mask(topo)]
    lo, hi = CORNER_RANGE
    return {"min": float(a.min()), "max": float(a.max()), "outside": int(((a < lo) | (a > hi)).sum()),
            "outside_at_fixed": int(((strict < lo) | (strict > hi)).sum()),
            "mean4": float(np.abs(reg - 90.0).mean()) if reg.size else float("nan")}

"""The exact medial axis of multi-element domains (CGAL's segment Delaunay graph).

Examples
--------
>>> from mbtopo.geometry import Domain, Loop
>>> from mbtopo.medial import medial_axis
>>> g = medial_axis(Domain(Loop("sq", [[0, 0], [1, 0], [1, 1], [0, 1]], kind="outer")))
>>> int(g.node_degree.max()), g.node_xy[g.branch_points].tolist()
(4, [[0.5, 0.5]])
"""

from __future__ import annotations

from .extract import flatten, medial_axis
from .graph import MedialGraph, Pruned
from .plot import plot, save_plot
from .prune import PruneOptions

__all__ = ["MedialGraph", "PruneOptions", "Pruned", "flatten", "medial_axis", "plot", "save_plot"]

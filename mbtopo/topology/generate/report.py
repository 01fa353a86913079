"""The report of an automatic topology: blocks, valences, singular vertices, corner angles."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..model import Topology
from ..report import corner_angle_stats, corner_angles, valence_histogram

__all__ = ["singular_vertices", "regular_corner_mask", "topology_report"]


def singular_vertices(topo: Topology) -> np.ndarray:
    """Boolean mask of singular vertices: free vertices of valence other than 4.

    Examples
    --------
    >>> from mbtopo.topology.examples import c3_naca0012
    >>> int(singular_vertices(c3_naca0012(p=10, n=30)).sum())
    0
    """
    return (~topo.vertex_fixed) & (topo.vertex_valence != 4)


def regular_corner_mask(topo: Topology) -> np.ndarray:
    """(nb, 4) mask of block corners at free vertices of valence 4.

    Examples
    --------
    >>> from mbtopo.topology.examples import block_grid
    >>> bool(regular_corner_mask(block_grid(3, 3)).any())
    True
    """
    reg = (~topo.vertex_fixed) & (topo.vertex_valence == 4)
    return reg[topo.blocks]


def topology_report(topo: Topology) -> dict[str, Any]:
    """Figures of a topology for ``mbtopo topology --report``.

    Examples
    --------
    >>> from mbtopo.topology.examples import c3_naca0012
    >>> r = topology_report(c3_naca0012(p=10, n=30))
    >>> r["n_blocks"], r["singularities"]
    (3, [])
    """
    ang = corner_angles(topo)
    sing = np.flatnonzero(singular_vertices(topo))
    reg = regular_corner_mask(topo)
    nonsing = ~singular_vertices(topo)[topo.blocks]
    return {
        "valid": not topo.errors(),
        "n_blocks": topo.n_blocks,
        "n_vertices": topo.n_vertices,
        "valence_histogram": valence_histogram(topo),
        "free_valence_histogram": valence_histogram(topo, "free"),
        "singularities": [{"vertex": int(v), "valence": int(topo.vertex_valence[v]),
                           "xy": [float(x) for x in topo.vertices[v]]} for v in sing],
        "corner_angles_deg": corner_angle_stats(topo),
        "corner_angles_at_non_singular_deg": {"min": float(ang[nonsing].min()), "max": float(ang[nonsing].max())}
        if nonsing.any() else {},
        "mean_abs_dev_from_90_at_4_valent_deg": float(np.abs(ang[reg] - 90.0).mean()) if reg.any() else None,
    }

"""The report of an automatic topology: blocks, valences, singular vertices, corner angles."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..model import Topology
from ..report import corner_angle_stats, corner_angles, valence_histogram

__all__ = ["singular_vertices", "boundary_singular_vertices", "boundary_angles", "regular_corner_mask",
           "singularity_lists", "topology_report"]


def singular_vertices(topo: Topology) -> np.ndarray:
    """Boolean mask of singular vertices: free vertices of valence other than 4.

    Examples
    --------
    >>> from mbtopo.topology.examples import c3_naca0012
    >>> int(singular_vertices(c3_naca0012(p=10, n=30)).sum())
    0
    """
    return (~topo.vertex_fixed) & (topo.vertex_valence != 4)


def boundary_singular_vertices(topo: Topology, angles: np.ndarray | None = None) -> np.ndarray:
    """Boolean mask of singular boundary vertices: fixed vertices whose number of block corners
    differs from the regular number for the domain's angle there.

    A fixed vertex where k blocks meet is regular when k = max(1, round(alpha / 90 deg)), alpha
    being the flow domain's angle at the vertex (:func:`boundary_angles`): two blocks on a smooth
    wall, one at a box corner, four at a sharp trailing edge. Otherwise its corners cannot all be
    90 deg however the curves are placed (three blocks on a flat wall average 60 deg), which is
    what makes an interior vertex of valence other than 4 singular (docs/automatic-topology.md,
    "Singular boundary vertices").

    Parameters
    ----------
    topo : Topology
    angles : ndarray, shape (n_blocks, 4), optional
        Block corner angles in degrees (:func:`mbtopo.topology.report.corner_angles`), if already
        computed.

    Examples
    --------
    The O-grid's trailing edge (two blocks in about 344 deg) is singular, its other wall and
    far-field vertices (two blocks on smooth walls) are not; a block grid has none:

    >>> from mbtopo.topology.examples import block_grid, o8_naca0012
    >>> t = o8_naca0012(p=10)
    >>> [int(v) for v in np.flatnonzero(boundary_singular_vertices(t))], t.vertices[0].tolist()
    ([0], [1.0, 0.0])
    >>> int(boundary_singular_vertices(block_grid(3, 3)).sum())
    0
    """
    k, alpha = _blocks_and_angles(topo, corner_angles(topo) if angles is None else angles)
    return _singular_at(topo, k, alpha)


def _blocks_and_angles(topo: Topology, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per vertex: the number of block corners, and the angle its regularity is judged by (the
    geometry's, or what the blocks cover where the vertex is not between two arcs)."""
    k, covered = _corners_at_vertices(topo, angles)
    alpha = _geometry_angles(topo, covered)
    return k, np.where(np.isnan(alpha), covered, alpha)


def _singular_at(topo: Topology, k: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """Fixed vertices whose block count ``k`` is not max(1, round(alpha / 90))."""
    ideal = np.maximum(1, np.floor(alpha / 90.0 + 0.5)).astype(np.int64)
    return topo.vertex_fixed & (k > 0) & (k != ideal)


def boundary_angles(topo: Topology, angles: np.ndarray | None = None) -> np.ndarray:
    """The flow domain's angle (degrees) at every fixed vertex, from the geometry (NaN elsewhere).

    Measured between the two geometry arcs that leave the vertex (the loop polyline's own
    directions there, so a smooth wall gives about 180 deg whatever the curve tangents used for
    the block corners say), on the side the vertex's block corners cover.

    Examples
    --------
    >>> from mbtopo.topology.examples import block_grid
    >>> a = boundary_angles(block_grid(2, 2))
    >>> sorted(set(np.round(a[~np.isnan(a)], 6).tolist()))
    [90.0, 180.0]
    """
    _, covered = _corners_at_vertices(topo, corner_angles(topo) if angles is None else angles)
    return _geometry_angles(topo, covered)


def _geometry_angles(topo: Topology, covered: np.ndarray) -> np.ndarray:
    """:func:`boundary_angles` given the block corners' sum at each vertex (which side is the flow)."""
    dirs: dict[int, list[np.ndarray]] = {}
    shortest: dict[int, float] = {}
    for c in range(topo.n_curves):
        lp = topo.curve_loop(c)
        if lp is None:
            continue
        li, s0, s1 = lp
        loop = topo.domain.loops[li]
        length = loop.arc_length(s0, s1)
        start = float(loop.wrap(s0))
        # within half the loop's shortest segment, so the direction is that of the polyline's
        # segment at the end (and is not lost in rounding far from the origin)
        if li not in shortest:
            shortest[li] = float(np.diff(loop.arclength).min())
        step = 0.5 * min(shortest[li], length)
        a, b = loop.point_at(start), loop.point_at(start + length)
        for v in set(topo.curve_ends(c)):
            x = topo.vertices[v]
            if v == topo.curve_ends(c)[0] == topo.curve_ends(c)[1]:  # a closed whole-loop curve
                dirs.setdefault(v, []).extend([loop.point_at(start + step) - a, loop.point_at(start + length - step) - b])
            elif np.hypot(*(a - x)) <= np.hypot(*(b - x)):
                dirs.setdefault(v, []).append(loop.point_at(start + step) - a)
            else:
                dirs.setdefault(v, []).append(loop.point_at(start + length - step) - b)
    out = np.full(topo.n_vertices, np.nan)
    for v, d in dirs.items():
        if len(d) != 2 or not topo.vertex_fixed[v]:
            continue
        turn = np.degrees(np.arctan2(d[0][0] * d[1][1] - d[0][1] * d[1][0], d[0] @ d[1])) % 360.0
        out[v] = min((turn, 360.0 - turn), key=lambda t: abs(t - covered[v]))
    return out


def _corners_at_vertices(topo: Topology, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per vertex: the number of block corners there and the sum of their angles (degrees)."""
    k = np.zeros(topo.n_vertices, dtype=np.int64)
    total = np.zeros(topo.n_vertices)
    np.add.at(k, topo.blocks.ravel(), 1)
    np.add.at(total, topo.blocks.ravel(), np.asarray(angles, dtype=np.float64).ravel())
    return k, total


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


def singularity_lists(topo: Topology) -> dict[str, list[dict[str, Any]]]:
    """``singularities`` (free vertices of valence other than 4: vertex, valence, xy) and
    ``boundary_singularities`` (:func:`boundary_singular_vertices`: vertex, blocks, angle_deg, xy).

    Examples
    --------
    >>> from mbtopo.topology.examples import o8_naca0012
    >>> r = singularity_lists(o8_naca0012(p=10))
    >>> r["singularities"], [(d["vertex"], d["blocks"]) for d in r["boundary_singularities"]]
    ([], [(0, 2)])
    """
    return _singularities(topo, corner_angles(topo))[2]


def _singularities(topo: Topology, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray, dict[str, list[dict[str, Any]]]]:
    """The free and the boundary singular masks, and :func:`singularity_lists`."""
    free = singular_vertices(topo)
    k, alpha = _blocks_and_angles(topo, angles)
    bsing = _singular_at(topo, k, alpha)
    return free, bsing, {
        "singularities": [{"vertex": int(v), "valence": int(topo.vertex_valence[v]),
                           "xy": topo.vertices[v].tolist()} for v in np.flatnonzero(free)],
        "boundary_singularities": [{"vertex": int(v), "blocks": int(k[v]), "angle_deg": float(alpha[v]),
                                    "xy": topo.vertices[v].tolist()} for v in np.flatnonzero(bsing)]}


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
    free, bsing, lists = _singularities(topo, ang)
    reg = regular_corner_mask(topo)
    nonsing = ~(free | bsing)[topo.blocks]
    return {
        "valid": not topo.errors(),
        "n_blocks": topo.n_blocks,
        "n_vertices": topo.n_vertices,
        "valence_histogram": valence_histogram(topo),
        "free_valence_histogram": valence_histogram(topo, "free"),
        **lists,
        "corner_angles_deg": corner_angle_stats(topo),
        "corner_angles_at_non_singular_deg": {"min": float(ang[nonsing].min()), "max": float(ang[nonsing].max())}
        if nonsing.any() else {},
        "mean_abs_dev_from_90_at_4_valent_deg": float(np.abs(ang[reg] - 90.0).mean()) if reg.any() else None,
    }

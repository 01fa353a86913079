"""Block edge nodes: a distribution placed on a curve by arclength (ALGORITHMS.md 6.1).

Interior curves follow a chord-length cubic spline through the processed points; exterior
curves follow the ORIGINAL geometry (the Loop polyline between s0 and s1), not the p points.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy.interpolate import CubicSpline

from .. import constants
from ..errors import GridError
from .distribution import end_remap

if TYPE_CHECKING:
    from ..topology import Topology

__all__ = ["spline_nodes", "curve_nodes"]


def spline_nodes(points: np.ndarray, t: np.ndarray, *, length: float | None = None,
                 samples: int = constants.SPLINE_ARCLENGTH_SAMPLES) -> np.ndarray:
    """Nodes at normalised arclengths ``t`` on a chord-length cubic spline through ``points``.

    Parameters
    ----------
    points : ndarray, shape (p, 2)
        The polyline; the spline passes through every point (not-a-knot ends).
    t : ndarray, shape (m,)
        Increasing normalised arclength from 0 to 1.
    length : float, optional
        The length ``t`` was laid out for (the polyline's, as interval assignment measures
        curves). Given, the first and last intervals keep their lengths ``t[1] * length`` and
        ``(1 - t[-2]) * length`` on the spline, which is longer than its polyline where the
        curve bends (by 5 % on the annealed Williams slot curve, where the first cell then missed
        the wall spacing by as much): t is re-mapped by ``F(t) = t + c0 t (1 - t)^2 - c1 t^2
        (1 - t)`` (as the wall layer does), kept only if F is increasing.
    samples : int
        Samples per segment used to measure the spline's arclength.

    Returns
    -------
    ndarray, shape (m, 2)
        First and last nodes are ``points[0]`` and ``points[-1]`` exactly.

    Examples
    --------
    >>> q = spline_nodes(np.array([[0.0, 0], [1, 0], [2, 0]]), np.array([0.0, 0.25, 1.0]))
    >>> np.round(q, 12).tolist()
    [[0.0, 0.0], [0.5, 0.0], [2.0, 0.0]]
    """
    pts = np.asarray(points, dtype=np.float64)
    d = np.hypot(*np.diff(pts, axis=0).T)
    keep = np.concatenate([[True], d > 0])
    pts = pts[keep]
    if len(pts) < 2:
        raise GridError("a curve of zero length has no nodes")
    u = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    if len(pts) == 2:
        out = pts[0] + np.outer(t, pts[1] - pts[0])
    else:
        sp = CubicSpline(u, pts, axis=0, bc_type="not-a-knot" if len(pts) > 3 else "natural")
        uu = np.interp(np.linspace(0, len(u) - 1, (len(u) - 1) * samples + 1),
                       np.arange(len(u)), u)
        q = sp(uu)
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(q, axis=0).T))])
        if length is not None and len(t) > 3 and s[-1] > 0:
            t = _keep_end_intervals(np.asarray(t, dtype=np.float64), length / s[-1])
        s /= s[-1]
        out = sp(np.interp(t, s, uu))
    out = np.array(out, dtype=np.float64)
    out[0] = pts[0]
    out[-1] = pts[-1]
    return out


def _keep_end_intervals(t: np.ndarray, ratio: float) -> np.ndarray:
    """``t`` re-mapped so its first and last intervals are ``ratio`` times what they were
    (``t`` itself where the map would not increase)."""
    r = end_remap(t, ratio * t[1], ratio * (1.0 - t[-2]))
    return t if r is None or not np.all(np.diff(r[0]) > 0) else r[0]


def curve_nodes(topo: Topology, curve_id: int, t: np.ndarray) -> np.ndarray:
    """Nodes of a curve at normalised arclengths ``t``, from its vertex v0 to v1.

    Parameters
    ----------
    topo : Topology
    curve_id : int
    t : ndarray, shape (n + 1,)
        Distribution from 0 to 1 (see :mod:`mbtopo.grid.distribution`).

    Returns
    -------
    ndarray, shape (n + 1, 2)
        The end nodes are the topology's vertex coordinates exactly, so every curve meeting at a
        vertex shares the same node.

    Raises
    ------
    GridError
        An exterior curve's loop arc does not start at one of its vertices.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> topo = two_block_shape(p=5)
    >>> curve_nodes(topo, 0, np.linspace(0, 1, 3)).shape
    (3, 2)
    """
    v0, v1 = topo.curve_ends(curve_id)
    lp = topo.curve_loop(curve_id)
    if lp is None:
        pts = topo.points_of(curve_id)
        out = spline_nodes(pts, t, length=float(np.hypot(*np.diff(pts, axis=0).T).sum()))
    else:
        li, s0, s1 = lp
        loop = topo.domain.loops[li]
        length = loop.arc_length(s0, s1)
        start = loop.point_at(s0)
        scale = max(topo.domain.diagonal, 1e-300)
        d0 = float(np.hypot(*(start - topo.vertices[v0])))
        d1 = float(np.hypot(*(start - topo.vertices[v1])))
        if d0 <= d1:
            out = loop.point_at(float(loop.wrap(s0)) + np.asarray(t) * length)
        else:  # the arc runs from v1 to v0
            out = loop.point_at(float(loop.wrap(s0)) + (1.0 - np.asarray(t)) * length)
        if min(d0, d1) > constants.ON_LOOP_REL * scale * 10:
            raise GridError(f"curve {curve_id}: its loop arc on {loop.name!r} starts "
                            f"{min(d0, d1):.3g} away from both of its vertices {v0} and {v1}")
        out = np.array(out, dtype=np.float64)
    out[0] = topo.vertices[v0]
    out[-1] = topo.vertices[v1]
    return out

"""Named features of element loops, for topologies made by hand from the geometry.

Points are picked on a loop (nearest to a target, at an arclength fraction, facing a point,
the sharpest corners) and directions found from it (normals into the domain, bisectors), so a
hand-made layout is built from the geometry rather than from coordinates copied from the data.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..geometry.loop import Loop

__all__ = ["nearest", "into_fluid", "bridge", "arc_index", "side_normal", "turns", "sharpest", "facing", "unit",
           "bisect_cw"]


def _left(d: np.ndarray) -> np.ndarray:
    """Unit vector a quarter turn counter-clockwise from ``d`` (into the domain, for a loop direction)."""
    d = d / np.hypot(*d)
    return np.array([-d[1], d[0]])


def _forward(lp: Loop, i: int, j: int) -> np.ndarray:
    """Indices of the points of ``lp`` from ``i`` forward (in the loop direction) to ``j``, both included."""
    n = len(lp.points)
    return np.array([(i + k) % n for k in range((j - i) % n + 1)])


def nearest(lp: Loop, target: Any) -> np.ndarray:
    """The point of ``lp`` nearest to ``target`` (a loop point, so the vertex is on the loop).

    Examples
    --------
    >>> nearest(Loop("sq", [[0, 0], [1, 0], [1, 1], [0, 1]]), (0.9, 0.2)).tolist()
    [1.0, 0.0]
    """
    return lp.points[int(np.argmin(np.hypot(*(lp.points - np.asarray(target, dtype=float)).T)))].copy()


def into_fluid(lp: Loop, q: np.ndarray) -> np.ndarray:
    """Unit normal of ``lp`` at its point ``q``, pointing into the domain (left of the loop direction).

    Examples
    --------
    >>> sq = Loop("sq", [[0, 0], [1, 0], [1, 1], [0, 1]], kind="outer")
    >>> into_fluid(sq, np.array([1.0, 0.0])).round(3).tolist()
    [-0.707, 0.707]
    """
    pts = lp.points
    i = int(np.argmin(np.hypot(*(pts - q).T)))
    return _left(pts[(i + 1) % len(pts)] - pts[i - 1])


def bridge(a: np.ndarray, na: np.ndarray, b: np.ndarray, nb: np.ndarray, reach: float) -> np.ndarray:
    """Cubic Bezier from ``a`` to ``b`` leaving ``a`` along ``na`` and arriving at ``b`` along ``-nb``.

    Examples
    --------
    >>> c = bridge(np.zeros(2), np.array([0.0, 1.0]), np.array([1.0, 0.0]), np.array([0.0, 1.0]), 0.5)
    >>> c.shape, c[0].tolist(), c[-1].tolist()
    ((41, 2), [0.0, 0.0], [1.0, 0.0])
    """
    s = np.linspace(0.0, 1.0, 41)[:, None]
    c = (a, a + reach * na, b + reach * nb, b)
    return (1 - s) ** 3 * c[0] + 3 * (1 - s) ** 2 * s * c[1] + 3 * (1 - s) * s ** 2 * c[2] + s ** 3 * c[3]


def arc_index(lp: Loop, i: int, j: int, frac: float) -> int:
    """Index of the point of ``lp`` at fraction ``frac`` of the arclength from point ``i`` forward to ``j``.

    Examples
    --------
    >>> sq = Loop("sq", [[0, 0], [1, 0], [1, 1], [0, 1]], kind="outer")
    >>> arc_index(sq, 0, 2, 0.5), arc_index(sq, 3, 1, 0.5), arc_index(sq, 3, 1, 1.0)
    (1, 0, 1)
    """
    idx = _forward(lp, i, j)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(lp.points[idx], axis=0).T))])
    return int(idx[int(np.argmin(np.abs(s - frac * s[-1])))])


def side_normal(lp: Loop, i: int, before: bool, k: int = 3) -> np.ndarray:
    """Unit normal into the domain of the ``k`` loop segments arriving at (``before``) or leaving point ``i``.

    At a corner the two differ: this is how a line leaves one side of a trailing edge.

    Examples
    --------
    >>> sq = Loop("sq", [[0, 0], [1, 0], [1, 1], [0, 1]], kind="outer")
    >>> side_normal(sq, 1, True, k=1).tolist(), side_normal(sq, 1, False, k=1).tolist()
    ([-0.0, 1.0], [-1.0, 0.0])
    """
    n = len(lp.points)
    a, b = ((i - k) % n, i) if before else (i, (i + k) % n)
    return _left(lp.points[b] - lp.points[a])


def turns(lp: Loop) -> np.ndarray:
    """Turning angle (degrees, left positive) of the loop direction at each point of ``lp``.

    Examples
    --------
    >>> turns(Loop("sq", [[0, 0], [1, 0], [1, 1], [0, 1]], kind="outer")).tolist()
    [90.0, 90.0, 90.0, 90.0]
    """
    pts = lp.points
    d1, d2 = pts - np.roll(pts, 1, axis=0), np.roll(pts, -1, axis=0) - pts
    return np.degrees(np.arctan2(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0], (d1 * d2).sum(axis=1)))


def sharpest(lp: Loop, k: int, min_deg: float = 0.0) -> list[int]:
    """Indices of the ``k`` loop points with the largest turning angle (the corners), sharpest first.

    Only points where the loop turns by at least ``min_deg`` degrees count, so fewer than ``k``
    may come back.

    Examples
    --------
    >>> t = Loop("t", [[0, 0], [2, 0], [2, 0.2], [1, 1]], kind="outer")
    >>> sharpest(t, 2), sharpest(t, 4, min_deg=89.0)
    ([0, 1], [0, 1])
    """
    a = np.abs(turns(lp))
    return [int(i) for i in np.argsort(-a, kind="stable")[:k] if a[i] >= min_deg]


def facing(lp: Loop, i: int, j: int, q: np.ndarray, d: np.ndarray) -> int:
    """Index of the point of ``lp`` between ``i`` and ``j`` (forward) seen from ``q`` most nearly along ``d``.

    Examples
    --------
    >>> sq = Loop("sq", [[0, 0], [1, 0], [1, 1], [0, 1]], kind="outer")
    >>> facing(sq, 0, 3, np.array([0.5, 0.5]), np.array([1.0, 0.9]))
    2
    """
    idx = _forward(lp, i, j)
    r = lp.points[idx] - q
    return int(idx[np.argmax(r @ d / np.hypot(*r.T))])


def unit(v: np.ndarray) -> np.ndarray:
    """``v`` scaled to length 1.

    Examples
    --------
    >>> unit(np.array([3.0, 4.0])).tolist()
    [0.6, 0.8]
    """
    return v / np.hypot(*v)


def bisect_cw(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Unit direction halfway clockwise from direction ``u`` to direction ``v``.

    Examples
    --------
    >>> bisect_cw(np.array([0.0, 1.0]), np.array([1.0, 0.0])).round(3).tolist()
    [0.707, 0.707]
    >>> bisect_cw(np.array([1.0, 0.0]), np.array([0.0, 1.0])).round(3).tolist()
    [-0.707, -0.707]
    """
    a, b = np.arctan2(u[1], u[0]), np.arctan2(v[1], v[0])
    t = a - 0.5 * ((a - b) % (2.0 * np.pi))
    return np.array([np.cos(t), np.sin(t)])

"""Wake cuts: a line from every sharp trailing edge of an element downstream."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ... import constants
from ...geometry.domain import Domain
from .olayer import segment_distance

__all__ = ["Wake", "sharp_vertices", "cast_wakes"]


@dataclass(frozen=True)
class Wake:
    """A wake cut from ``start`` (a sharp vertex of element loop ``loop``) to ``end``.

    ``end_loop`` is the index of the loop the wake ends on (0, the far field) or -1 for a
    free end short of an obstacle.
    """

    loop: int
    vertex: int
    start: np.ndarray
    end: np.ndarray
    end_loop: int


def domain_angles(pts: np.ndarray) -> np.ndarray:
    """Angle (degrees) of the domain at each loop point; the domain lies left of the loop.

    Examples
    --------
    >>> domain_angles(np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)).tolist()
    [90.0, 90.0, 90.0, 90.0]
    """
    e_in = pts - np.roll(pts, 1, axis=0)
    e_out = np.roll(pts, -1, axis=0) - pts
    turn = np.arctan2(e_in[:, 0] * e_out[:, 1] - e_in[:, 1] * e_out[:, 0], (e_in * e_out).sum(axis=1))
    return np.degrees(np.pi - turn)


def sharp_vertices(domain: Domain, li: int) -> list[int]:
    """Loop points of element ``li`` where the domain angle is at least AUTOTOPO_SHARP_TE_DEG.

    Examples
    --------
    >>> from mbtopo.geometry import naca
    >>> d = Domain.with_farfield([naca("0012", n=40)], "box:5")
    >>> len(sharp_vertices(d, 1))
    1
    """
    pts = domain.loops[li].points
    ang = domain_angles(pts)
    return [int(i) for i in np.flatnonzero(ang >= constants.AUTOTOPO_SHARP_TE_DEG)]


def _ray_hits(o: np.ndarray, d: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    e = b - a
    den = d[0] * e[:, 1] - d[1] * e[:, 0]
    ao = a - o
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (ao[:, 0] * e[:, 1] - ao[:, 1] * e[:, 0]) / den
        u = (ao[:, 0] * d[1] - ao[:, 1] * d[0]) / den
    ok = (np.abs(den) > 0) & (u >= 0) & (u <= 1) & (t > 0)
    return np.where(ok, t, np.inf)


def cast_wakes(domain: Domain) -> list[Wake]:
    """One wake per sharp element vertex, along the bisector of its two sides.

    The wake runs to the far field, or stops half-way to the first element or earlier wake it
    would meet (a free end; the triangulation closes round it).

    Examples
    --------
    >>> from mbtopo.geometry import naca
    >>> d = Domain.with_farfield([naca("0012", n=40)], "box:5")
    >>> w = cast_wakes(d)
    >>> len(w), w[0].end_loop
    (1, 0)
    """
    wakes: list[Wake] = []
    for li in range(1, len(domain.loops)):
        pts = domain.loops[li].points
        n = len(pts)
        for i in sharp_vertices(domain, li):
            p0 = pts[i]
            u1 = p0 - pts[i - 1]
            u2 = p0 - pts[(i + 1) % n]
            d = u1 / np.hypot(*u1) + u2 / np.hypot(*u2)
            if np.hypot(*d) == 0:
                continue
            d = d / np.hypot(*d)
            best, where = np.inf, 0
            for lj, lp in enumerate(domain.loops):
                a = lp.points
                b = np.roll(a, -1, axis=0)
                t = _ray_hits(p0, d, a, b)
                if lj == li:
                    t[[i, (i - 1) % n]] = np.inf
                k = int(np.argmin(t))
                if t[k] < best:
                    best, where = float(t[k]), lj
            for w in wakes:
                t = _ray_hits(p0, d, w.start[None], w.end[None])
                if t[0] < best:
                    best, where = float(t[0]), -2
            if not np.isfinite(best):
                continue
            stop = _clearance_stop(domain, li, wakes, p0, d, best)
            if where == 0 and stop is None:
                wakes.append(Wake(li, i, p0.copy(), p0 + best * d, 0))
            else:
                t = 0.5 * best if where != 0 else np.inf
                if stop is not None:
                    t = min(t, stop)
                wakes.append(Wake(li, i, p0.copy(), p0 + t * d, -1))
    return wakes


def _clearance_stop(domain: Domain, li: int, wakes: list[Wake], p0: np.ndarray, d: np.ndarray,
                    best: float) -> float | None:
    """Where the wake from ``p0`` along ``d`` comes within half its starting clearance of an obstacle.

    The clearance is the distance to the other elements and the earlier wakes (not the far field,
    which a wake may reach, nor its own element, which it starts on). A wake running straight at
    an obstacle reaches half its clearance half-way there, where the ray rule ends it anyway; one
    that closes in on an obstacle at a grazing angle (the wake of a slat's cove corner running
    along the main element's lower surface) is ended where its clearance has halved instead of
    running on into a thin channel along that wall. ``None`` if the clearance never halves before
    ``best`` (the ray's first hit).
    """
    a = [lp.points for lj, lp in enumerate(domain.loops) if lj not in (0, li)] + [w.start[None] for w in wakes]
    b = [np.roll(lp.points, -1, axis=0) for lj, lp in enumerate(domain.loops) if lj not in (0, li)] + \
        [w.end[None] for w in wakes]
    if not a:
        return None
    sa, sb = np.vstack(a), np.vstack(b)
    c0 = float(segment_distance(p0[None], sa, sb)[0])
    if not c0 > 0:
        return None
    n = constants.AUTOTOPO_WAKE_SAMPLES
    t = np.union1d(np.linspace(0.0, best, n + 1)[1:], np.geomspace(1e-3 * min(c0, best), best, n))
    below = np.flatnonzero(segment_distance(p0 + t[:, None] * d, sa, sb) <= 0.5 * c0)
    if not len(below):
        return None
    lo, hi = (t[below[0] - 1] if below[0] else 0.0), t[below[0]]
    for _ in range(40):  # bisection to the crossing of half the starting clearance
        mid = 0.5 * (lo + hi)
        if segment_distance((p0 + mid * d)[None], sa, sb)[0] <= 0.5 * c0:
            hi = mid
        else:
            lo = mid
    return float(lo)

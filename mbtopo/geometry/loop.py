"""Loop: a named, closed polyline, the unit of all geometry in mbtopo.

Element loops (aerofoils, bodies) are stored clockwise and the outer loop counter-clockwise, so
that the flow domain always lies on the left of the loop direction. The points are the original,
full-resolution geometry; later stages sample it, they never replace it.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterable, Sequence
from typing import Literal

import numpy as np

from .. import constants
from ..errors import InvalidGeometryError

__all__ = ["Loop", "LoopKind"]

LoopKind = Literal["element", "outer"]


def _turning_angles(pts: np.ndarray) -> np.ndarray:
    """Signed turning angle at every vertex of a closed polyline (left turn positive)."""
    d_in = pts - np.roll(pts, 1, axis=0)
    d_out = np.roll(pts, -1, axis=0) - pts
    cross = d_in[:, 0] * d_out[:, 1] - d_in[:, 1] * d_out[:, 0]
    dot = np.einsum("ij,ij->i", d_in, d_out)
    return np.arctan2(cross, dot)


def _drop_collinear(pts: np.ndarray, feat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Remove exactly collinear vertices (never features), repeatedly, while 3 or more remain.

    Always the first straight vertex goes, then the angles are those of the shortened loop.
    Only the two neighbours of a removed vertex change angle, so they are re-tested (a heap
    of candidates, each re-checked when it comes out) instead of recomputing every angle.
    """
    n = len(pts)
    if n < 3:
        return pts, feat
    straight = (np.abs(_turning_angles(pts)) < constants.COLLINEAR_ANGLE) & ~feat
    if not straight.any():
        return pts, feat
    xy = pts.tolist()
    fixed = feat.tolist()
    prv = [(k - 1) % n for k in range(n)]
    nxt = [(k + 1) % n for k in range(n)]
    alive = [True] * n

    def is_straight(k: int) -> bool:  # the arithmetic of _turning_angles, on the live neighbours
        (ax, ay), (bx, by), (cx, cy) = xy[prv[k]], xy[k], xy[nxt[k]]
        ix, iy, ox, oy = bx - ax, by - ay, cx - bx, cy - by
        return not fixed[k] and abs(math.atan2(ix * oy - iy * ox, ix * ox + iy * oy)) < constants.COLLINEAR_ANGLE

    heap = np.flatnonzero(straight).tolist()  # sorted, so already a heap
    count = n
    while heap and count >= 3:
        k = heapq.heappop(heap)
        if not alive[k] or not is_straight(k):
            continue
        alive[k] = False
        count -= 1
        a, b = prv[k], nxt[k]
        nxt[a], prv[b] = b, a
        for m in (a, b):
            if count >= 3 and is_straight(m):
                heapq.heappush(heap, m)
    keep = np.array(alive)
    return pts[keep], feat[keep]


def _signed_area(pts: np.ndarray) -> float:
    # Relative to the centroid of the vertices: the shoelace sum cancels terms of size |x|^2, so
    # far from the origin it would lose digits (6e-11 relative on a slat moved to x = 13).
    c = pts.mean(axis=0)
    x, y = pts[:, 0] - c[0], pts[:, 1] - c[1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


class Loop:
    """A named, closed polyline with the original geometry kept.

    Parameters
    ----------
    name : str
        Name used in messages and output files (an element name such as ``"main"``).
    points : array_like, shape (n, 2)
        Vertices in order. A repeated closing point, repeated points and exactly collinear runs
        are removed. The orientation is set from ``kind``.
    kind : {"element", "outer"}
        ``"element"`` loops are stored clockwise, ``"outer"`` loops counter-clockwise.
    features : sequence of int, optional
        Indices (into ``points`` as given) of vertices to keep as features. Sharp corners
        (turning by more than :data:`mbtopo.constants.FEATURE_TURN_ANGLE`) are always features.
    source : str, optional
        Where the points came from (a file name), for messages.

    Raises
    ------
    InvalidGeometryError
        Fewer than 3 distinct points, non-finite coordinates or zero area.

    Examples
    --------
    >>> sq = Loop("sq", [[0, 0], [1, 0], [1, 1], [0, 1]], kind="outer")
    >>> sq.area, sq.is_clockwise, sq.length
    (1.0, False, 4.0)
    >>> float(sq.point_at(1.5)[1])
    0.5
    """

    __slots__ = ("_name", "_pts", "_kind", "_features", "_s", "_source")

    def __init__(self, name: str, points: Iterable[Sequence[float]] | np.ndarray, *,
                 kind: LoopKind = "element", features: Iterable[int] = (),
                 source: str | None = None) -> None:
        if kind not in ("element", "outer"):
            raise ValueError(f"Loop kind must be 'element' or 'outer', not {kind!r}")
        where = f"{source}: " if source else ""
        try:
            pts = np.array(points, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise InvalidGeometryError(f"{where}loop {name!r}: points are not numeric ({exc})") from exc
        if pts.ndim != 2 or pts.shape[1] != 2:
            raise InvalidGeometryError(f"{where}loop {name!r}: points must be an (n, 2) array, got shape {pts.shape}")
        bad = ~np.isfinite(pts).all(axis=1)
        if bad.any():
            raise InvalidGeometryError(
                f"{where}loop {name!r}: point {int(np.flatnonzero(bad)[0])} is not finite (NaN or inf)")
        feat = np.zeros(len(pts), dtype=bool)
        for f in features:
            if not 0 <= int(f) < len(pts):
                raise ValueError(f"loop {name!r}: feature index {f} out of range 0..{len(pts) - 1}")
            feat[int(f)] = True
        pts, feat = self._clean(pts, feat, name, where)
        area = _signed_area(pts)
        want_ccw = kind == "outer"
        if (area > 0) != want_ccw:
            pts = pts[::-1].copy()
            feat = feat[::-1].copy()
        # Sharp corners are features whatever the caller said.
        turn = _turning_angles(pts)
        feat |= np.abs(turn) > constants.FEATURE_TURN_ANGLE
        pts.setflags(write=False)
        self._name = str(name)
        self._pts = pts
        self._kind = kind
        self._features = np.flatnonzero(feat).astype(np.int64)
        self._features.setflags(write=False)
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(np.vstack([pts, pts[:1]]), axis=0).T))])
        s.setflags(write=False)
        self._s = s
        self._source = source

    @staticmethod
    def _clean(pts: np.ndarray, feat: np.ndarray, name: str, where: str) -> tuple[np.ndarray, np.ndarray]:
        if len(pts) < 3:
            raise InvalidGeometryError(f"{where}loop {name!r}: needs at least 3 points, got {len(pts)}")
        diag = float(np.hypot(*(pts.max(axis=0) - pts.min(axis=0))))
        if diag == 0.0:
            raise InvalidGeometryError(f"{where}loop {name!r}: all points coincide")
        tol = constants.DUPLICATE_POINT_REL * diag
        # Drop repeated points, including the repeated closing point.
        keep = np.ones(len(pts), dtype=bool)
        last = len(pts) - 1
        if not (np.hypot(*np.diff(pts, axis=0).T) > tol).all():  # else every point is kept
            last = 0
            for k in range(1, len(pts)):
                if np.hypot(*(pts[k] - pts[last])) <= tol:
                    keep[k] = False
                    feat[last] |= feat[k]
                else:
                    last = k
        if keep.sum() >= 2 and np.hypot(*(pts[last] - pts[0])) <= tol:
            keep[last] = False
            feat[0] |= feat[last]
        pts, feat = pts[keep], feat[keep]
        pts, feat = _drop_collinear(pts, feat)
        if len(pts) < 3:
            raise InvalidGeometryError(f"{where}loop {name!r}: fewer than 3 distinct, non-collinear points")
        if abs(_signed_area(pts)) <= (tol * diag):
            raise InvalidGeometryError(f"{where}loop {name!r}: zero area (all points on one line?)")
        return pts, feat

    # --- basic properties -------------------------------------------------------------------
    @property
    def name(self) -> str:
        """Name of the loop."""
        return self._name

    @property
    def kind(self) -> LoopKind:
        """``"element"`` (clockwise) or ``"outer"`` (counter-clockwise)."""
        return self._kind  # type: ignore[return-value]

    @property
    def source(self) -> str | None:
        """Where the loop came from (file name), if known."""
        return self._source

    @property
    def points(self) -> np.ndarray:
        """(n, 2) read-only vertex array, no repeated closing point."""
        return self._pts

    @property
    def features(self) -> np.ndarray:
        """Indices of feature vertices (sharp corners such as trailing edges)."""
        return self._features

    def __len__(self) -> int:
        return len(self._pts)

    @property
    def signed_area(self) -> float:
        """Signed area (positive counter-clockwise)."""
        return _signed_area(self._pts)

    @property
    def area(self) -> float:
        """Enclosed area."""
        return abs(self.signed_area)

    @property
    def is_clockwise(self) -> bool:
        """True for element loops."""
        return self.signed_area < 0

    @property
    def length(self) -> float:
        """Perimeter."""
        return float(self._s[-1])

    @property
    def arclength(self) -> np.ndarray:
        """(n + 1,) cumulative arclength at each vertex, ending with the perimeter."""
        return self._s

    @property
    def bbox(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax)."""
        lo, hi = self._pts.min(axis=0), self._pts.max(axis=0)
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

    @property
    def chord(self) -> float:
        """Largest distance between two vertices (the chord of an aerofoil)."""
        p = self._pts
        if len(p) > 4000:  # keep it cheap: the extreme points lie on the hull of the bbox extremes
            p = p[:: max(1, len(p) // 4000)]
        dx, dy = p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1]
        dx *= dx
        dy *= dy
        dx += dy
        return float(np.sqrt(dx.max()))

    def segments(self) -> np.ndarray:
        """(n, 2, 2) array of the loop's segments, each from vertex k to vertex k+1."""
        return np.stack([self._pts, np.roll(self._pts, -1, axis=0)], axis=1)

    def turning_angles(self) -> np.ndarray:
        """Signed turning angle at each vertex, radians, positive to the left.

        For an element loop (clockwise) a convex aerofoil surface turns right (negative) and a
        trailing edge is a turn close to -pi.
        """
        return _turning_angles(self._pts)

    # --- arclength parametrisation ---------------------------------------------------------
    def wrap(self, s: np.ndarray | float) -> np.ndarray:
        """Arclength reduced to [0, length)."""
        return np.mod(np.asarray(s, dtype=np.float64), self.length)

    def point_at(self, s: np.ndarray | float) -> np.ndarray:
        """Point(s) at arclength ``s`` from vertex 0 (wraps round the loop)."""
        s = self.wrap(s)
        k = np.clip(np.searchsorted(self._s, s, side="right") - 1, 0, len(self._pts) - 1)
        seg = self._s[k + 1] - self._s[k]
        t = (s - self._s[k]) / seg
        a = self._pts[k]
        b = self._pts[(k + 1) % len(self._pts)]
        return a + (b - a) * np.asarray(t)[..., None]

    def tangent_at(self, s: np.ndarray | float, side: int = +1) -> np.ndarray:
        """Unit tangent along the loop direction at ``s``.

        At a vertex the tangent of the segment after it (``side=+1``) or before it (``-1``).
        """
        s = self.wrap(s)
        n = len(self._pts)
        k = np.searchsorted(self._s, s, side="right" if side > 0 else "left") - 1
        k = np.mod(k, n)
        d = self._pts[(k + 1) % n] - self._pts[k]
        return d / np.hypot(d[..., 0], d[..., 1])[..., None]

    def project(self, xy: Sequence[float] | np.ndarray) -> tuple[float, float]:
        """Closest point on the loop to ``xy``: returns (arclength s, distance)."""
        q = np.asarray(xy, dtype=np.float64)
        a = self._pts
        b = np.roll(a, -1, axis=0)
        d = b - a
        L2 = np.einsum("ij,ij->i", d, d)
        t = np.clip(np.einsum("ij,ij->i", q - a, d) / L2, 0.0, 1.0)
        foot = a + d * t[:, None]
        dist = np.hypot(*(foot - q).T)
        k = int(np.argmin(dist))
        s = float(self._s[k] + t[k] * np.sqrt(L2[k]))
        return (s if s < self.length else 0.0), float(dist[k])

    def arc_length(self, s0: float, s1: float) -> float:
        """Length of the arc from ``s0`` forward (along the loop direction) to ``s1``.

        ``s1 == s0`` means the whole loop.
        """
        d = float(self.wrap(s1 - s0))
        return d if d > 0 else self.length

    def arc(self, s0: float, s1: float) -> np.ndarray:
        """Polyline from ``s0`` forward to ``s1``, with every original vertex in between.

        ``s1 == s0`` gives the whole loop, closed (first point repeated at the end).
        """
        L = self.arc_length(s0, s1)
        s0 = float(self.wrap(s0))
        inner = self._s[:-1]
        rel = np.mod(inner - s0, self.length)
        mask = (rel > 0) & (rel < L)
        order = np.argsort(rel[mask])
        mids = self._pts[mask][order]
        return np.vstack([self.point_at(s0), mids, self.point_at(s0 + L)])

    def sample(self, s0: float, s1: float, p: int) -> np.ndarray:
        """``p`` points equally spaced in arclength on the arc from ``s0`` forward to ``s1``."""
        if p < 2:
            raise ValueError("p must be at least 2")
        L = self.arc_length(s0, s1)
        return self.point_at(float(self.wrap(s0)) + np.linspace(0.0, L, p))

    # --- transformations -------------------------------------------------------------------
    def transformed(self, *, scale: float = 1.0, angle_deg: float = 0.0,
                    about: Sequence[float] = (0.0, 0.0), offset: Sequence[float] = (0.0, 0.0),
                    name: str | None = None) -> Loop:
        """Scale and rotate (counter-clockwise, degrees) about ``about``, then translate.

        Examples
        --------
        >>> sq = Loop("sq", [[0, 0], [1, 0], [1, 1], [0, 1]])
        >>> sq.transformed(scale=2, offset=(1, 0)).bbox
        (1.0, 0.0, 3.0, 2.0)
        """
        c, s = np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))
        R = np.array([[c, -s], [s, c]])
        o = np.asarray(about, dtype=np.float64)
        pts = (self._pts - o) @ R.T * float(scale) + o + np.asarray(offset, dtype=np.float64)
        return Loop(name or self._name, pts, kind=self.kind, features=self._features, source=self._source)

    def renamed(self, name: str) -> Loop:
        """The same loop under another name."""
        return Loop(name, self._pts, kind=self.kind, features=self._features, source=self._source)

    def __repr__(self) -> str:
        return f"Loop({self._name!r}, n={len(self._pts)}, kind={self._kind!r}, area={self.area:.6g})"

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, Loop) and self._name == other._name and self._kind == other._kind
                and np.array_equal(self._pts, other._pts))

    def __hash__(self) -> int:
        return hash((self._name, self._kind, len(self._pts)))

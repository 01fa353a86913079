"""Aerofoil landmarks of an element loop: trailing edge (sharp or blunt), leading edge, chord line."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import constants
from ..errors import InvalidGeometryError
from .loop import Loop

__all__ = ["TrailingEdge", "trailing_edge", "leading_edge", "chord_angle", "with_trailing_edge_features"]


@dataclass(frozen=True)
class TrailingEdge:
    """The trailing edge of an element loop.

    Attributes
    ----------
    vertices : tuple of int
        One vertex index (sharp trailing edge) or the two base corners, in loop order (blunt).
    point : numpy.ndarray
        The sharp vertex, or the midpoint of the blunt base.
    turn : float
        Total turning angle over the vertices, radians (close to -pi on a clockwise element).
    """

    vertices: tuple[int, ...]
    point: np.ndarray
    turn: float

    @property
    def blunt(self) -> bool:
        """True for a blunt (two-corner) trailing edge."""
        return len(self.vertices) == 2


def trailing_edge(loop: Loop) -> TrailingEdge:
    """Find the trailing edge: the sharpest corner, or the sharpest short base of two corners.

    Candidates are single feature vertices, and pairs of a feature vertex and a neighbour that
    turns the same way by at least :data:`mbtopo.constants.BLUNT_TE_CORNER_MIN_TURN`, joined by
    a segment no longer than :data:`mbtopo.constants.BLUNT_TE_MAX_REL` times the chord. The
    candidate that turns most (to the right, the loop being clockwise) wins if it turns by more
    than :data:`mbtopo.constants.TRAILING_EDGE_MIN_TURN`. (A sharp edge turns by 180 degrees minus its wedge angle; a blunt base's two corners
    together by 180 degrees plus the angle between the converging surfaces, so a pair wins over
    either of its corners.)

    Raises
    ------
    InvalidGeometryError
        No corner turns enough to be a trailing edge (a circle, a blob).

    Examples
    --------
    >>> from mbtopo.geometry import naca
    >>> te = trailing_edge(naca("0012", 40))
    >>> te.blunt, te.point.tolist(), round(float(np.degrees(te.turn)), 1)
    (False, [1.0, 0.0], -163.5)
    >>> te = trailing_edge(naca("0012", 40, sharp_te=False))
    >>> te.blunt, [round(float(v), 4) for v in te.point]
    (True, [1.0, 0.0])
    """
    if loop.kind != "element":
        raise InvalidGeometryError(f"loop {loop.name!r}: a trailing edge is only defined on an element loop")
    turn = loop.turning_angles()
    if loop.signed_area > 0:  # never for a Loop of kind element; kept for plain arrays' sake
        turn = -turn
    n = len(loop)
    feats = [int(f) for f in loop.features]
    pts = loop.points
    chord = loop.chord
    best: tuple[float, tuple[int, ...]] | None = None
    fset = set(feats)
    for f in feats:
        cand = [(-float(turn[f]), (f,))]
        for a, b in ((f, (f + 1) % n), ((f - 1) % n, f)):
            other = b if a == f else a
            short = np.hypot(*(pts[b] - pts[a])) <= constants.BLUNT_TE_MAX_REL * chord
            if short and -turn[other] >= constants.BLUNT_TE_CORNER_MIN_TURN:
                cand.append((-float(turn[a] + turn[b]), (a, b)))
        for score, verts in cand:
            if best is None or score > best[0]:
                best = (score, verts)
    if best is None or best[0] < constants.TRAILING_EDGE_MIN_TURN:
        got = f"{np.degrees(best[0]):.1f}" if best is not None else "no feature vertex"
        raise InvalidGeometryError(
            f"element {loop.name!r}: no trailing edge found (sharpest corner or short base turns {got} degrees, "
            f"needs {np.degrees(constants.TRAILING_EDGE_MIN_TURN):.0f})")
    verts = best[1]
    point = pts[list(verts)].mean(axis=0)
    return TrailingEdge(verts, point, -best[0])


def leading_edge(loop: Loop, te: TrailingEdge | None = None) -> np.ndarray:
    """The leading edge: the loop vertex farthest from the trailing-edge point.

    Examples
    --------
    >>> from mbtopo.geometry import naca
    >>> [round(float(v), 12) for v in leading_edge(naca("0012", 41))]
    [0.0, 0.0]
    """
    te = te or trailing_edge(loop)
    d = np.hypot(*(loop.points - te.point).T)
    return loop.points[int(np.argmax(d))].copy()


def chord_angle(loop: Loop) -> float:
    """Angle of the chord line from leading edge to trailing edge, degrees counter-clockwise from +x.

    A flap deflected trailing-edge-down by 30 degrees has chord angle -30.

    Examples
    --------
    >>> from mbtopo.geometry import naca
    >>> round(chord_angle(naca("0012", 41).transformed(angle_deg=-30)), 9)
    -30.0
    """
    te = trailing_edge(loop)
    le = leading_edge(loop, te)
    d = te.point - le
    return float(np.degrees(np.arctan2(d[1], d[0])))


def with_trailing_edge_features(loop: Loop) -> Loop:
    """The loop with its trailing-edge vertex (or both blunt-base corners) marked as features.

    A blunt base corner can turn by less than :data:`mbtopo.constants.FEATURE_TURN_ANGLE` when
    the base is skewed (the 30P-30N flap's lower corner turns 58 degrees); it is still a corner
    of the trailing edge and must stay a block vertex.

    Examples
    --------
    >>> from mbtopo.geometry import naca
    >>> with_trailing_edge_features(naca("0012", 40, sharp_te=False)).features.tolist()
    [0, 78]
    """
    te = trailing_edge(loop)
    if set(te.vertices) <= set(int(f) for f in loop.features):
        return loop
    feats = sorted(set(int(f) for f in loop.features) | set(te.vertices))
    return Loop(loop.name, loop.points, kind=loop.kind, features=feats, source=loop.source)

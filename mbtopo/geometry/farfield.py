"""Far-field boundaries: a box, a circle or a C shape, sized in chords of the elements.

A :class:`FarField` is a specification; :meth:`FarField.build` makes the outer loop for given
elements. Sizes are in *overall chords* ``c``: the largest distance between any two points of
all the elements together (the diameter of the configuration; for a single aerofoil its chord,
for a deployed high-lift system the deployed chord). The far field is centred on the centre
of the elements' common bounding box, ``(xc, yc)``, and ``R = chords * c``:

* ``box``: the square ``[xc - R, xc + R] x [yc - R, yc + R]``;
* ``circle``: the circle of radius ``R`` about the centre;
* ``c``: a half circle of radius ``R`` upstream (x < xc) joined to the rectangle
  ``[xc, xc + wake * c] x [yc - R, yc + R]`` downstream (``wake`` defaults to ``chords``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .. import constants
from ..errors import InvalidGeometryError
from .loop import Loop

__all__ = ["FarField", "box", "circle", "c_shape", "parse_farfield", "overall_chord"]

FarFieldKind = Literal["box", "circle", "c"]


def overall_chord(elements: Sequence[Loop]) -> float:
    """Largest distance between any two points of the elements (found on their convex hull).

    Examples
    --------
    >>> from mbtopo.geometry import naca
    >>> a = naca("0012", 30)
    >>> round(overall_chord([a, a.transformed(offset=(1.5, 0), name="b")]), 12)
    2.5
    """
    from scipy.spatial import ConvexHull, QhullError  # lazy: keeps `import mbtopo` light

    if not elements:
        raise InvalidGeometryError("a far field needs at least one element to size it")
    pts = np.concatenate([e.points for e in elements])
    try:
        hull = pts[ConvexHull(pts).vertices]  # counter-clockwise in 2-D
    except QhullError:  # all points on one line: the extreme points along it are the answer
        k = int(np.argmax(np.ptp(pts, axis=0)))
        return float(np.hypot(*(pts[np.argmax(pts[:, k])] - pts[np.argmin(pts[:, k])])))
    return _diameter(hull)


def _diameter(H: np.ndarray) -> float:
    """Diameter of a convex polygon (counter-clockwise vertices) by rotating calipers, O(h)."""
    h = len(H)
    if h <= 3:
        d = H[:, None, :] - H[None, :, :]
        return float(np.sqrt(np.max(np.einsum("ijk,ijk->ij", d, d))))

    P = H.tolist()

    def area2(a: list[float], b: list[float], c: list[float]) -> float:
        return abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))

    j = 1
    anti = np.empty(h, np.int64)  # the antipodal vertex of every edge
    for i in range(h):
        a, b = P[i], P[(i + 1) % h]
        # Advance to the vertex farthest from edge a-b (the antipodal vertex).
        while area2(a, b, P[(j + 1) % h]) > area2(a, b, P[j]):
            j = (j + 1) % h
        anti[i] = j
    ends = np.concatenate([np.arange(h), (np.arange(h) + 1) % h])
    d = H[np.concatenate([anti, anti])] - H[ends]
    return float(np.max(np.hypot(d[:, 0], d[:, 1])))


def _centre(elements: Sequence[Loop]) -> np.ndarray:
    pts = np.concatenate([e.points for e in elements])
    return 0.5 * (pts.min(axis=0) + pts.max(axis=0))


@dataclass(frozen=True)
class FarField:
    """A far-field specification; :meth:`build` makes the outer loop.

    Attributes
    ----------
    kind : {"box", "circle", "c"}
        Shape (see the module description).
    chords : float
        Half-size ``R`` in overall chords.
    n : int
        Points on a full circle (the C shape's half circle gets half of them).
    wake : float or None
        C shape only: downstream length in chords (default ``chords``).

    Examples
    --------
    >>> from mbtopo.geometry import naca
    >>> ff = box(chords=10).build([naca("0012", 30)])
    >>> ff.name, ff.kind, ff.bbox
    ('farfield', 'outer', (-9.5, -10.0, 10.5, 10.0))
    """

    kind: FarFieldKind
    chords: float = 20.0
    n: int = constants.FARFIELD_CIRCLE_POINTS
    wake: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in ("box", "circle", "c"):
            raise InvalidGeometryError(f"far-field kind must be 'box', 'circle' or 'c', not {self.kind!r}")
        if not (isinstance(self.chords, (int, float)) and math.isfinite(self.chords) and self.chords > 0):
            raise InvalidGeometryError(f"far-field size must be a positive number of chords, got {self.chords!r}")
        if int(self.n) < 8:
            raise InvalidGeometryError(f"far field {self.kind!r}: n must be at least 8 points, got {self.n}")
        if self.wake is not None and not (math.isfinite(self.wake) and self.wake > 0):
            raise InvalidGeometryError(f"far field 'c': wake must be a positive number of chords, got {self.wake!r}")

    def __str__(self) -> str:
        return f"{self.kind}:{self.chords:g}"

    def build(self, elements: Sequence[Loop], name: str = "farfield") -> Loop:
        """The outer loop (kind ``"outer"``) around ``elements``.

        Raises
        ------
        InvalidGeometryError
            No elements.

        Examples
        --------
        >>> from mbtopo.geometry import naca
        >>> ff = c_shape(10).build([naca("0012", 30)])
        >>> ff.kind, len(ff), ff.is_clockwise
        ('outer', 131, False)
        """
        c = overall_chord(elements)
        xc, yc = _centre(elements)
        R = self.chords * c
        if self.kind == "box":
            pts = np.array([[xc - R, yc - R], [xc + R, yc - R], [xc + R, yc + R], [xc - R, yc + R]])
        elif self.kind == "circle":
            t = np.linspace(0.0, 2.0 * np.pi, int(self.n), endpoint=False)
            pts = np.column_stack([xc + R * np.cos(t), yc + R * np.sin(t)])
        else:
            W = (self.chords if self.wake is None else self.wake) * c
            m = max(4, int(self.n) // 2)
            t = np.linspace(0.5 * np.pi, 1.5 * np.pi, m + 1)
            arc = np.column_stack([xc + R * np.cos(t), yc + R * np.sin(t)])
            arc[0] = (xc, yc + R)
            arc[-1] = (xc, yc - R)
            pts = np.vstack([arc, [[xc + W, yc - R], [xc + W, yc + R]]])
        return Loop(name, pts, kind="outer", source=f"far field {self}")


def box(chords: float = 20.0) -> FarField:
    """A square far field of half-side ``chords`` overall chords.

    Examples
    --------
    >>> box(20)
    FarField(kind='box', chords=20, n=256, wake=None)
    """
    return FarField("box", chords)


def circle(chords: float = 20.0, n: int = constants.FARFIELD_CIRCLE_POINTS) -> FarField:
    """A circular far field of radius ``chords`` overall chords, ``n`` points.

    Examples
    --------
    >>> from mbtopo.geometry import naca
    >>> len(circle(20, n=64).build([naca("0012", 30)]))
    64
    """
    return FarField("circle", chords, n)


def c_shape(chords: float = 20.0, wake: float | None = None, n: int = constants.FARFIELD_CIRCLE_POINTS) -> FarField:
    """A C-shaped far field: half circle of radius ``chords`` upstream, a wake box ``wake`` long.

    Examples
    --------
    >>> from mbtopo.geometry import naca
    >>> c_shape(10, wake=5).build([naca("0012", 30)]).bbox
    (-9.5, -10.0, 5.5, 10.0)
    """
    return FarField("c", chords, n, wake)


def parse_farfield(text: str) -> FarField:
    """Parse the CLI syntax ``box:20``, ``circle:20`` or ``c:20`` (kind, colon, size in chords).

    Raises
    ------
    InvalidGeometryError
        Anything else, saying what is accepted.

    Examples
    --------
    >>> parse_farfield("circle:15")
    FarField(kind='circle', chords=15.0, n=256, wake=None)
    >>> parse_farfield("square:20")
    Traceback (most recent call last):
    ...
    mbtopo.errors.InvalidGeometryError: far field 'square:20': unknown kind 'square'; use box:N, circle:N or c:N (N = size in chords, e.g. box:20)
    """
    usage = "use box:N, circle:N or c:N (N = size in chords, e.g. box:20)"
    s = str(text).strip()
    kind, sep, size = s.partition(":")
    kind = kind.strip().lower()
    if kind not in ("box", "circle", "c"):
        raise InvalidGeometryError(f"far field {text!r}: unknown kind {kind!r}; {usage}")
    if not sep:
        raise InvalidGeometryError(f"far field {text!r}: missing size; {usage}")
    try:
        chords = float(size)
    except ValueError:
        raise InvalidGeometryError(f"far field {text!r}: size {size.strip()!r} is not a number; {usage}") from None
    if not (math.isfinite(chords) and chords >= 1.0):
        raise InvalidGeometryError(
            f"far field {text!r}: size must be a finite number of chords >= 1 (the far field must "
            f"enclose the elements), got {size.strip()!r}")
    return FarField(kind, chords)  # type: ignore[arg-type]

"""Domain: the flow region, one outer loop and any number of element loops (holes)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import InvalidGeometryError
from .loop import Loop

__all__ = ["Domain"]


class Domain:
    """A multiply connected 2-D flow domain.

    Parameters
    ----------
    outer : Loop
        The far-field boundary (stored counter-clockwise).
    elements : sequence of Loop
        The bodies (stored clockwise), with distinct names.

    Examples
    --------
    >>> from mbtopo.geometry import Loop
    >>> box = Loop("farfield", [[-2, -2], [3, -2], [3, 2], [-2, 2]], kind="outer")
    >>> hole = Loop("body", [[0, 0], [1, 0], [1, 0.1], [0, 0.1]])
    >>> dom = Domain(box, [hole])
    >>> round(dom.area, 6)
    19.9
    """

    def __init__(self, outer: Loop, elements: Sequence[Loop] = ()) -> None:
        if outer.kind != "outer":
            outer = Loop(outer.name, outer.points, kind="outer", features=outer.features, source=outer.source)
        els = [e if e.kind == "element" else Loop(e.name, e.points, kind="element", features=e.features,
                                                   source=e.source) for e in elements]
        names = [outer.name] + [e.name for e in els]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise InvalidGeometryError(f"loop names must be unique; repeated: {', '.join(dup)}")
        self._outer = outer
        self._elements = tuple(els)

    @property
    def outer(self) -> Loop:
        """The far-field loop."""
        return self._outer

    @property
    def elements(self) -> tuple[Loop, ...]:
        """The element (body) loops."""
        return self._elements

    @property
    def loops(self) -> tuple[Loop, ...]:
        """All loops, the outer loop first."""
        return (self._outer, *self._elements)

    def loop(self, name: str) -> Loop:
        """The loop called ``name``."""
        for lp in self.loops:
            if lp.name == name:
                return lp
        raise KeyError(f"no loop named {name!r}; loops are {[lp.name for lp in self.loops]}")

    def loop_index(self, name: str) -> int:
        """Index of loop ``name`` in :attr:`loops`."""
        for k, lp in enumerate(self.loops):
            if lp.name == name:
                return k
        raise KeyError(f"no loop named {name!r}; loops are {[lp.name for lp in self.loops]}")

    @property
    def area(self) -> float:
        """Area of the flow region: outer area minus element areas."""
        return self._outer.area - sum(e.area for e in self._elements)

    @property
    def bbox(self) -> tuple[float, float, float, float]:
        """Bounding box of the outer loop."""
        return self._outer.bbox

    @property
    def diagonal(self) -> float:
        """Length of the bounding-box diagonal (the reference length of tolerances)."""
        x0, y0, x1, y1 = self.bbox
        return float(np.hypot(x1 - x0, y1 - y0))

    def __repr__(self) -> str:
        return f"Domain(outer={self._outer.name!r}, elements={[e.name for e in self._elements]})"

"""Domain: the flow region, one outer loop and any number of element loops (holes)."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InvalidGeometryError
from .loop import Loop

if TYPE_CHECKING:
    from .farfield import FarField

__all__ = ["Domain"]


class Domain:
    """A multiply connected 2-D flow domain.

    Parameters
    ----------
    outer : Loop
        The far-field boundary (stored counter-clockwise).
    elements : sequence of Loop
        The bodies (stored clockwise), with distinct names.

    Raises
    ------
    InvalidGeometryError
        Repeated loop names, or anything :meth:`validate` finds.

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
        self.validate()

    def validate(self) -> None:
        """Check the domain: no loop intersects itself, elements neither overlap nor touch, every
        element lies strictly inside the far field. Called by the constructor.

        Raises
        ------
        InvalidGeometryError
            Naming the loops, the segment and point indices and the coordinates where they meet.

        Examples
        --------
        >>> from mbtopo.geometry import Loop
        >>> box = Loop("farfield", [[-2, -2], [3, -2], [3, 2], [-2, 2]], kind="outer")
        >>> Domain(box, [Loop("body", [[0, 0], [4, 0], [4, 0.1], [0, 0.1]])])
        Traceback (most recent call last):
        ...
        mbtopo.errors.InvalidGeometryError: element 'body' crosses the far field 'farfield' at (3, 0.1): segment 0 (points 0-1) of 'body', segment 1 (points 1-2) of 'farfield'; make the far field larger
        """
        from .validate import validate_loops

        validate_loops(self._outer, self._elements)

    @classmethod
    def from_files(cls, paths: Sequence[str | os.PathLike[str]], farfield: FarField | str | None = None,
                   names: Sequence[str] | None = None) -> Domain:
        """Read each aerofoil file as an element and surround them with a far field.

        Parameters
        ----------
        paths : sequence of path-like
            Aerofoil files (see :func:`mbtopo.geometry.readers.read_airfoil`).
        farfield : FarField or str, optional
            A :class:`~mbtopo.geometry.farfield.FarField` or its CLI text (``"box:20"``);
            default ``box(chords=20)``.
        names : sequence of str, optional
            Element names; default the file stems.

        Examples
        --------
        >>> import tempfile, pathlib
        >>> from mbtopo.geometry import naca
        >>> d = pathlib.Path(tempfile.mkdtemp())
        >>> _ = (d / "wing.dat").write_text("\\n".join(f"{x} {y}" for x, y in naca("0012", 30).points))
        >>> Domain.from_files([d / "wing.dat"], farfield="circle:10")
        Domain(outer='farfield', elements=['wing'])
        """
        from .readers import read_airfoil

        paths = list(paths)
        if not paths:
            raise InvalidGeometryError("Domain.from_files: no files given")
        if names is not None and len(names) != len(paths):
            raise InvalidGeometryError(f"Domain.from_files: {len(names)} names for {len(paths)} files")
        elements = [read_airfoil(p, None if names is None else names[k]) for k, p in enumerate(paths)]
        return cls.with_farfield(elements, farfield)

    @classmethod
    def with_farfield(cls, elements: Sequence[Loop], farfield: FarField | str | None = None) -> Domain:
        """The elements inside a far field built for them (default ``box(chords=20)``).

        Examples
        --------
        >>> from mbtopo.geometry import naca
        >>> Domain.with_farfield([naca("0012", 30)], "box:5").bbox
        (-4.5, -5.0, 5.5, 5.0)
        """
        from .farfield import FarField, box, parse_farfield

        if farfield is None:
            ff = box(chords=20)
        elif isinstance(farfield, FarField):
            ff = farfield
        elif isinstance(farfield, str):
            ff = parse_farfield(farfield)
        else:
            raise InvalidGeometryError(f"farfield must be a FarField or text such as 'box:20', not {farfield!r}")
        names = [e.name for e in elements]
        if "farfield" in names:
            raise InvalidGeometryError("an element may not be called 'farfield' (the outer loop's name)")
        return cls(ff.build(elements), elements)

    @classmethod
    def from_mesh_section(cls, path: str | os.PathLike[str], plane_origin: Sequence[float],
                          plane_normal: Sequence[float], farfield: FarField | str | None = None,
                          names: Sequence[str] | None = None) -> Domain:
        """Slice a 3-D surface mesh (STL, OBJ, PLY) with a plane; each section polygon is an element.

        See :func:`mbtopo.geometry.section.mesh_section` for the in-plane coordinates.

        Examples
        --------
        >>> import tempfile, pathlib
        >>> from mbtopo.geometry import naca
        >>> from mbtopo.geometry.section import extrude
        >>> f = pathlib.Path(tempfile.mkdtemp()) / "wing.stl"
        >>> _ = extrude(naca("0012", 30), span=2.0).export(f)
        >>> Domain.from_mesh_section(f, (0, 0, 0.5), (0, 0, 1), farfield="box:10").elements[0].name
        'wing'
        """
        from .section import mesh_section

        return cls.with_farfield(mesh_section(path, plane_origin, plane_normal, names=names), farfield)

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

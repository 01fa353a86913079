"""SU2 native mesh (.su2): NDIME= 2, quadrilaterals, one marker per element wall and the far field."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .._atomic import atomic_open
from ..errors import ExportError
from ..grid.multiblock import MultiBlockGrid
from .common import boundary_edges, check_target

__all__ = ["write_su2", "read_su2"]

_QUAD, _LINE = 9, 3  # VTK cell type numbers, as SU2 uses them


def write_su2(grid: MultiBlockGrid, path: str | os.PathLike[str], *, overwrite: bool = False) -> Path:
    """Write an SU2 native mesh: quads (type 9) counter-clockwise, points by global node id.

    Markers: one per element loop (its solver-safe name) and one for the far field, each a
    list of boundary lines (type 3) oriented with the flow domain on the left. Coordinates
    are printed with 17 significant digits, so they read back bit for bit. Written atomically.

    Raises
    ------
    ExportError
        The file exists and ``overwrite`` is false, the folder cannot be written, or the
        patches do not cover the boundary.

    Examples
    --------
    >>> import tempfile
    >>> import mbtopo as mt
    >>> from mbtopo.topology.examples import two_block_shape
    >>> g = mt.grid.generate(two_block_shape(p=5), wall_spacing=None, max_cells=100)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     m = read_su2(write_su2(g, Path(d) / "g.su2"))
    >>> bool(np.array_equal(m["points"], g.nodes())), list(m["markers"])
    (True, ['walls'])
    """
    target = check_target(path, overwrite)
    be = boundary_edges(grid)
    cells = grid.cells()
    xy = grid.nodes()
    with atomic_open(target, "w", overwrite=overwrite) as fh:
        fh.write("% SU2 mesh written by mbtopo\nNDIME= 2\n")
        fh.write(f"NELEM= {len(cells)}\n")
        fh.write("".join(f"{_QUAD} {a} {b} {c} {d} {k}\n" for k, (a, b, c, d) in enumerate(cells.tolist())))
        fh.write(f"NPOIN= {len(xy)}\n")
        fh.write("".join(f"{x!r} {y!r} {k}\n" for k, (x, y) in enumerate(xy.tolist())))
        fh.write(f"NMARK= {len(be.names)}\n")
        for name, e in zip(be.names, be.edges):
            fh.write(f"MARKER_TAG= {name}\nMARKER_ELEMS= {len(e)}\n")
            fh.write("".join(f"{_LINE} {a} {b}\n" for a, b in e.tolist()))
    return target


def read_su2(path: str | os.PathLike[str]) -> dict:
    """Read a 2-D SU2 native mesh of quads and triangles.

    Returns
    -------
    dict
        ``points`` (n, 2), ``cells`` (list of node-id tuples), ``markers`` (name -> (m, 2)).

    Raises
    ------
    ExportError
        A missing file, or a malformed one (the message gives the line).
    """
    p = Path(path)
    try:
        lines = p.read_text().splitlines()
    except OSError as exc:
        raise ExportError(f"{p}: cannot read ({exc.strerror})") from exc
    rows = [(k + 1, ln.split("%")[0].strip()) for k, ln in enumerate(lines)]
    rows = [(k, ln) for k, ln in rows if ln]
    pos = 0

    def keyword(name: str) -> int:
        nonlocal pos
        if pos >= len(rows):
            raise ExportError(f"{p}: ended before {name}")
        k, ln = rows[pos]
        key, _, val = ln.partition("=")
        if key.strip() != name:
            raise ExportError(f"{p}:{k}: expected {name}=, got {ln!r}")
        pos += 1
        return k, val.strip()  # type: ignore[return-value]

    def take(n: int, what: str) -> list[tuple[int, list[str]]]:
        nonlocal pos
        if pos + n > len(rows):
            raise ExportError(f"{p}: file ends inside {what}")
        out = [(k, ln.split()) for k, ln in rows[pos:pos + n]]
        pos += n
        return out

    try:
        k, v = keyword("NDIME")
        if int(v) != 2:
            raise ExportError(f"{p}:{k}: only 2-D meshes are read, NDIME= {v}")
        k, v = keyword("NELEM")
        cells = []
        for k, t in take(int(v), "NELEM"):
            nn = {9: 4, 5: 3}.get(int(t[0]))
            if nn is None:
                raise ExportError(f"{p}:{k}: element type {t[0]} is not a quad (9) or triangle (5)")
            cells.append(tuple(int(x) for x in t[1:1 + nn]))
        k, v = keyword("NPOIN")
        npt = int(v.split()[0])
        pts = np.zeros((npt, 2))
        for j, (k, t) in enumerate(take(npt, "NPOIN")):
            idx = int(t[2]) if len(t) > 2 else j
            pts[idx] = float(t[0]), float(t[1])
        k, v = keyword("NMARK")
        markers = {}
        for _ in range(int(v)):
            _, name = keyword("MARKER_TAG")
            _, m = keyword("MARKER_ELEMS")
            markers[name] = np.array([[int(x) for x in t[1:3]] for _, t in take(int(m), name)],
                                     dtype=np.int64).reshape(-1, 2)
    except (ValueError, IndexError) as exc:
        raise ExportError(f"{p}:{rows[min(pos, len(rows) - 1)][0]}: malformed SU2 line ({exc})") from exc
    return {"points": pts, "cells": cells, "markers": markers}

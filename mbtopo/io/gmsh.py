"""Gmsh MSH 4.1 ASCII export, written by mbtopo itself (read back with the gmsh API in the tests)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .._atomic import atomic_open
from ..grid.multiblock import MultiBlockGrid
from .common import boundary_edges, check_target

__all__ = ["write_gmsh"]


def _box(xy: np.ndarray) -> str:
    lo, hi = xy.min(axis=0).tolist(), xy.max(axis=0).tolist()
    return f"{lo[0]!r} {lo[1]!r} 0 {hi[0]!r} {hi[1]!r} 0"


def write_gmsh(grid: MultiBlockGrid, path: str | os.PathLike[str], *, overwrite: bool = False) -> Path:
    """Write a Gmsh ``.msh`` (format 4.1, ASCII).

    Entities: one surface (tag 1, physical group ``fluid``, tag 1) holding every node and
    every quad (element type 3, counter-clockwise), and one curve per boundary patch (tags
    1.., physical groups of the patch names, tags 2..) holding its line elements (type 2
    nodes each, element type 1). Node tags are global node id + 1; element tags run over the
    lines first, then the quads. Written atomically.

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
    ...     txt = write_gmsh(g, Path(d) / "g.msh").read_text()
    >>> txt.splitlines()[1]
    '4.1 0 8'
    """
    target = check_target(path, overwrite)
    be = boundary_edges(grid)
    xy = grid.nodes()
    cells = grid.cells()
    nn, nq = len(xy), len(cells)
    nl = sum(len(e) for e in be.edges)
    with atomic_open(target, "w", overwrite=overwrite) as fh:
        fh.write("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n")
        fh.write(f"$PhysicalNames\n{len(be.names) + 1}\n2 1 \"fluid\"\n")
        fh.write("".join(f'1 {k + 2} "{n}"\n' for k, n in enumerate(be.names)))
        fh.write("$EndPhysicalNames\n$Entities\n")
        fh.write(f"0 {len(be.names)} 1 0\n")
        for k, e in enumerate(be.edges):
            fh.write(f"{k + 1} {_box(xy[e.ravel()])} 1 {k + 2} 0\n")
        bounding = " ".join(str(k + 1) for k in range(len(be.names)))
        fh.write(f"1 {_box(xy)} 1 1 {len(be.names)} {bounding}\n$EndEntities\n")
        fh.write(f"$Nodes\n1 {nn} 1 {nn}\n2 1 0 {nn}\n")
        fh.write("".join(f"{k + 1}\n" for k in range(nn)))
        fh.write("".join(f"{x!r} {y!r} 0\n" for x, y in xy.tolist()))
        fh.write("$EndNodes\n")
        fh.write(f"$Elements\n{len(be.names) + 1} {nl + nq} 1 {nl + nq}\n")
        tag = 1
        for k, e in enumerate(be.edges):
            fh.write(f"1 {k + 1} 1 {len(e)}\n")
            fh.write("".join(f"{tag + m} {a + 1} {b + 1}\n" for m, (a, b) in enumerate(e.tolist())))
            tag += len(e)
        fh.write(f"2 1 3 {nq}\n")
        fh.write("".join(f"{tag + m} {a + 1} {b + 1} {c + 1} {d + 1}\n"
                         for m, (a, b, c, d) in enumerate(cells.tolist())))
        fh.write("$EndElements\n")
    return target

"""VTK XML multiblock export for ParaView: a ``.vtm`` index and one ``.vts`` per block."""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .._atomic import atomic_write_text
from ..errors import ExportError
from ..grid.multiblock import MultiBlockGrid
from .common import atomic_folder, check_target, scaled_jacobian

__all__ = ["write_vtk", "read_vtk"]


def _array(name: str, vtype: str, values: np.ndarray, ncomp: int = 1) -> str:
    if vtype == "Float64":
        body = " ".join(repr(float(v)) for v in values.ravel())
    else:
        body = " ".join(str(int(v)) for v in values.ravel())
    return (f'<DataArray type="{vtype}" Name="{name}" NumberOfComponents="{ncomp}" format="ascii">'
            f"{body}</DataArray>")


def _vts(block: np.ndarray, k: int, sj: np.ndarray) -> str:
    ni, nj = block.shape[:2]
    ext = f"0 {ni - 1} 0 {nj - 1} 0 0"
    pts = np.zeros((nj, ni, 3))
    pts[..., :2] = block.transpose(1, 0, 2)  # VTK: i fastest
    cell_sj = sj.T
    return "\n".join([
        '<?xml version="1.0"?>',
        '<VTKFile type="StructuredGrid" version="1.0" byte_order="LittleEndian">',
        f'<StructuredGrid WholeExtent="{ext}">', f'<Piece Extent="{ext}">',
        '<CellData Scalars="scaled_jacobian">',
        _array("scaled_jacobian", "Float64", cell_sj),
        _array("block_id", "Int32", np.full(cell_sj.shape, k)),
        "</CellData>", "<Points>", _array("Points", "Float64", pts, 3), "</Points>",
        "</Piece>", "</StructuredGrid>", "</VTKFile>", ""])


def write_vtk(grid: MultiBlockGrid, path: str | os.PathLike[str], *, overwrite: bool = False) -> Path:
    """Write ``NAME.vtm`` and the folder ``NAME/`` with ``block<K>.vts`` per block (ASCII XML).

    Each ``.vts`` is a structured grid with ``i`` fastest, ``z = 0``, and two cell fields:
    ``block_id`` and ``scaled_jacobian`` (the least corner sine of each cell, from
    :func:`mbtopo.grid.quality.cell_metrics`). Coordinates are printed with 17 significant
    digits. The folder is written into a temporary sibling and renamed into place, then the
    ``.vtm`` index is written atomically, last: a reader that finds the index finds every block.

    Raises
    ------
    ExportError
        ``path`` does not end in ``.vtm``, the index or its folder exists and ``overwrite``
        is false, or the folder cannot be written.

    Examples
    --------
    >>> import tempfile
    >>> import mbtopo as mt
    >>> from mbtopo.topology.examples import two_block_shape
    >>> g = mt.grid.generate(two_block_shape(p=5), wall_spacing=None, max_cells=100)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     blocks = read_vtk(write_vtk(g, Path(d) / "g.vtm"))
    >>> len(blocks), bool(np.array_equal(blocks[1]["points"], g.blocks[1]))
    (2, True)
    """
    target = Path(path)
    if target.suffix != ".vtm":
        raise ExportError(f"{target}: a VTK multiblock file must end in .vtm")
    check_target(target, overwrite)
    folder = target.with_suffix("")
    sj = scaled_jacobian(grid)
    with atomic_folder(folder, overwrite=overwrite) as tmp:
        for k, b in enumerate(grid.blocks):
            (tmp / f"block{k}.vts").write_text(_vts(b, k, sj[k]))
    rows = [f'<DataSet index="{k}" name="block{k}" file="{folder.name}/block{k}.vts"/>'
            for k in range(grid.n_blocks)]
    atomic_write_text(target, "\n".join([
        '<?xml version="1.0"?>',
        '<VTKFile type="vtkMultiBlockDataSet" version="1.0" byte_order="LittleEndian">',
        "<vtkMultiBlockDataSet>", *rows, "</vtkMultiBlockDataSet>", "</VTKFile>", ""]),
        overwrite=overwrite)
    return target


def read_vtk(path: str | os.PathLike[str]) -> list[dict]:
    """Read a ``.vtm`` written by :func:`write_vtk` (ASCII XML structured blocks).

    Returns
    -------
    list of dict
        Per block: ``points`` (ni, nj, 2), ``cell_data`` (name -> (ni-1, nj-1) array).

    Raises
    ------
    ExportError
        A missing or malformed file (the message names it).
    """
    p = Path(path)
    try:
        root = ET.parse(p).getroot()
    except (OSError, ET.ParseError) as exc:
        raise ExportError(f"{p}: cannot read VTK multiblock file ({exc})") from exc
    out = []
    for ds in root.iter("DataSet"):
        f = p.parent / ds.attrib["file"]
        try:
            vts = ET.parse(f).getroot()
        except (OSError, ET.ParseError) as exc:
            raise ExportError(f"{f}: cannot read VTK structured grid ({exc})") from exc
        piece = vts.find("./StructuredGrid/Piece")
        if piece is None:
            raise ExportError(f"{f}: no StructuredGrid piece")
        e = [int(v) for v in re.split(r"\s+", piece.attrib["Extent"].strip())]
        ni, nj = e[1] - e[0] + 1, e[3] - e[2] + 1
        pts_el = piece.find("./Points/DataArray")
        if pts_el is None or pts_el.text is None:
            raise ExportError(f"{f}: no points")
        pts = np.array(pts_el.text.split(), dtype=np.float64).reshape(nj, ni, 3)
        cd = {}
        for arr in piece.findall("./CellData/DataArray"):
            vals = np.array((arr.text or "").split(), dtype=np.float64).reshape(nj - 1, ni - 1).T
            cd[arr.attrib["Name"]] = vals
        out.append({"points": pts[..., :2].transpose(1, 0, 2).copy(), "cell_data": cd})
    return out

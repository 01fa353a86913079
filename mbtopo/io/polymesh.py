"""OpenFOAM ``constant/polyMesh`` written directly from a MultiBlockGrid (one cell thick in z)."""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from ..constants import EXTRUDE_THICKNESS_REL
from ..errors import ExportError
from ..grid.multiblock import MultiBlockGrid
from .common import atomic_folder, boundary_edges, cell_edges
from .foamcase import foam_header, prepare_case, write_system_files

__all__ = ["write_polymesh", "polymesh_arrays", "read_polymesh"]


def polymesh_arrays(grid: MultiBlockGrid, thickness: float | None = None) -> dict:
    """Points, faces, owner, neighbour and patches of the extruded grid, in OpenFOAM order.

    Internal faces come first, sorted by owner then neighbour (upper-triangular order; the
    owner is the lower cell index and each face normal points from owner to neighbour), then
    the boundary faces patch by patch: walls and far field in the grid's patch order, then
    ``frontAndBack`` (the ``z = 0`` face of every cell, then the ``z = thickness`` faces).

    Returns
    -------
    dict
        ``points`` (2n, 3): the grid nodes at z = 0 (ids 0..n-1), then at z = thickness;
        ``faces`` (nf, 4) int64; ``owner`` (nf,); ``neighbour`` (n_internal,);
        ``patches``: list of (name, type, n faces, start face).

    Raises
    ------
    ExportError
        Patches that do not cover the boundary, or a non-positive thickness.

    Examples
    --------
    >>> b = np.stack(np.meshgrid([0.0, 1, 2], [0.0, 1], indexing="ij"), axis=-1)
    >>> from mbtopo.grid import Patch
    >>> g = MultiBlockGrid([b], [np.arange(6).reshape(3, 2)], [], [Patch("w", "wall", 0, s, s) for s in range(4)])
    >>> a = polymesh_arrays(g, 1.0)
    >>> a["faces"][0].tolist(), int(a["owner"][0]), a["neighbour"].tolist(), [p[:3] for p in a["patches"]]
    ([2, 3, 9, 8], 0, [1], [('w', 'wall', 6), ('frontAndBack', 'empty', 4)])
    """
    if thickness is None:
        xy = grid.nodes()
        thickness = EXTRUDE_THICKNESS_REL * float(np.ptp(xy, axis=0).max())
    if not (np.isfinite(thickness) and thickness > 0):
        raise ExportError(f"thickness must be a positive length, got {thickness!r}")
    n = grid.n_nodes
    xy = grid.nodes()
    pts = np.zeros((2 * n, 3))
    pts[:n, :2] = xy
    pts[n:, :2] = xy
    pts[n:, 2] = thickness
    edges, cells = cell_edges(grid)
    nc = len(cells)
    flat = edges.reshape(-1, 2)
    owner_cell = np.repeat(np.arange(nc), 4)
    key = np.sort(flat, axis=1)
    order = np.lexsort((owner_cell, key[:, 1], key[:, 0]))
    ks = key[order]
    same = np.all(ks[1:] == ks[:-1], axis=1)
    first = order[:-1][same]  # lower cell index first, by the lexsort tie-break
    second = order[1:][same]
    if np.any(np.all(ks[2:] == ks[:-2], axis=1)):
        raise ExportError("an edge is shared by more than two cells: the grid overlaps itself")
    own = owner_cell[first]
    nei = owner_cell[second]
    srt = np.lexsort((nei, own))
    own, nei, e_int = own[srt], nei[srt], flat[first[srt]]
    faces = [np.column_stack([e_int[:, 0], e_int[:, 1], e_int[:, 1] + n, e_int[:, 0] + n])]
    owners = [own]
    patches = []
    start = len(own)
    be = boundary_edges(grid)
    for name, kind, e, c in zip(be.names, be.kinds, be.edges, be.cells):
        s = np.lexsort((c,))  # patch faces in cell order, stably
        e, c = e[s], c[s]
        faces.append(np.column_stack([e[:, 0], e[:, 1], e[:, 1] + n, e[:, 0] + n]))
        owners.append(c)
        patches.append((name, "wall" if kind == "wall" else "patch", len(c), start))
        start += len(c)
    back = cells[:, ::-1]
    front = cells + n
    faces += [back, front]
    owners += [np.arange(nc), np.arange(nc)]
    patches.append(("frontAndBack", "empty", 2 * nc, start))
    return {"points": pts, "faces": np.concatenate(faces).astype(np.int64),
            "owner": np.concatenate(owners).astype(np.int64), "neighbour": nei.astype(np.int64),
            "patches": patches, "n_cells": nc}


def _label_list(obj: str, values: np.ndarray, note: str) -> str:
    body = "\n".join(map(str, values.tolist()))
    return foam_header("labelList", obj, "constant/polyMesh", note) + f"{len(values)}\n(\n{body}\n)\n"


def write_polymesh(grid: MultiBlockGrid, case_dir: str | os.PathLike[str], *,
                   thickness: float | None = None, overwrite: bool = False) -> Path:
    """Write the grid as ``case_dir/constant/polyMesh`` (one hex cell per quad, empty z faces).

    Files: ``points``, ``faces``, ``owner``, ``neighbour``, ``boundary``, in ASCII with 17
    significant digits (node coordinates survive bit for bit). Patches: one ``wall`` per
    element, the far field as ``patch``, and ``frontAndBack`` as ``empty``. The polyMesh
    folder is written into a temporary sibling and renamed into place, so a reader never
    sees a partial mesh; the ``system`` files checkMesh needs are added when missing.

    Parameters
    ----------
    grid : MultiBlockGrid
    case_dir : path
        The case folder (created if missing; its parent must exist).
    thickness : float, optional
        Extrusion depth (default ``EXTRUDE_THICKNESS_REL`` of the grid's extent).
    overwrite : bool
        Replace an existing ``constant/polyMesh``.

    Returns
    -------
    Path
        The ``polyMesh`` folder.

    Raises
    ------
    ExportError
        The polyMesh exists and ``overwrite`` is false; the folder cannot be written; or the
        grid's patches do not cover its boundary.

    Examples
    --------
    >>> import tempfile
    >>> import mbtopo as mt
    >>> from mbtopo.topology.examples import two_block_shape
    >>> g = mt.grid.generate(two_block_shape(p=5), wall_spacing=None, max_cells=100)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     pm = write_polymesh(g, Path(d) / "case")
    ...     sorted(p.name for p in pm.iterdir())
    ['boundary', 'faces', 'neighbour', 'owner', 'points']
    """
    arr = polymesh_arrays(grid, thickness)
    case = Path(case_dir)
    target = case / "constant" / "polyMesh"
    if target.exists() and not overwrite:
        raise ExportError(f"{target}: mesh exists; pass overwrite=True (or --force) to replace it")
    case = prepare_case(case)
    try:
        (case / "constant").mkdir(exist_ok=True)
    except OSError as exc:
        raise ExportError(f"{case}: cannot create constant/: {exc.strerror}") from exc
    pts, faces, own, nei = arr["points"], arr["faces"], arr["owner"], arr["neighbour"]
    note = (f"nPoints:{len(pts)}  nCells:{arr['n_cells']}  nFaces:{len(faces)}  "
            f"nInternalFaces:{len(nei)}")
    with atomic_folder(target, overwrite=overwrite) as tmp:
        body = "\n".join(f"({x!r} {y!r} {z!r})" for x, y, z in pts.tolist())
        (tmp / "points").write_text(foam_header("vectorField", "points", "constant/polyMesh")
                                    + f"{len(pts)}\n(\n{body}\n)\n")
        body = "\n".join(f"4({a} {b} {c} {d})" for a, b, c, d in faces.tolist())
        (tmp / "faces").write_text(foam_header("faceList", "faces", "constant/polyMesh")
                                   + f"{len(faces)}\n(\n{body}\n)\n")
        (tmp / "owner").write_text(_label_list("owner", own, note))
        (tmp / "neighbour").write_text(_label_list("neighbour", nei, note))
        lines = [foam_header("polyBoundaryMesh", "boundary", "constant/polyMesh"), f"{len(arr['patches'])}", "("]
        for name, typ, nf, start in arr["patches"]:
            group = f"\n        inGroups        List<word> 1({typ});" if typ in ("wall", "empty") else ""
            lines.append(f"    {name}\n    {{\n        type            {typ};{group}\n"
                         f"        nFaces          {nf};\n        startFace       {start};\n    }}")
        lines.append(")\n")
        (tmp / "boundary").write_text("\n".join(lines))
    write_system_files(case, overwrite=False)
    return target


def _foam_body(path: Path) -> str:
    try:
        text = path.read_text()
    except OSError as exc:
        raise ExportError(f"{path}: cannot read ({exc.strerror})") from exc
    text = re.sub(r"//[^\n]*", "", text)
    k = text.find("FoamFile")
    if k < 0:
        raise ExportError(f"{path}: not an OpenFOAM file (no FoamFile header)")
    return text[text.index("}", k) + 1:]


def read_polymesh(case_dir: str | os.PathLike[str]) -> dict:
    """Read an ASCII polyMesh (as :func:`write_polymesh` or blockMesh write it).

    Returns
    -------
    dict
        ``points`` (np, 3), ``faces`` (list of int lists), ``owner``, ``neighbour`` and
        ``patches`` (list of (name, type, nFaces, startFace)).

    Raises
    ------
    ExportError
        A missing or unreadable file.

    Examples
    --------
    >>> import tempfile
    >>> b = np.stack(np.meshgrid([0.0, 1], [0.0, 1], indexing="ij"), axis=-1)
    >>> from mbtopo.grid import Patch
    >>> g = MultiBlockGrid([b], [np.arange(4).reshape(2, 2)], [], [Patch("w", "wall", 0, s, s) for s in range(4)])
    >>> with tempfile.TemporaryDirectory() as d:
    ...     m = read_polymesh(write_polymesh(g, Path(d) / "c", thickness=1.0).parent.parent)
    >>> m["points"].shape, len(m["faces"]), m["patches"][0]
    ((8, 3), 6, ('w', 'wall', 4, 0))
    """
    pm = Path(case_dir) / "constant" / "polyMesh"

    def lst(name: str) -> str:
        b = _foam_body(pm / name)
        return b[b.index("(") + 1:b.rindex(")")]

    pts = np.array([[float(v) for v in t.split()] for t in re.findall(r"\(([^()]*)\)", lst("points"))])
    faces = [[int(v) for v in t.split()] for t in re.findall(r"\d+\s*\(([^()]*)\)", lst("faces"))]
    own = np.array(lst("owner").split(), dtype=np.int64)
    nei = np.array(lst("neighbour").split(), dtype=np.int64)
    patches = []
    for m in re.finditer(r"(\w+)\s*\{([^{}]*)\}", _foam_body(pm / "boundary")):
        d = dict(re.findall(r"(\w+)\s+([^;]+);", m.group(2)))
        patches.append((m.group(1), d.get("type", ""), int(d.get("nFaces", 0)), int(d.get("startFace", 0))))
    return {"points": pts.reshape(-1, 3), "faces": faces, "owner": own, "neighbour": nei, "patches": patches}

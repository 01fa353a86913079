"""CGNS (HDF5) export: one structured zone per block, 1-to-1 connectivity, wall/far-field BCs.

Written through pyCGNS (``CGNS.MAP``), which stores the SIDS tree in HDF5 as the CGNS
library does; ``cgnscheck`` validates the result in the tests.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..constants import EXTRUDE_THICKNESS_REL
from ..errors import ExportError
from ..grid.multiblock import MultiBlockGrid
from .common import check_target, patch_names

__all__ = ["write_cgns", "read_cgns", "side_indices", "one_to_one", "CGNS_VERSION"]

#: CGNSLibraryVersion written in the file. 3.4 is what Debian's libcgns (and cgnscheck) reads;
#: the file uses nothing newer, and readers of later versions read 3.4 files.
CGNS_VERSION = 3.4


def _cgns():  # type: ignore[no-untyped-def]
    try:
        import CGNS.MAP as cmap
        import CGNS.PAT.cgnslib as cl
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ExportError("CGNS export needs pyCGNS: pip install pycgns") from exc
    return cmap, cl


def side_indices(ni: int, nj: int, side: int) -> np.ndarray:
    """1-based ``(i, j)`` of the nodes of block side ``side``, in side order (see ``side_slice``).

    Examples
    --------
    >>> side_indices(3, 2, 2).tolist()
    [[3, 2], [2, 2], [1, 2]]
    """
    i = np.arange(1, ni + 1)
    j = np.arange(1, nj + 1)
    if side == 0:
        return np.column_stack([i, np.ones_like(i)])
    if side == 1:
        return np.column_stack([np.full_like(j, ni), j])
    if side == 2:
        return np.column_stack([i[::-1], np.full_like(i, nj)])
    if side == 3:
        return np.column_stack([np.ones_like(j), j[::-1]])
    raise ExportError(f"block side must be 0..3, got {side}")


# outward normal of each side in index space: (dimension, sign)
_OUT = {0: (1, -1), 1: (0, +1), 2: (1, +1), 3: (0, -1)}


def one_to_one(shape_a: tuple[int, int], side_a: int, shape_b: tuple[int, int], side_b: int,
               reversed_: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """PointRange, PointRangeDonor and Transform of a side-to-side interface (2-D indices).

    The range on zone a is written begin <= end; the donor range lists the donor indices of
    those same two nodes; the transform maps a's index directions to b's, with a's outward
    normal mapped to b's inward normal.

    Examples
    --------
    >>> r, d, t = one_to_one((3, 2), 1, (2, 2), 3, True)
    >>> r.tolist(), d.tolist(), t.tolist()
    ([[3, 3], [1, 2]], [[1, 1], [1, 2]], [1, 2])
    """
    ia = side_indices(*shape_a, side_a)
    ib = side_indices(*shape_b, side_b)
    if len(ia) != len(ib):
        raise ExportError(f"interface sides have {len(ia)} and {len(ib)} nodes")
    if reversed_:
        ib = ib[::-1]
    lo = ia.min(axis=0)
    hi = ia.max(axis=0)
    kb = int(np.flatnonzero((ia == lo).all(axis=1))[0])
    ke = int(np.flatnonzero((ia == hi).all(axis=1))[0])
    rng = np.column_stack([lo, hi])
    don = np.column_stack([ib[kb], ib[ke]])
    na, sa = _OUT[side_a]
    nb, sb = _OUT[side_b]
    along_a, along_b = 1 - na, 1 - nb
    t = np.zeros(2, dtype=np.int32)
    t[na] = (sa * (-sb)) * (nb + 1)  # a's outward = b's inward, which is -(b's outward)
    step = int(np.sign(ib[ke][along_b] - ib[kb][along_b])) or 1
    t[along_a] = step * (along_b + 1)
    return rng.astype(np.int32), don.astype(np.int32), t


def write_cgns(grid: MultiBlockGrid, path: str | os.PathLike[str], *, three_d: bool = False,
               thickness: float | None = None, overwrite: bool = False) -> Path:
    """Write a CGNS/HDF5 file: one structured zone per block.

    ``Base`` has CellDimension 2 and PhysicalDimension 2 (or 3 and 3 with ``three_d``: the
    grid extruded one cell to ``z = thickness``). Each zone ``blockK`` holds
    ``GridCoordinates`` (CoordinateX/Y[/Z], index ``(i, j[, k])`` as in the grid, i fastest),
    a ``ZoneGridConnectivity`` with one ``GridConnectivity1to1`` per interface side (both
    directions are written, as SIDS asks), and a ``ZoneBC`` with ``BCWall`` per element side
    and ``BCFarfield`` per far-field side, each tagged with a family named after its loop
    (a ``Family_t`` per loop under the base). In 3-D the two z faces are ``BCSymmetryPlane``.
    The file is written to a temporary name and renamed into place.

    Raises
    ------
    ExportError
        The file exists and ``overwrite`` is false, the folder cannot be written, or pyCGNS
        is missing.

    Examples
    --------
    >>> import tempfile
    >>> import mbtopo as mt
    >>> from mbtopo.topology.examples import two_block_shape
    >>> g = mt.grid.generate(two_block_shape(p=5), wall_spacing=None, max_cells=100)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     h = read_cgns(write_cgns(g, Path(d) / "g.cgns"))
    >>> len(h["zones"]), bool(np.array_equal(h["zones"][0], g.blocks[0]))
    (2, True)
    """
    cmap, cl = _cgns()
    target = check_target(path, overwrite)
    dim = 3 if three_d else 2
    if three_d:
        if thickness is None:
            thickness = EXTRUDE_THICKNESS_REL * float(np.ptp(grid.nodes(), axis=0).max())
        if not (np.isfinite(thickness) and thickness > 0):
            raise ExportError(f"thickness must be a positive length, got {thickness!r}")
    tree = cl.newCGNSTree(version=CGNS_VERSION)
    base = cl.newCGNSBase(tree, "Base", dim, dim)
    import CGNS.PAT.cgnsutils as cu

    # lengths are in the input's own unit (cgnslib.newDataClass fails on numpy 2: built here)
    cu.newNode("DataClass", cu.setStringAsArray("NormalizedByUnknownDimensional"), [], "DataClass_t", base)
    names = patch_names(grid)
    name_of: dict[str, str] = {}
    kind_of: dict[str, str] = {}
    for p in grid.patches:
        if p.name not in name_of:
            name_of[p.name] = names[len(name_of)]
            kind_of[name_of[p.name]] = p.kind
    for fam in names:
        f = cl.newFamily(base, fam)
        cl.newFamilyBC(f, "BCWall" if kind_of[fam] == "wall" else "BCFarfield")
    if three_d:
        cl.newFamilyBC(cl.newFamily(base, "frontAndBack"), "BCSymmetryPlane")
    zones = []
    for k, b in enumerate(grid.blocks):
        ni, nj = b.shape[:2]
        if three_d:
            size = np.array([[ni, ni - 1, 0], [nj, nj - 1, 0], [2, 1, 0]], dtype=np.int32, order="F")
        else:
            size = np.array([[ni, ni - 1, 0], [nj, nj - 1, 0]], dtype=np.int32, order="F")
        z = cl.newZone(base, f"block{k}", size, "Structured")
        gc = cl.newGridCoordinates(z, "GridCoordinates")
        x, y = b[..., 0], b[..., 1]
        if three_d:
            x = np.repeat(x[..., None], 2, axis=2)
            y = np.repeat(y[..., None], 2, axis=2)
            zz = np.zeros_like(x)
            zz[..., 1] = thickness
            cl.newDataArray(gc, "CoordinateX", np.asfortranarray(x))
            cl.newDataArray(gc, "CoordinateY", np.asfortranarray(y))
            cl.newDataArray(gc, "CoordinateZ", np.asfortranarray(zz))
        else:
            cl.newDataArray(gc, "CoordinateX", np.asfortranarray(x))
            cl.newDataArray(gc, "CoordinateY", np.asfortranarray(y))
        for arr in gc[2]:  # coordinates are lengths: exponents (mass, length, time, temperature, angle)
            cu.newNode("DimensionalExponents", np.array([0.0, 1.0, 0.0, 0.0, 0.0]), [],
                       "DimensionalExponents_t", arr)
        zones.append(z)
    conn: list = [None] * grid.n_blocks
    for f in grid.interfaces:
        for a, sa, b, sb in ((f.block_a, f.side_a, f.block_b, f.side_b),
                             (f.block_b, f.side_b, f.block_a, f.side_a)):
            rng, don, t = one_to_one(grid.blocks[a].shape[:2], sa, grid.blocks[b].shape[:2], sb, f.reversed)
            if three_d:
                rng = np.vstack([rng, [[1, 2]]]).astype(np.int32)
                don = np.vstack([don, [[1, 2]]]).astype(np.int32)
                t = np.append(t, 3).astype(np.int32)
            if conn[a] is None:
                conn[a] = cl.newZoneGridConnectivity(zones[a])
            cl.newGridConnectivity1to1(conn[a], f"c{f.curve}_s{sa}_to_block{b}", f"block{b}",
                                       np.asfortranarray(rng), np.asfortranarray(don), t)
    bcs: list = [None] * grid.n_blocks
    ranges = {0: lambda ni, nj: [[1, ni], [1, 1]], 1: lambda ni, nj: [[ni, ni], [1, nj]],
              2: lambda ni, nj: [[1, ni], [nj, nj]], 3: lambda ni, nj: [[1, 1], [1, nj]]}
    for p in grid.patches:
        ni, nj = grid.blocks[p.block].shape[:2]
        r = ranges[p.side](ni, nj)
        if three_d:
            r = r + [[1, 2]]
        if bcs[p.block] is None:
            bcs[p.block] = cl.newZoneBC(zones[p.block])
        fam = name_of[p.name]
        bc = cl.newBC(bcs[p.block], f"{fam}_c{p.curve}_s{p.side}", np.array(r, dtype=np.int32, order="F"),
                      btype="BCWall" if p.kind == "wall" else "BCFarfield", family=fam)
        del bc
    if three_d:
        for k, b in enumerate(grid.blocks):
            ni, nj = b.shape[:2]
            if bcs[k] is None:
                bcs[k] = cl.newZoneBC(zones[k])
            for kk, nm in ((1, "back"), (2, "front")):
                cl.newBC(bcs[k], nm, np.array([[1, ni], [1, nj], [kk, kk]], dtype=np.int32, order="F"),
                         btype="BCSymmetryPlane", family="frontAndBack")
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    try:
        cmap.save(str(tmp), tree)
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except (OSError, cmap.error) as exc:
        raise ExportError(f"{target}: cannot write CGNS file ({exc})") from exc
    finally:
        if tmp.exists():
            tmp.unlink()
    return target


def read_cgns(path: str | os.PathLike[str]) -> dict:
    """Read the zones and BCs of a structured CGNS file (as :func:`write_cgns` writes).

    Returns
    -------
    dict
        ``cell_dim``; ``zones``: per zone an (ni, nj, 2) array (the ``k = 1`` plane in 3-D);
        ``z``: per zone the z coordinates or None; ``bcs``: (zone index, name, type, range);
        ``connectivity``: (zone index, donor name, PointRange, PointRangeDonor, Transform).

    Raises
    ------
    ExportError
        The file cannot be read or has no structured zones.
    """
    cmap, _ = _cgns()
    import CGNS.PAT.cgnsutils as cu

    p = Path(path)
    if not p.is_file():
        raise ExportError(f"{p}: no such CGNS file")
    try:
        tree, _, _ = cmap.load(str(p))
    except Exception as exc:  # pyCGNS raises its own error types
        raise ExportError(f"{p}: cannot read CGNS file ({exc})") from exc
    bases = [n for n in tree[2] if n[3] == "CGNSBase_t"]
    if not bases:
        raise ExportError(f"{p}: no CGNSBase_t")
    base = bases[0]
    out: dict = {"cell_dim": int(base[1][0]), "zones": [], "z": [], "bcs": [], "connectivity": [],
                 "zone_names": []}
    for zi, z in enumerate(n for n in base[2] if n[3] == "Zone_t"):
        gc = next(n for n in z[2] if n[3] == "GridCoordinates_t")
        arr = {n[0]: np.asarray(n[1]) for n in gc[2] if n[3] == "DataArray_t"}
        x, y = arr["CoordinateX"], arr["CoordinateY"]
        zz = arr.get("CoordinateZ")
        if x.ndim == 3:
            x, y = x[..., 0], y[..., 0]
        out["zones"].append(np.stack([x, y], axis=-1).astype(np.float64))
        out["z"].append(zz)
        out["zone_names"].append(z[0])
        for c in z[2]:
            if c[3] == "ZoneBC_t":
                for bc in c[2]:
                    pr = next(n for n in bc[2] if n[0] == "PointRange")
                    out["bcs"].append((zi, bc[0], cu.getValueAsString(bc), np.asarray(pr[1])))
            if c[3] == "ZoneGridConnectivity_t":
                for g in c[2]:
                    kids = {n[0]: np.asarray(n[1]) for n in g[2]}
                    out["connectivity"].append((zi, cu.getValueAsString(g), kids["PointRange"],
                                                kids["PointRangeDonor"], kids["Transform"]))
    if not out["zones"]:
        raise ExportError(f"{p}: no zones")
    return out

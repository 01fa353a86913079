"""Plot3D multi-block whole grids (.xyz, formatted or Fortran-unformatted) and a .nmf map file."""

from __future__ import annotations

import os
import struct
from pathlib import Path

import numpy as np

from .._atomic import atomic_write_bytes, atomic_write_text
from ..constants import EXTRUDE_THICKNESS_REL
from ..errors import ExportError
from ..grid.multiblock import MultiBlockGrid
from .common import check_target, patch_names

__all__ = ["write_plot3d", "read_plot3d", "read_nmf", "SIDE_FACE"]

#: Block side -> NMF face number (1 i-min, 2 i-max, 3 j-min, 4 j-max, 5 k-min, 6 k-max).
SIDE_FACE = {0: 3, 1: 2, 2: 4, 3: 1}


def _record(data: bytes) -> bytes:
    n = struct.pack("<i", len(data))
    return n + data + n


def _face_ranges(ni: int, nj: int, nk: int, side: int, along: tuple[int, int] | None = None) -> list[int]:
    """S1 E1 S2 E2 of a side face in NMF's in-face direction order; ``along`` overrides the run."""
    run = along or ((1, ni) if side in (0, 2) else (1, nj))
    k = (1, nk)
    if side in (1, 3):  # i faces: (j, k)
        return [*run, *k]
    return [*k, *run]  # j faces: (k, i)


def _nmf(grid: MultiBlockGrid, nk: int) -> str:
    lines = ["# mbtopo neutral map file (see docs/export.md)", "# Block#  IDIM  JDIM  KDIM",
             str(grid.n_blocks)]
    for k, b in enumerate(grid.blocks):
        lines.append(f"{k + 1} {b.shape[0]} {b.shape[1]} {nk}")
    lines.append("# Type  B1 F1 S1 E1 S2 E2  B2 F2 S1 E1 S2 E2 Swap | Type B F S1 E1 S2 E2 Name")
    names = patch_names(grid)
    name_of: dict[str, str] = {}
    for p in grid.patches:
        if p.name not in name_of:
            name_of[p.name] = names[len(name_of)]
        ni, nj = grid.blocks[p.block].shape[:2]
        r = " ".join(map(str, _face_ranges(ni, nj, nk, p.side)))
        typ = "'WALL'" if p.kind == "wall" else "'FARFIELD'"
        lines.append(f"{typ} {p.block + 1} {SIDE_FACE[p.side]} {r} {name_of[p.name]}")
    for f in grid.interfaces:
        na, ma = grid.blocks[f.block_a].shape[:2]
        nb, mb = grid.blocks[f.block_b].shape[:2]
        ra = _face_ranges(na, ma, nk, f.side_a)
        # node order of side a ascending in its own index; which donor nodes are those?
        len_b = nb if f.side_b in (0, 2) else mb
        asc_a = f.side_a in (0, 1)  # side order runs with the index on sides 0, 1
        asc_b = f.side_b in (0, 1)
        same = (asc_a == asc_b) != f.reversed
        run_b = (1, len_b) if same else (len_b, 1)
        rb = _face_ranges(nb, mb, nk, f.side_b, run_b)
        swap = (f.side_a in (1, 3)) != (f.side_b in (1, 3))
        lines.append(f"'ONE_TO_ONE' {f.block_a + 1} {SIDE_FACE[f.side_a]} {' '.join(map(str, ra))} "
                     f"{f.block_b + 1} {SIDE_FACE[f.side_b]} {' '.join(map(str, rb))} "
                     f"{'TRUE' if swap else 'FALSE'}")
    return "\n".join(lines) + "\n"


def write_plot3d(grid: MultiBlockGrid, path: str | os.PathLike[str], *, binary: bool = False,
                 three_d: bool = False, thickness: float | None = None,
                 overwrite: bool = False) -> tuple[Path, Path]:
    """Write a multi-block whole Plot3D grid ``NAME.xyz`` and its map file ``NAME.nmf``.

    Layout: the block count, then ``ni nj`` (or ``ni nj nk`` with ``three_d``, ``nk = 2``:
    the grid extruded to ``z = thickness``) of every block, then per block all x, then all y
    (then all z), ``i`` fastest. ``binary=False`` writes it formatted (ASCII, 17 significant
    digits); ``binary=True`` as Fortran unformatted sequential records (little-endian int32
    record lengths, int32 sizes, float64 coordinates; one record for the count, one for all
    sizes, one per block). The ``.nmf`` file (docs/export.md) lists each boundary side
    (``'WALL'`` / ``'FARFIELD'`` with its loop name) and each 1-to-1 interface. Both files are
    written atomically, the grid first and the map file last.

    Returns
    -------
    (Path, Path)
        The ``.xyz`` and ``.nmf`` files.

    Raises
    ------
    ExportError
        Either file exists and ``overwrite`` is false, or the folder cannot be written.

    Examples
    --------
    >>> import tempfile
    >>> import mbtopo as mt
    >>> from mbtopo.topology.examples import two_block_shape
    >>> g = mt.grid.generate(two_block_shape(p=5), wall_spacing=None, max_cells=100)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     xyz, nmf = write_plot3d(g, Path(d) / "g.xyz", binary=True)
    ...     back = read_plot3d(xyz)
    >>> bool(np.array_equal(back[0], g.blocks[0])), nmf.suffix
    (True, '.nmf')
    """
    xyz = check_target(path, overwrite)
    nmf = check_target(xyz.with_suffix(".nmf"), overwrite)
    nk = 2 if three_d else 1
    if three_d:
        if thickness is None:
            thickness = EXTRUDE_THICKNESS_REL * float(np.ptp(grid.nodes(), axis=0).max())
        if not (np.isfinite(thickness) and thickness > 0):
            raise ExportError(f"thickness must be a positive length, got {thickness!r}")
    comps = []
    for b in grid.blocks:
        c = [b[..., 0].T.ravel(), b[..., 1].T.ravel()]  # i fastest
        if three_d:
            c = [np.concatenate([v, v]) for v in c] + [np.repeat([0.0, float(thickness)], b.shape[0] * b.shape[1])]
        comps.append(c)
    dims = [(b.shape[0], b.shape[1]) + ((nk,) if three_d else ()) for b in grid.blocks]
    if binary:
        out = [_record(struct.pack("<i", grid.n_blocks)),
               _record(np.array(dims, dtype="<i4").tobytes())]
        out += [_record(np.concatenate(c).astype("<f8").tobytes()) for c in comps]
        atomic_write_bytes(xyz, b"".join(out), overwrite=overwrite)
    else:
        lines = [str(grid.n_blocks)] + [" ".join(map(str, d)) for d in dims]
        for c in comps:
            for v in c:
                vals = [repr(x) for x in v.tolist()]
                lines += [" ".join(vals[k:k + 4]) for k in range(0, len(vals), 4)]
        atomic_write_text(xyz, "\n".join(lines) + "\n", overwrite=overwrite)
    atomic_write_text(nmf, _nmf(grid, nk), overwrite=overwrite)
    return xyz, nmf


def read_plot3d(path: str | os.PathLike[str]) -> list[np.ndarray]:
    """Read a multi-block whole Plot3D grid, formatted or unformatted (2-D or 3-D).

    Returns
    -------
    list of ndarray
        Per block ``(ni, nj, 2)`` (2-D) or ``(ni, nj, nk, 3)`` (3-D) coordinates.

    Raises
    ------
    ExportError
        A missing, truncated or malformed file.
    """
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise ExportError(f"{p}: cannot read ({exc.strerror})") from exc
    if len(data) >= 8 and struct.unpack("<i", data[:4])[0] == 4 and struct.unpack("<i", data[8:12])[0] == 4:
        return _read_unformatted(p, data)
    try:
        tok = data.decode("ascii").split()
        nb = int(tok[0])
        rest = tok[1:]
        # sizes: 2 or 3 per block, decided by which makes the value count match
        for nd in (2, 3):
            dims = [tuple(int(v) for v in rest[nd * k:nd * k + nd]) for k in range(nb)]
            need = sum(nd * int(np.prod(d)) for d in dims)
            if len(rest) - nd * nb == need:
                break
        else:
            raise ExportError(f"{p}: value count matches neither 2-D nor 3-D block sizes")
        vals = np.array(rest[nd * nb:], dtype=np.float64)
    except (ValueError, IndexError, UnicodeDecodeError) as exc:
        raise ExportError(f"{p}: malformed formatted Plot3D file ({exc})") from exc
    return _split(vals, dims)


def _split(vals: np.ndarray, dims: list[tuple[int, ...]]) -> list[np.ndarray]:
    out, k = [], 0
    for d in dims:
        m = int(np.prod(d))
        comp = [vals[k + c * m:k + (c + 1) * m].reshape(d[::-1]).T for c in range(len(d))]
        out.append(np.stack(comp, axis=-1))
        k += len(d) * m
    return out


def _read_unformatted(p: Path, data: bytes) -> list[np.ndarray]:
    recs, pos = [], 0
    while pos < len(data):
        if pos + 4 > len(data):
            raise ExportError(f"{p}: truncated record marker at byte {pos}")
        n = struct.unpack("<i", data[pos:pos + 4])[0]
        end = pos + 4 + n
        if n < 0 or end + 4 > len(data) or struct.unpack("<i", data[end:end + 4])[0] != n:
            raise ExportError(f"{p}: broken Fortran record at byte {pos}")
        recs.append(data[pos + 4:end])
        pos = end + 4
    nb = struct.unpack("<i", recs[0])[0]
    sizes = np.frombuffer(recs[1], dtype="<i4")
    nd = len(sizes) // nb
    if nd not in (2, 3) or len(recs) != 2 + nb:
        raise ExportError(f"{p}: expected {nb} block records after the sizes, found {len(recs) - 2}")
    dims = [tuple(int(v) for v in sizes[nd * k:nd * k + nd]) for k in range(nb)]
    return [_split(np.frombuffer(r, dtype="<f8").astype(np.float64), [d])[0] for r, d in zip(recs[2:], dims)]


def read_nmf(path: str | os.PathLike[str]) -> dict:
    """Read a ``.nmf`` written by :func:`write_plot3d`.

    Returns
    -------
    dict
        ``dims`` (list of (ni, nj, nk)), ``boundaries`` (type, block, face, ranges, name) and
        ``one_to_one`` (block a, face a, ranges a, block b, face b, ranges b, swap), 1-based.

    Raises
    ------
    ExportError
        A missing or malformed file (the message gives the line).
    """
    p = Path(path)
    try:
        rows = [(k + 1, ln.strip()) for k, ln in enumerate(p.read_text().splitlines())]
    except OSError as exc:
        raise ExportError(f"{p}: cannot read ({exc.strerror})") from exc
    rows = [(k, ln) for k, ln in rows if ln and not ln.startswith("#")]
    try:
        nb = int(rows[0][1])
        dims = [tuple(int(v) for v in ln.split()[1:4]) for _, ln in rows[1:1 + nb]]
        bnd, o2o = [], []
        for k, ln in rows[1 + nb:]:
            t = ln.split()
            typ = t[0].strip("'")
            if typ == "ONE_TO_ONE":
                o2o.append((int(t[1]), int(t[2]), [int(v) for v in t[3:7]], int(t[7]), int(t[8]),
                            [int(v) for v in t[9:13]], t[13] == "TRUE"))
            else:
                bnd.append((typ, int(t[1]), int(t[2]), [int(v) for v in t[3:7]], t[7] if len(t) > 7 else ""))
    except (ValueError, IndexError) as exc:
        raise ExportError(f"{p}: malformed map file ({exc})") from exc
    return {"dims": dims, "boundaries": bnd, "one_to_one": o2o}

"""Shared pieces of the writers: target checks, atomic folders, patch names, grid edges."""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._atomic import check_target
from ..errors import ExportError
from ..grid.multiblock import MultiBlockGrid, side_slice

__all__ = ["check_target", "atomic_folder", "solver_name", "patch_names", "unique_names", "BoundaryEdges",
           "boundary_edges", "cell_edges", "scaled_jacobian"]


@contextlib.contextmanager
def atomic_folder(path: str | os.PathLike[str], *, overwrite: bool) -> Iterator[Path]:
    """Build a folder in a temporary sibling, then rename it to ``path``.

    A reader sees either the old folder (or none) or the complete new one. When ``path``
    exists and ``overwrite`` is true, the old folder is renamed aside first and removed
    after the new one is in place (two renames: between them ``path`` is briefly absent).

    Raises
    ------
    ExportError
        ``path`` exists and ``overwrite`` is false, or its parent is missing or unwritable.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     with atomic_folder(Path(d) / "out", overwrite=False) as tmp:
    ...         _ = (tmp / "a.txt").write_text("x")
    ...     sorted(p.name for p in (Path(d) / "out").iterdir())
    ['a.txt']
    """
    target = check_target(path, overwrite)
    if target.exists() and not target.is_dir():
        raise ExportError(f"{target}: exists and is not a folder")
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent))
    except OSError as exc:
        raise ExportError(f"{target}: cannot write in {target.parent}: {exc.strerror}") from exc
    try:
        yield tmp
        os.chmod(tmp, 0o755)
        old = None
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old", dir=target.parent))
            os.rmdir(old)
            os.replace(target, old)
        os.replace(tmp, target)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def solver_name(name: str) -> str:
    """A loop name as an identifier solvers accept: letters, digits and ``_``, not digit-first.

    Examples
    --------
    >>> solver_name("30P-30N main"), solver_name("")
    ('_30P_30N_main', 'patch')
    """
    s = re.sub(r"[^A-Za-z0-9_]", "_", name)
    if not s:
        return "patch"
    return "_" + s if s[0].isdigit() else s


def patch_names(grid: MultiBlockGrid) -> list[str]:
    """Boundary patch names of a grid in first-seen order, one per loop, made solver-safe.

    Two loops whose names clash after :func:`solver_name` get ``_2``, ``_3``... suffixes.

    Examples
    --------
    >>> from mbtopo.grid import Patch
    >>> b = np.zeros((2, 2, 2))
    >>> g = MultiBlockGrid([b], [np.arange(4).reshape(2, 2)], [],
    ...                    [Patch("a b", "wall", 0, 0, 0), Patch("a_b", "wall", 0, 2, 1)])
    >>> patch_names(g)
    ['a_b', 'a_b_2']
    """
    return unique_names([p.name for p in grid.patches])


def unique_names(names: list[str]) -> list[str]:
    """Solver-safe names of the distinct entries of ``names``, in first-seen order.

    Names that clash after :func:`solver_name` (or with ``frontAndBack``) get ``_2``, ``_3``...

    Examples
    --------
    >>> unique_names(["main", "a b", "main", "a_b"])
    ['main', 'a_b', 'a_b_2']
    """
    out: list[str] = []
    seen: set[str] = set()
    for raw in names:
        if raw in seen:
            continue
        seen.add(raw)
        base = solver_name(raw)
        name, k = base, 1
        while name in out or name == "frontAndBack":
            k += 1
            name = f"{base}_{k}"
        out.append(name)
    return out


def cell_edges(grid: MultiBlockGrid) -> tuple[np.ndarray, np.ndarray]:
    """Every cell's four edges as (node, next node), counter-clockwise.

    Returns
    -------
    edges : ndarray of int64, shape (n_cells, 4, 2)
    cells : ndarray of int64, shape (n_cells, 4)
    """
    cells = grid.cells()
    return np.stack([cells, np.roll(cells, -1, axis=1)], axis=-1), cells


@dataclass(frozen=True)
class BoundaryEdges:
    """Boundary edges of a grid, grouped by patch.

    ``names`` are the patch names (:func:`patch_names`), ``kinds`` their ``"wall"`` or
    ``"farfield"``; ``edges[k]`` is an (m, 2) array of node ids, each edge oriented with its
    cell on the left (counter-clockwise round the cell), and ``cells[k]`` the cell index
    (into :meth:`MultiBlockGrid.cells`) of each edge.
    """

    names: list[str]
    kinds: list[str]
    edges: list[np.ndarray]
    cells: list[np.ndarray]


def boundary_edges(grid: MultiBlockGrid) -> BoundaryEdges:
    """The boundary edges of a grid, grouped by patch, in patch (block side) order.

    Raises
    ------
    ExportError
        A patch edge that is not a boundary edge of exactly one cell, or a boundary edge on no
        patch (the grid's patches do not close its boundary).

    Examples
    --------
    >>> from mbtopo.grid import Patch
    >>> b = np.stack(np.meshgrid([0.0, 1], [0.0, 1], indexing="ij"), axis=-1)
    >>> pt = [Patch("w", "wall", 0, s, s) for s in range(4)]
    >>> be = boundary_edges(MultiBlockGrid([b], [np.arange(4).reshape(2, 2)], [], pt))
    >>> be.names, be.edges[0].tolist()
    (['w'], [[0, 2], [2, 3], [3, 1], [1, 0]])
    """
    edges, _ = cell_edges(grid)
    flat = edges.reshape(-1, 2)
    key = np.sort(flat, axis=1)
    uniq, inv, count = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    inv = inv.reshape(-1)
    is_bnd = count[inv] == 1
    lookup = {(int(a), int(b)): i for i, (a, b) in enumerate(flat) if is_bnd[i]}
    names = patch_names(grid)
    name_of = {}
    for p in grid.patches:
        if p.name not in name_of:
            name_of[p.name] = names[len(name_of)]
    grouped: dict[str, list[int]] = {n: [] for n in names}
    kinds: dict[str, str] = {}
    offsets = np.cumsum([0] + [(b.shape[0] - 1) * (b.shape[1] - 1) for b in grid.blocks])
    used = np.zeros(len(flat), dtype=bool)
    for p in grid.patches:
        ids = side_slice(grid.node_ids[p.block], p.side)
        for a, b in zip(ids[:-1], ids[1:]):
            k = lookup.get((int(a), int(b)))
            if k is None or used[k]:
                raise ExportError(f"patch {p.name!r} (block {p.block} side {p.side}): edge "
                                  f"({int(a)}, {int(b)}) is not a free boundary edge of one cell")
            used[k] = True
            grouped[name_of[p.name]].append(k)
        kinds.setdefault(name_of[p.name], p.kind)
    missing = np.flatnonzero(is_bnd & ~used)
    if missing.size:
        k = int(missing[0])
        cell = k // 4
        block = int(np.searchsorted(offsets, cell, side="right") - 1)
        raise ExportError(f"{missing.size} boundary edge(s) lie on no patch, the first "
                          f"({int(flat[k, 0])}, {int(flat[k, 1])}) in block {block}; the grid's "
                          "patches must cover its whole boundary")
    del uniq
    sel = [np.array(grouped[n], dtype=np.int64) for n in names]
    return BoundaryEdges(names, [kinds[n] for n in names], [flat[s] for s in sel], [s // 4 for s in sel])


def scaled_jacobian(grid: MultiBlockGrid) -> list[np.ndarray]:
    """Per-cell scaled Jacobian (least corner sine) of every block, shape (ni-1, nj-1).

    Taken from :func:`mbtopo.grid.quality.cell_metrics`.

    Examples
    --------
    >>> b = np.stack(np.meshgrid([0.0, 1], [0.0, 1], indexing="ij"), axis=-1)
    >>> scaled_jacobian(MultiBlockGrid([b], [np.arange(4).reshape(2, 2)], [], []))[0].tolist()
    [[1.0]]
    """
    from ..grid.quality import cell_metrics

    return [cell_metrics(b)["scaled_jacobian"] for b in grid.blocks]

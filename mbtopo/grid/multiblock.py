"""MultiBlockGrid: structured blocks, their connectivity and boundary patches; .npz I/O."""

from __future__ import annotations

import io
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._atomic import atomic_write_bytes
from ..errors import ExportError, GridError

__all__ = ["MultiBlockGrid", "Interface", "Patch", "side_slice", "FORMAT", "VERSION"]

FORMAT = "mbtopo-grid"
VERSION = 1


def side_slice(block: np.ndarray, side: int) -> np.ndarray:
    """Nodes (or node ids) of block side ``side``, read from corner ``side`` to ``side+1``.

    Side 0 is ``j = 0`` (i increasing), 1 is ``i = ni-1`` (j increasing), 2 is ``j = nj-1``
    (i decreasing) and 3 is ``i = 0`` (j decreasing), so the block lies to the left.

    Examples
    --------
    >>> ids = np.arange(6).reshape(3, 2)
    >>> [side_slice(ids, s).tolist() for s in range(4)]
    [[0, 2, 4], [4, 5], [5, 3, 1], [1, 0]]
    """
    if side == 0:
        return block[:, 0]
    if side == 1:
        return block[-1, :]
    if side == 2:
        return block[::-1, -1]
    if side == 3:
        return block[0, ::-1]
    raise GridError(f"block side must be 0..3, got {side}")


@dataclass(frozen=True)
class Interface:
    """Block side ``(block_a, side_a)`` meets ``(block_b, side_b)`` along topology curve ``curve``.

    ``reversed`` is true when the two sides run in opposite directions (the usual case:
    node k of side a is node ``len - 1 - k`` of side b).

    Examples
    --------
    >>> Interface(0, 1, 1, 3, True, 4).reversed
    True
    """

    block_a: int
    side_a: int
    block_b: int
    side_b: int
    reversed: bool
    curve: int


@dataclass(frozen=True)
class Patch:
    """A boundary block side on geometry loop ``name``; ``kind`` is ``"wall"`` or ``"farfield"``.

    Examples
    --------
    >>> Patch("naca0012", "wall", 0, 0, 0).kind
    'wall'
    """

    name: str
    kind: str
    block: int
    side: int
    curve: int


class MultiBlockGrid:
    """A multiblock structured grid.

    Parameters
    ----------
    blocks : list of ndarray, shape (ni, nj, 2)
        Node coordinates; ``(i, j)`` is counter-clockwise (positive Jacobian).
    node_ids : list of ndarray of int64, shape (ni, nj)
        Global node id of every block node; nodes shared by blocks have one id.
    interfaces : list of Interface
    patches : list of Patch

    Raises
    ------
    GridError
        Shapes that do not agree, or ids outside ``0..n_nodes-1``.

    Examples
    --------
    >>> b = np.stack(np.meshgrid([0.0, 1, 2], [0.0, 1], indexing="ij"), axis=-1)
    >>> g = MultiBlockGrid([b], [np.arange(6).reshape(3, 2)], [], [])
    >>> g.n_nodes, g.n_cells, g.cells().tolist()
    (6, 2, [[0, 2, 3, 1], [2, 4, 5, 3]])
    """

    def __init__(self, blocks: list[np.ndarray], node_ids: list[np.ndarray],
                 interfaces: list[Interface], patches: list[Patch]) -> None:
        if len(blocks) != len(node_ids):
            raise GridError(f"{len(blocks)} blocks but {len(node_ids)} node id arrays")
        self.blocks = [np.ascontiguousarray(b, dtype=np.float64) for b in blocks]
        self.node_ids = [np.ascontiguousarray(n, dtype=np.int64) for n in node_ids]
        for k, (b, n) in enumerate(zip(self.blocks, self.node_ids)):
            if b.ndim != 3 or b.shape[2] != 2 or b.shape[0] < 2 or b.shape[1] < 2:
                raise GridError(f"block {k}: coordinates must be (ni >= 2, nj >= 2, 2), got {b.shape}")
            if n.shape != b.shape[:2]:
                raise GridError(f"block {k}: node ids {n.shape} do not match coordinates {b.shape}")
        self.interfaces = list(interfaces)
        self.patches = list(patches)
        self.n_nodes = int(max((int(n.max()) for n in self.node_ids), default=-1)) + 1
        if any(int(n.min()) < 0 for n in self.node_ids):
            raise GridError("node ids must be >= 0")

    @property
    def n_blocks(self) -> int:
        """Number of blocks."""
        return len(self.blocks)

    @property
    def n_cells(self) -> int:
        """Number of cells."""
        return sum((b.shape[0] - 1) * (b.shape[1] - 1) for b in self.blocks)

    def cells(self) -> np.ndarray:
        """(n_cells, 4) global node ids of every cell, counter-clockwise, block by block."""
        out = []
        for n in self.node_ids:
            out.append(np.stack([n[:-1, :-1], n[1:, :-1], n[1:, 1:], n[:-1, 1:]], axis=-1).reshape(-1, 4))
        return np.concatenate(out) if out else np.zeros((0, 4), dtype=np.int64)

    def nodes(self) -> np.ndarray:
        """(n_nodes, 2) coordinates by global id (a shared node is taken from its first block).

        Examples
        --------
        >>> b = np.stack(np.meshgrid([0.0, 1], [0.0, 1], indexing="ij"), axis=-1)
        >>> MultiBlockGrid([b], [np.arange(4).reshape(2, 2)], [], []).nodes().tolist()
        [[0.0, 0.0], [0.0, 1.0], [1.0, 0.0], [1.0, 1.0]]
        """
        xy = np.full((self.n_nodes, 2), np.nan)
        for b, n in zip(self.blocks[::-1], self.node_ids[::-1]):
            xy[n.ravel()] = b.reshape(-1, 2)
        return xy

    def boundary_nodes(self) -> np.ndarray:
        """Sorted global ids of the nodes on boundary patches.

        Examples
        --------
        >>> b = np.stack(np.meshgrid([0.0, 1, 2], [0.0, 1], indexing="ij"), axis=-1)
        >>> g = MultiBlockGrid([b], [np.arange(6).reshape(3, 2)], [], [Patch("w", "wall", 0, 0, 0)])
        >>> g.boundary_nodes().tolist()
        [0, 2, 4]
        """
        ids = [side_slice(self.node_ids[p.block], p.side) for p in self.patches]
        return np.unique(np.concatenate(ids)) if ids else np.zeros(0, dtype=np.int64)

    def with_nodes(self, xy: np.ndarray) -> MultiBlockGrid:
        """A copy whose block coordinates are taken from global node coordinates ``xy``.

        Raises
        ------
        GridError
            ``xy`` is not ``(n_nodes, 2)``.

        Examples
        --------
        >>> b = np.stack(np.meshgrid([0.0, 1], [0.0, 1], indexing="ij"), axis=-1)
        >>> g = MultiBlockGrid([b], [np.arange(4).reshape(2, 2)], [], [])
        >>> g.with_nodes(2 * g.nodes()).blocks[0][1, 1].tolist()
        [2.0, 2.0]
        """
        xy = np.asarray(xy, dtype=np.float64)
        if xy.shape != (self.n_nodes, 2):
            raise GridError(f"need ({self.n_nodes}, 2) node coordinates, got {xy.shape}")
        return MultiBlockGrid([xy[n] for n in self.node_ids], self.node_ids, self.interfaces,
                              self.patches)

    def interface_mismatch(self) -> float:
        """Largest distance between nodes that interfaces say coincide.

        Examples
        --------
        >>> from mbtopo.grid import generate
        >>> from mbtopo.topology.examples import two_block_shape
        >>> generate(two_block_shape(p=5), None, max_cells=100).interface_mismatch()
        0.0
        """
        worst = 0.0
        for f in self.interfaces:
            a = side_slice(self.blocks[f.block_a], f.side_a)
            b = side_slice(self.blocks[f.block_b], f.side_b)
            if f.reversed:
                b = b[::-1]
            if a.shape != b.shape:
                return float("inf")
            worst = max(worst, float(np.hypot(*(a - b).reshape(-1, 2).T).max()))
        return worst

    # --- files ---------------------------------------------------------------------------
    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write a lossless ``.npz`` file atomically (example: :meth:`load`).

        Returns
        -------
        Path
            ``path``.

        Raises
        ------
        ExportError
            The folder does not exist or cannot be written.
        """
        arrays: dict[str, np.ndarray] = {
            "format": np.array(FORMAT), "version": np.array(VERSION),
            "n_blocks": np.array(self.n_blocks),
            "interfaces": np.array([[f.block_a, f.side_a, f.block_b, f.side_b, int(f.reversed), f.curve]
                                    for f in self.interfaces], dtype=np.int64).reshape(-1, 6),
            "patch_ints": np.array([[p.block, p.side, p.curve] for p in self.patches],
                                   dtype=np.int64).reshape(-1, 3),
            "patch_names": np.array([p.name for p in self.patches], dtype=str),
            "patch_kinds": np.array([p.kind for p in self.patches], dtype=str),
        }
        for k, (b, n) in enumerate(zip(self.blocks, self.node_ids)):
            arrays[f"block_{k}"] = b
            arrays[f"ids_{k}"] = n
        buf = io.BytesIO()
        np.savez_compressed(buf, **arrays)  # type: ignore[arg-type]
        atomic_write_bytes(path, buf.getvalue())
        return Path(path)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> MultiBlockGrid:
        """Read a grid written by :meth:`save`.

        Raises
        ------
        ExportError
            The file is missing, not an mbtopo grid, or of an unknown version.

        Examples
        --------
        >>> import tempfile, pathlib
        >>> b = np.stack(np.meshgrid([0.0, 1], [0.0, 1], indexing="ij"), axis=-1)
        >>> g = MultiBlockGrid([b], [np.arange(4).reshape(2, 2)], [], [Patch("w", "wall", 0, 0, 0)])
        >>> with tempfile.TemporaryDirectory() as d:
        ...     h = MultiBlockGrid.load(g.save(pathlib.Path(d) / "g.npz"))
        >>> bool((h.blocks[0] == b).all()), h.patches == g.patches
        (True, True)
        """
        try:
            # open the file here, so that it is closed even when numpy cannot read it
            with open(path, "rb") as fh, np.load(fh, allow_pickle=False) as z:
                if "format" not in z or str(z["format"]) != FORMAT:
                    raise ExportError(f"{path}: not an mbtopo grid file (no format '{FORMAT}')")
                if int(z["version"]) != VERSION:
                    raise ExportError(f"{path}: grid file version {int(z['version'])}, this mbtopo reads {VERSION}")
                nb = int(z["n_blocks"])
                blocks = [z[f"block_{k}"] for k in range(nb)]
                ids = [z[f"ids_{k}"] for k in range(nb)]
                inter = [Interface(int(a), int(sa), int(b), int(sb), bool(r), int(c))
                         for a, sa, b, sb, r, c in z["interfaces"]]
                patches = [Patch(str(nm), str(kd), int(b), int(s), int(c))
                           for nm, kd, (b, s, c) in zip(z["patch_names"], z["patch_kinds"], z["patch_ints"])]
        except ExportError:
            raise
        except FileNotFoundError as exc:
            raise ExportError(f"{path}: no such grid file") from exc
        except (KeyError, ValueError, OSError, zipfile.BadZipFile) as exc:
            raise ExportError(f"{path}: cannot read grid file ({exc})") from exc
        return cls(blocks, ids, inter, patches)

    def __repr__(self) -> str:
        return (f"MultiBlockGrid({self.n_blocks} blocks, {self.n_nodes} nodes, {self.n_cells} cells, "
                f"{len(self.interfaces)} interfaces, {len(self.patches)} patches)")

"""Exact first-cell height on every grid line that leaves a wall, after TFI.

TFI blends NORMALISED arclengths, so inside a block the first cell off a wall is the wall
spacing only on the two block sides (the wall-normal curves), not on the lines between them.
Each such line is re-distributed along its own TFI polyline (its shape is kept) with a first
interval of exactly ``wall_spacing`` and its last interval unchanged.
"""

from __future__ import annotations

import numpy as np

from .distribution import cluster
from .multiblock import MultiBlockGrid

__all__ = ["enforce_wall_spacing"]


def _redistribute(line: np.ndarray, h0: float | None, h1: float | None) -> np.ndarray:
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(line, axis=0).T))])
    length = s[-1]
    n = len(line) - 1
    d0 = None if h0 is None else min(h0 / length, 0.45)
    d1 = (s[-1] - s[-2]) / length if h1 is None else min(h1 / length, 0.45)
    if h0 is None:
        d0, d1 = (s[1] - s[0]) / length, d1
    t = cluster(n, d0, d1) * length
    out = np.column_stack([np.interp(t, s, line[:, 0]), np.interp(t, s, line[:, 1])])
    out[0], out[-1] = line[0], line[-1]
    return out


def enforce_wall_spacing(grid: MultiBlockGrid, wall_spacing: float) -> MultiBlockGrid:
    """Re-distribute the lines leaving wall patches so their first cell is ``wall_spacing``.

    Only block-interior nodes move (the lines at the block's own sides are topology curves,
    already distributed with the wall spacing), so interfaces stay matched.

    Examples
    --------
    >>> from mbtopo.grid import algebraic_grid, assign_intervals
    >>> from mbtopo.grid.quality import first_layer_heights
    >>> from mbtopo.topology.examples import c3_naca0012
    >>> t = c3_naca0012(p=10)
    >>> g = enforce_wall_spacing(algebraic_grid(t, assign_intervals(t, max_cells=3000), 1e-5), 1e-5)
    >>> h = first_layer_heights(g)
    >>> bool(np.allclose(h, 1e-5, rtol=1e-6))
    True
    """
    blocks = [b.copy() for b in grid.blocks]
    walls: dict[int, set[int]] = {}
    for p in grid.patches:
        if p.kind == "wall":
            walls.setdefault(p.block, set()).add(p.side)
    for b, sides in walls.items():
        x = blocks[b]
        ni, nj = x.shape[:2]
        if sides & {0, 2} and nj > 2:
            h0 = wall_spacing if 0 in sides else None
            h1 = wall_spacing if 2 in sides else None
            for i in range(1, ni - 1):
                if h0 is None:
                    x[i, ::-1] = _redistribute(x[i, ::-1], h1, None)
                else:
                    x[i, :] = _redistribute(x[i, :], h0, h1)
        if sides & {1, 3} and ni > 2:
            h0 = wall_spacing if 3 in sides else None
            h1 = wall_spacing if 1 in sides else None
            for j in range(1, nj - 1):
                if h0 is None:
                    x[::-1, j] = _redistribute(x[::-1, j], h1, None)
                else:
                    x[:, j] = _redistribute(x[:, j], h0, h1)
    return MultiBlockGrid(blocks, grid.node_ids, grid.interfaces, grid.patches)

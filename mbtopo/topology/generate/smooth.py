"""Laplacian smoothing of the free vertices of a quad block layout, keeping every block convex."""

from __future__ import annotations

import numpy as np

from ... import constants

__all__ = ["smooth_vertices"]


def _convex(xy: np.ndarray, blocks: np.ndarray) -> np.ndarray:
    """Per block: every corner turns left (a strictly convex CCW quad on straight sides)."""
    q = xy[blocks]
    a = np.roll(q, -1, axis=1) - q
    b = np.roll(q, 1, axis=1) - q
    return ((a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]) > 0).all(axis=1)


def smooth_vertices(xy: np.ndarray, blocks: np.ndarray, fixed: np.ndarray,
                    iterations: int | None = None) -> np.ndarray:
    """Move every free vertex towards the mean of its edge neighbours, block by block safely.

    ``AUTOTOPO_SMOOTH_ITERATIONS`` sweeps, each moving a vertex ``AUTOTOPO_SMOOTH_RELAX`` of the
    way; a move is undone where it would make a block that was convex non-convex. Vertices
    with ``fixed`` (walls, wakes, far field) never move.

    Examples
    --------
    >>> xy = np.array([[x, y] for y in range(3) for x in range(3)], float)
    >>> xy[4] = [1.3, 0.8]
    >>> blk = np.array([[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6], [4, 5, 8, 7]])
    >>> fixed = np.ones(9, bool); fixed[4] = False
    >>> bool(np.hypot(*(smooth_vertices(xy, blk, fixed)[4] - [1, 1])) < 0.05)
    True
    """
    n_it = constants.AUTOTOPO_SMOOTH_ITERATIONS if iterations is None else iterations
    out = xy.copy()
    e = np.vstack([blocks[:, [0, 1]], blocks[:, [1, 2]], blocks[:, [2, 3]], blocks[:, [3, 0]]])
    e = np.unique(np.sort(e, axis=1), axis=0)
    deg = np.bincount(e.ravel(), minlength=len(xy)).astype(float)
    free = ~fixed & (deg > 0)
    # blocks at each vertex, for undoing a move
    vb = np.repeat(np.arange(len(blocks)), 4)
    vv = blocks.ravel()
    for _ in range(n_it):
        s = np.zeros_like(out)
        np.add.at(s, e[:, 0], out[e[:, 1]])
        np.add.at(s, e[:, 1], out[e[:, 0]])
        target = s / np.maximum(deg, 1.0)[:, None]
        was = _convex(out, blocks)
        new = out.copy()
        new[free] += constants.AUTOTOPO_SMOOTH_RELAX * (target[free] - out[free])
        for _ in range(8):
            bad = was & ~_convex(new, blocks)
            if not bad.any():
                break
            undo = np.zeros(len(xy), dtype=bool)
            undo[vv[np.isin(vb, np.flatnonzero(bad))]] = True
            new[undo] = out[undo]
        else:
            break
        out = new
    return out

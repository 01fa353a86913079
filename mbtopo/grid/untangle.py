"""Local untangling: move the nodes round folded cells together until no corner is folded.

The elliptic smoother's guard never lets a fold deepen, but it cannot always remove one: it
moves one node at a time, and some folds only open when a whole stretch of a grid line turns at
once. Next to a wall node where the wall polyline turns sharply (the Williams A flap nose at
20 000 cells: the fluid side's angle at one wall node is 329.6 deg and the line leaving it makes
about 180 deg with one wall segment all along its first six cells) every single-node move that
opens one corner closes the next. This pass moves all the nodes near the folded cells at once:
it minimises, with L-BFGS, the sum over their cells' corners of ``max(0, beta - J / ref)**2``,
``J`` being the corner's cross product and ``ref`` the product of its two edge lengths at the
start (so ``J / ref`` starts as the corner's sine, and the penalty is convex in each node on its
own), which is zero once every corner's ``J`` is at least ``beta * ref``. First-layer nodes
anchored to their wall node turn about it at a fixed distance, so the first-cell height is kept
exactly (docs/grid.md, "Local untangling").
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from ..errors import GridError

__all__ = ["untangle_nodes"]


def _jacobians(p: np.ndarray) -> np.ndarray:
    """Corner cross products of cells ``p`` (m, 4, 2): edge to the next corner x edge to the previous."""
    a = np.roll(p, -1, axis=1) - p
    b = np.roll(p, 1, axis=1) - p
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _penalty(p: np.ndarray, beta: float, ref: np.ndarray) -> tuple[float, np.ndarray]:
    """Sum of ``max(0, beta - J / ref)**2`` over the corners of ``p`` (m, 4, 2) and its gradient.

    ``J`` is the corner's cross product, linear in each of its nodes; ``ref`` (m, 4) is a
    constant per corner (the product of its edge lengths at the start), so the penalty is convex
    in each node on its own and is zero once every corner's ``J`` is at least ``beta * ref``.
    """
    a = np.roll(p, -1, axis=1) - p   # to the next corner
    b = np.roll(p, 1, axis=1) - p    # to the previous corner
    jac = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    d = np.maximum(0.0, beta - jac / ref)
    f = float((d * d).sum())
    w = (-2.0 * d / ref)[..., None]  # d f / d J
    da = np.stack([b[..., 1], -b[..., 0]], -1) * w
    db = np.stack([-a[..., 1], a[..., 0]], -1) * w
    g = -(da + db) + np.roll(da, 1, axis=1) + np.roll(db, -1, axis=1)
    return f, g


def _rings(cells: np.ndarray, n_nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """CSR of the cells incident to each node: ``cells_of[start[v]:start[v + 1]]``."""
    flat = cells.ravel()
    order = np.argsort(flat, kind="stable")
    start = np.searchsorted(flat[order], np.arange(n_nodes + 1))
    return order // 4, start


def untangle_nodes(xy: np.ndarray, cells: np.ndarray, fixed: np.ndarray,
                   anchor: np.ndarray | None = None, *, beta: float = 0.05, rings: int = 3,
                   max_iter: int = 500) -> tuple[np.ndarray, int]:
    """Move the nodes near folded cells until no corner Jacobian is <= 0, if it can.

    The free nodes of the folded cells and of ``rings`` layers of cells round them move
    together, by L-BFGS on the sum over their cells' corners of ``max(0, beta - J / ref)**2``
    (``J`` the corner's cross product, ``ref`` the product of its edge lengths at the start).
    If folds remain, the region grows by ``rings`` more layers and the search runs again (three
    times at most).

    Parameters
    ----------
    xy : ndarray, shape (n, 2)
    cells : ndarray of int, shape (m, 4)
        Counter-clockwise quads.
    fixed : ndarray of bool, shape (n,)
    anchor : ndarray of int, shape (n,), optional
        Node each node keeps its distance from (-1: none); such a node turns about it.
    beta : float
        What the penalty aims at: ``J / ref`` is the corner sine while the edges keep their
        starting lengths (0.05: about 3 deg).
    rings : int
        Layers of cells round the folded ones whose nodes move too.
    max_iter : int
        L-BFGS iterations per attempt.

    Returns
    -------
    xy : ndarray, shape (n, 2)
        A copy with the moved nodes (the input's positions if no fold was found).
    folded : int
        Cells still with a corner Jacobian <= 0.

    Raises
    ------
    GridError
        Bad shapes, node ids out of range or non-finite coordinates.

    Examples
    --------
    A 3 x 3 patch whose centre node sits outside its cells:

    >>> x, y = np.meshgrid([0.0, 1, 2], [0.0, 1, 2], indexing="ij")
    >>> xy = np.column_stack([x.ravel(), y.ravel()]); xy[4] = [2.5, 1.2]
    >>> ids = np.arange(9).reshape(3, 3)
    >>> cells = np.stack([ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:]], -1).reshape(-1, 4)
    >>> fixed = np.ones(9, bool); fixed[4] = False
    >>> out, folded = untangle_nodes(xy, cells, fixed)
    >>> folded, bool(0 < out[4, 0] < 2 and 0 < out[4, 1] < 2)
    (0, True)
    """
    xy = np.array(xy, dtype=np.float64)
    cells = np.asarray(cells, dtype=np.int64)
    fixed = np.asarray(fixed, dtype=bool)
    if xy.ndim != 2 or xy.shape[1] != 2 or not np.isfinite(xy).all():
        raise GridError(f"untangling needs finite (n, 2) node coordinates, got shape {xy.shape}")
    if cells.ndim != 2 or cells.shape[1] != 4 or (cells.size and (cells.min() < 0 or cells.max() >= len(xy))):
        raise GridError(f"untangling needs (m, 4) cells with node ids in 0..{len(xy) - 1}")
    if fixed.shape != (len(xy),) or (anchor is not None and np.shape(anchor) != (len(xy),)):
        raise GridError(f"fixed (and anchor) must have one entry per node ({len(xy)})")
    cells_of, start = _rings(cells, len(xy))

    def folded() -> np.ndarray:
        return np.flatnonzero(_jacobians(xy[cells]).min(axis=1) <= 0)

    bad = folded()
    layers = 0
    for _ in range(3):
        if not len(bad):
            break
        layers += rings
        region = bad
        for _ in range(layers):
            nodes = np.unique(cells[region])
            region = np.unique(np.concatenate([cells_of[start[v]:start[v + 1]] for v in nodes]))
        nodes = np.unique(cells[region])
        moving = nodes[~fixed[nodes]]
        touched = np.unique(np.concatenate([cells_of[start[v]:start[v + 1]] for v in moving]))
        _solve(xy, cells[touched], moving, anchor, beta, max_iter)
        bad = folded()
    return xy, int(len(bad))


def _solve(xy: np.ndarray, quads: np.ndarray, moving: np.ndarray, anchor: np.ndarray | None,
           beta: float, max_iter: int) -> None:
    """L-BFGS on the nodes ``moving`` of cells ``quads`` (updates ``xy`` in place)."""
    anc = np.full(len(moving), -1, dtype=np.int64) if anchor is None else np.asarray(anchor)[moving]
    turn = anc >= 0
    centre = xy[np.maximum(anc, 0)]
    rel = xy[moving] - centre
    radius = np.hypot(rel[:, 0], rel[:, 1])
    phi0 = np.arctan2(rel[:, 1], rel[:, 0])
    # each free node moves in units of its shortest cell edge, so the variables are O(1)
    local = np.full(len(xy), np.inf)
    e = np.hypot(*(np.roll(xy[quads], -1, axis=1) - xy[quads]).transpose(2, 0, 1))  # edge k: corner k to k + 1
    e_prev = np.roll(e, 1, axis=1)
    np.minimum.at(local, quads.ravel(), np.minimum(e, e_prev).ravel())
    unit = np.where(np.isfinite(local[moving]) & (local[moving] > 0), local[moving], 1.0)
    base = xy[moving].copy()
    where = np.full(len(xy), -1, dtype=np.int64)
    where[moving] = np.arange(len(moving))
    slot = where[quads]
    # the product of each corner's two edge lengths at the start, floored above 0
    ref = e * e_prev
    ref = np.maximum(ref, np.finfo(float).tiny + 1e-30 * float(ref.max(initial=1.0)))

    def place(z: np.ndarray) -> np.ndarray:
        u = z.reshape(-1, 2)
        pos = base + u * unit[:, None]
        phi = phi0 + u[:, 0]
        pos[turn] = centre[turn] + radius[turn, None] * np.stack([np.cos(phi[turn]), np.sin(phi[turn])], -1)
        return pos

    def fun(z: np.ndarray) -> tuple[float, np.ndarray]:
        pos = place(z)
        full = xy.copy()
        full[moving] = pos
        f, g = _penalty(full[quads], beta, ref)
        gn = np.zeros((len(moving), 2))
        m = slot >= 0
        np.add.at(gn, slot[m], g[m])
        u = z.reshape(-1, 2)
        out = gn * unit[:, None]
        phi = phi0 + u[:, 0]
        out[turn, 0] = radius[turn] * (-np.sin(phi[turn]) * gn[turn, 0] + np.cos(phi[turn]) * gn[turn, 1])
        out[turn, 1] = 0.0
        return f, out.ravel()

    res = minimize(fun, np.zeros(2 * len(moving)), jac=True, method="L-BFGS-B",
                   options={"maxiter": max_iter, "gtol": 1e-12, "ftol": 1e-15})
    xy[moving] = place(res.x)

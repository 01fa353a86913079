"""Smoothing of the free vertices of a quad block layout (Laplacian, angle-based, corner energy), keeping every block convex."""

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


def _corners(xy: np.ndarray, blocks: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per block corner: the angle (radians, CCW interior) and the vectors to the next and previous corner."""
    q = xy[blocks]
    a = np.roll(q, -1, axis=1) - q
    b = np.roll(q, 1, axis=1) - q
    return np.mod(np.arctan2(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0], (a * b).sum(axis=-1)), 2 * np.pi), a, b


def _worst_dev(xy: np.ndarray, blocks: np.ndarray) -> np.ndarray:
    """Per block: the largest abs(corner - 90) in degrees (on straight sides)."""
    return np.abs(np.degrees(_corners(xy, blocks)[0]) - 90.0).max(axis=1)


def _corner_goal(xy: np.ndarray, blocks: np.ndarray, fixed: np.ndarray) -> np.ndarray:
    """Per block corner, the angle it should have: its vertex's full angle (2 pi at a free vertex,
    the corners' present sum at a fixed one) shared equally by the blocks there."""
    ang = _corners(xy, blocks)[0]
    tot = np.zeros(len(xy))
    cnt = np.zeros(len(xy))
    np.add.at(tot, blocks.ravel(), ang.ravel())
    np.add.at(cnt, blocks.ravel(), 1.0)
    return (np.where(fixed, tot, 2 * np.pi) / np.maximum(cnt, 1.0))[blocks]


def _corner_step(xy: np.ndarray, blocks: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """A gradient step on sum (corner - goal)^2, per vertex scaled by its shortest edge squared
    (the gradient of an angle goes as 1 / length) and at most a fifth of that edge long."""
    ang, a, b = _corners(xy, blocks)
    r = 2.0 * (ang - goal)[..., None]
    la, lb = (a * a).sum(axis=-1), (b * b).sum(axis=-1)
    ga = np.stack([a[..., 1], -a[..., 0]], axis=-1) / la[..., None]  # d angle / d (next corner)
    gb = np.stack([-b[..., 1], b[..., 0]], axis=-1) / lb[..., None]  # d angle / d (previous corner)
    g = np.zeros_like(xy)
    np.add.at(g, np.roll(blocks, -1, axis=1).ravel(), (r * ga).reshape(-1, 2))
    np.add.at(g, np.roll(blocks, 1, axis=1).ravel(), (r * gb).reshape(-1, 2))
    np.add.at(g, blocks.ravel(), (-r * (ga + gb)).reshape(-1, 2))
    short = np.full(len(xy), np.inf)
    np.minimum.at(short, blocks.ravel(), np.minimum(la, lb).ravel())
    short[~np.isfinite(short)] = 0.0
    step = -constants.AUTOTOPO_SMOOTH_CORNER_STEP * short[:, None] * g
    return step / np.maximum(1.0, np.hypot(*step.T) / (0.2 * np.sqrt(short) + 1e-300))[:, None]


def _angle_rows(blocks: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For every edge ``n-m`` seen from ``n`` and both of its blocks: (n, m, a), ``a`` the other
    neighbour of ``m`` in that block; sorted so that the two rows of an edge are adjacent."""
    rows = []
    for k in range(4):
        n, a = blocks[:, k], blocks[:, (k + 2) % 4]
        rows.append(np.column_stack([n, blocks[:, (k + 1) % 4], a]))
        rows.append(np.column_stack([n, blocks[:, (k + 3) % 4], a]))
    r = np.vstack(rows)
    r = r[np.lexsort((r[:, 1], r[:, 0]))]
    pair = (r[:-1, 0] == r[1:, 0]) & (r[:-1, 1] == r[1:, 1])
    i = np.flatnonzero(pair)
    return r[i, 0], r[i, 1], np.column_stack([r[i, 2], r[i + 1, 2]])


def _angle_targets(xy: np.ndarray, n: np.ndarray, m: np.ndarray, ab: np.ndarray) -> np.ndarray:
    """Zhou & Shimada (2000): each edge ``n-m`` turned about ``m`` onto the bisector of the angle
    at ``m`` between its two other block edges (``ab``), its length kept; the mean per ``n``."""
    ua = xy[ab[:, 0]] - xy[m]
    ub = xy[ab[:, 1]] - xy[m]
    d = xy[n] - xy[m]
    length = np.hypot(*d.T)
    t0 = np.arctan2(ua[:, 1], ua[:, 0])
    tb = np.mod(np.arctan2(ub[:, 1], ub[:, 0]) - t0, 2 * np.pi)
    td = np.mod(np.arctan2(d[:, 1], d[:, 0]) - t0, 2 * np.pi)
    # the bisector of the one of the two angles between the other edges that holds n
    t = t0 + 0.5 * tb + np.where(td < tb, 0.0, np.pi)
    bis = np.column_stack([np.cos(t), np.sin(t)])
    s = np.zeros_like(xy)
    c = np.zeros(len(xy))
    np.add.at(s, n, xy[m] + length[:, None] * bis)
    np.add.at(c, n, 1.0)
    return s / np.maximum(c, 1.0)[:, None]


def smooth_vertices(xy: np.ndarray, blocks: np.ndarray, fixed: np.ndarray,
                    iterations: int | None = None, method: str = "laplacian") -> np.ndarray:
    """Move every free vertex towards a target position, block by block safely.

    ``method="laplacian"``: the target is the mean of the vertex's edge neighbours;
    ``"angle"``: the angle-based target of Zhou & Shimada (2000), which evens out the corner
    angles instead of the edge lengths (each edge turned onto the bisector of the angle at
    its other end), a move kept only where no block's worst corner gets worse;
    ``AUTOTOPO_SMOOTH_ITERATIONS`` sweeps, each moving a vertex ``AUTOTOPO_SMOOTH_RELAX`` of
    the way. ``"corners"``: ``AUTOTOPO_SMOOTH_CORNER_ITERATIONS`` gradient steps on the sum
    over block corners of (corner - goal)^2, the goal of a corner being its vertex's full angle
    (360 deg inside, the wall's angle on it) over the number of blocks there. A move is undone
    where it would make a block that was convex non-convex. Vertices with ``fixed`` (walls,
    wakes, far field) never move.

    Examples
    --------
    >>> xy = np.array([[x, y] for y in range(3) for x in range(3)], float)
    >>> xy[4] = [1.3, 0.8]
    >>> blk = np.array([[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6], [4, 5, 8, 7]])
    >>> fixed = np.ones(9, bool); fixed[4] = False
    >>> bool(np.hypot(*(smooth_vertices(xy, blk, fixed)[4] - [1, 1])) < 0.05)
    True
    >>> bool(np.hypot(*(smooth_vertices(xy, blk, fixed, method="angle")[4] - [1, 1])) < 0.05)
    True
    >>> bool(np.hypot(*(smooth_vertices(xy, blk, fixed, method="corners")[4] - [1, 1])) < 0.05)
    True
    """
    if method not in ("laplacian", "angle", "corners"):
        raise ValueError(f"smooth_vertices: method must be 'laplacian', 'angle' or 'corners', not {method!r}")
    default = constants.AUTOTOPO_SMOOTH_CORNER_ITERATIONS if method == "corners" else constants.AUTOTOPO_SMOOTH_ITERATIONS
    n_it = default if iterations is None else iterations
    out = xy.copy()
    e = np.vstack([blocks[:, [0, 1]], blocks[:, [1, 2]], blocks[:, [2, 3]], blocks[:, [3, 0]]])
    e = np.unique(np.sort(e, axis=1), axis=0)
    deg = np.bincount(e.ravel(), minlength=len(xy)).astype(float)
    free = ~fixed & (deg > 0)
    # blocks at each vertex, for undoing a move
    vb = np.repeat(np.arange(len(blocks)), 4)
    vv = blocks.ravel()
    rows = _angle_rows(blocks) if method == "angle" else None
    goal = _corner_goal(xy, blocks, ~free) if method == "corners" else None
    for _ in range(n_it):
        if goal is not None:
            move = _corner_step(out, blocks, goal)
        else:
            if rows is not None:
                target = _angle_targets(out, *rows)
            else:
                s = np.zeros_like(out)
                np.add.at(s, e[:, 0], out[e[:, 1]])
                np.add.at(s, e[:, 1], out[e[:, 0]])
                target = s / np.maximum(deg, 1.0)[:, None]
            move = constants.AUTOTOPO_SMOOTH_RELAX * (target - out)
        was = _convex(out, blocks)
        dev = _worst_dev(out, blocks) if rows is not None else None
        new = out.copy()
        new[free] += move[free]
        for _ in range(8):
            bad = was & ~_convex(new, blocks)
            if dev is not None:  # angle-based: no block's worst corner may get worse
                bad |= _worst_dev(new, blocks) > dev + 1e-9
            if not bad.any():
                break
            undo = np.zeros(len(xy), dtype=bool)
            undo[vv[np.isin(vb, np.flatnonzero(bad))]] = True
            new[undo] = out[undo]
        else:
            break
        out = new
    return out

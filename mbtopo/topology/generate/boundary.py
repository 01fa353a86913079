"""Block vertices along each loop: features kept, the rest spaced by the size field."""

from __future__ import annotations

import numpy as np

from ...geometry.loop import Loop

__all__ = ["place_on_loop", "size_at"]


def size_at(loop: Loop, s_nodes: np.ndarray, h_nodes: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Size field at arclengths ``s``, linear between loop points (periodic).

    Examples
    --------
    >>> sq = Loop("sq", [[0, 0], [1, 0], [1, 1], [0, 1]], kind="outer")
    >>> size_at(sq, sq.arclength[:-1], np.array([1.0, 2.0, 3.0, 4.0]), np.array([0.5, 3.5])).tolist()
    [1.5, 2.5]
    """
    xs = np.concatenate([s_nodes, [loop.length]])
    hs = np.concatenate([h_nodes, h_nodes[:1]])
    return np.interp(np.mod(s, loop.length), xs, hs)


def place_on_loop(loop: Loop, h_nodes: np.ndarray, fixed: np.ndarray, min_count: int = 4) -> np.ndarray:
    """Sorted arclengths of the block vertices on ``loop``.

    ``fixed`` arclengths are always vertices (sharp corners, wake ends). Each arc between two
    fixed vertices gets ``max(1, round(integral ds / h))`` sides with equal increments of the
    integral; the loop gets at least ``min_count`` vertices.

    Examples
    --------
    >>> sq = Loop("sq", [[0, 0], [1, 0], [1, 1], [0, 1]], kind="outer")
    >>> place_on_loop(sq, np.full(4, 0.5), sq.arclength[:-1]).tolist()
    [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5]
    """
    L = loop.length
    s_nodes = loop.arclength[:-1]
    fx = np.unique(np.mod(np.asarray(fixed, dtype=np.float64), L))
    if len(fx) == 0:
        fx = np.array([0.0])
    # fine sampling for the integral of 1/h
    out: list[float] = []
    n_fixed = len(fx)
    for k in range(n_fixed):
        a = fx[k]
        b = fx[(k + 1) % n_fixed] + (L if k + 1 >= n_fixed else 0.0)
        span = b - a
        m = max(8, int(4 * span / max(h_nodes.min(), 1e-300)) if span > 0 else 8)
        m = min(m, 20000)
        t = np.linspace(a, b, m + 1)
        hi = size_at(loop, s_nodes, h_nodes, t)
        f = np.concatenate([[0.0], np.cumsum(0.5 * (1 / hi[1:] + 1 / hi[:-1]) * np.diff(t))])
        n = max(1, int(round(f[-1])))
        if n_fixed == 1:
            n = max(n, min_count)
        elif n_fixed < min_count:
            n = max(n, int(np.ceil(min_count / n_fixed)))
        targets = np.linspace(0.0, f[-1], n + 1)[:-1]
        out.extend(np.mod(np.interp(targets, f, t), L).tolist())
    return np.unique(np.array(out))

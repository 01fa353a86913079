"""Topologies for testing and benchmarking processing: structured patches and star vertices.

Each is built from its parameters with :meth:`mbtopo.topology.Topology.from_blocks`.
"""

from __future__ import annotations

import numpy as np

from ..errors import ProcessingError
from ..geometry.domain import Domain
from ..geometry.loop import Loop
from ..topology import Topology

__all__ = ["patch", "star"]


def patch(nx: int, ny: int, p: int, bump: float = 0.3, jitter: float = 0.15, seed: int = 0) -> Topology:
    """``nx`` by ``ny`` blocks in a channel ``[0, nx] x [b(x), ny]`` with a bump ``b(x)``.

    The bottom wall is ``y = bump sin(pi x / nx)``; vertex ``(i, j)`` starts at
    ``(i, b(i) (1 - j/ny) + j)`` and every interior vertex is then moved by a uniform random
    offset of up to ``jitter`` (seeded), so there is work for the optimiser. Interior
    vertices are free; curves start straight.

    Examples
    --------
    >>> t = patch(3, 2, p=6).validate()
    >>> t.n_blocks, int(t.kernel_arrays()["vertex_free"].sum())
    (6, 2)
    """
    if nx < 1 or ny < 1 or not 0 <= jitter < 0.5:
        raise ProcessingError(f"patch needs nx, ny >= 1 and 0 <= jitter < 0.5, got {nx}, {ny}, {jitter}")
    xs = np.linspace(0.0, nx, 16 * nx + 1)
    bottom = np.column_stack([xs, bump * np.sin(np.pi * xs / nx)])
    bottom[-1, 1] = 0.0
    outer = Loop("channel", np.vstack([bottom, [[nx, ny], [0.0, ny]]]), kind="outer")
    rng = np.random.default_rng(seed)
    xy = np.zeros(((nx + 1) * (ny + 1), 2))
    for j in range(ny + 1):
        for i in range(nx + 1):
            b = bump * np.sin(np.pi * i / nx) if 0 < i < nx else 0.0
            q = np.array([float(i), b * (1 - j / ny) + j])
            if 0 < i < nx and 0 < j < ny:
                q += rng.uniform(-jitter, jitter, 2)
            xy[j * (nx + 1) + i] = q
    v = lambda i, j: j * (nx + 1) + i  # noqa: E731
    blocks = [[v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)] for j in range(ny) for i in range(nx)]
    return Topology.from_blocks(Domain(outer), xy, blocks, p)


def star(n: int, p: int, offset: tuple[float, float] = (0.0, 0.0)) -> Topology:
    """A regular ``n``-gon (circumradius 1) split into ``n`` quads meeting at one free vertex.

    Block ``k`` is ``[G, M(k-1), P(k), M(k)]``: the centre vertex ``G`` (placed at
    ``offset``), the midpoints ``M`` of the polygon's sides and its corners ``P``. Interior
    curves join ``G`` to the midpoints and start straight.

    Examples
    --------
    >>> star(5, p=8).validate().n_blocks
    5
    """
    if n < 3:
        raise ProcessingError(f"star needs n >= 3 blocks, got {n}")
    ang = 2 * np.pi * np.arange(n) / n
    P = np.column_stack([np.cos(ang), np.sin(ang)])
    M = 0.5 * (P + np.roll(P, -1, axis=0))
    outer = Loop(f"{n}-gon", P, kind="outer")
    xy = np.vstack([[offset], M, P])  # G = 0, M(k) = 1 + k, P(k) = 1 + n + k
    blocks = [[0, 1 + (k - 1) % n, 1 + n + k, 1 + k] for k in range(n)]
    return Topology.from_blocks(Domain(outer), xy, blocks, p)

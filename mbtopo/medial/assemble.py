"""Turn contracted chains into a MedialGraph, and find the medial loop round every hole."""

from __future__ import annotations

import numpy as np

from .graph import Chains, MedialGraph, Pruned, RawPieces, chain_samples, ranges

__all__ = ["finalize", "hole_loops", "inside_point"]


def finalize(rp: RawPieces, ch: Chains, *, normal_xy: np.ndarray, normal_vertex: np.ndarray,
             normal_segment: np.ndarray, holes: list[np.ndarray], loop_offsets: np.ndarray,
             loop_names: tuple[str, ...], keep_nodes: set[int], tol: float,
             pruned: Pruned | None = None) -> MedialGraph:
    """Renumber the chain end nodes and pack everything into flat arrays."""
    old = np.union1d(ch.nodes.ravel(), np.array(sorted(keep_nodes), dtype=np.int64)).astype(np.int64)
    new = np.zeros(len(rp.node_radius), np.int64)
    new[old] = np.arange(len(old))
    chain_nodes = new[ch.nodes]
    degree = np.bincount(chain_nodes.ravel(), minlength=len(old)).astype(np.int64)
    idx, offs = chain_samples(rp, ch.pieces, ch.reversed, ch.piece_offsets)
    js, poffs = ch.pieces, ch.piece_offsets
    # Touching points of the kept nodes.
    t_take, t_off = ranges(rp.touch_offsets[old], rp.touch_offsets[old + 1] - rp.touch_offsets[old])
    g = MedialGraph(
        node_xy=rp.node_xy[old],
        node_radius=rp.node_radius[old],
        node_degree=degree,
        touch_offsets=t_off,
        touch_xy=rp.touch_xy[t_take],
        touch_site=rp.touch_site[t_take].astype(np.int64),
        chain_nodes=chain_nodes,
        chain_offsets=offs,
        sample_xy=rp.sample_xy[idx],
        sample_radius=rp.sample_radius[idx],
        chain_piece_offsets=poffs,
        piece_kind=rp.piece_kind[js].astype(np.int8),
        piece_sites=rp.piece_sites[js].astype(np.int64),
        normal_xy=normal_xy, normal_vertex=normal_vertex, normal_segment=normal_segment,
        loops=(), loop_offsets=loop_offsets, loop_names=loop_names,
        pruned=pruned if pruned is not None else Pruned.empty(),
    )
    loops = hole_loops(g, holes, tol)
    object.__setattr__(g, "loops", loops)
    return g


def inside_point(hole: np.ndarray) -> np.ndarray:
    """A point strictly inside a clockwise hole: just right of its longest segment's midpoint."""
    d = np.roll(hole, -1, axis=0) - hole
    L = np.hypot(d[:, 0], d[:, 1])
    k = int(np.argmax(L))
    mid = hole[k] + 0.5 * d[k]
    right = np.array([d[k, 1], -d[k, 0]]) / L[k]
    return mid + right * 1e-6 * L[k]


def _contains(poly: np.ndarray, p: np.ndarray) -> bool:
    """Crossing-number point-in-polygon test (doubled edges cancel out)."""
    a, b = poly, np.roll(poly, -1, axis=0)
    up = (a[:, 1] <= p[1]) != (b[:, 1] <= p[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        x = a[:, 0] + (p[1] - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return bool(np.count_nonzero(up & (x > p[0])) % 2)


def hole_loops(g: MedialGraph, holes: list[np.ndarray], tol: float) -> tuple[np.ndarray, ...]:
    """Chains of the bounded face of the (planar) medial graph that contains each hole.

    Faces are traced with the face on the left: from a dart arriving at a node, the next dart
    is the first outgoing one clockwise from the way back.
    """
    if not holes:
        return ()
    nc = g.n_chains
    if nc == 0:
        return tuple(np.zeros(0, np.int64) for _ in holes)
    # Darts: 2c (chain c forward), 2c + 1 (backward). Outgoing angle at the tail: towards the
    # first sample farther than tol from the tail (the chain's far end if none is).
    off = g.chain_offsets
    k = np.arange(len(g.sample_xy))
    chain = np.repeat(np.arange(nc), np.diff(off))
    head = [off[:-1], off[1:] - 1]  # first sample of the forward and the backward dart
    q = np.empty((2, nc), np.int64)
    for b in (0, 1):
        start = g.sample_xy[head[b]]
        far = np.hypot(*(g.sample_xy - start[chain]).T) > tol
        if b == 0:
            q[0] = np.minimum.reduceat(np.where(far, k, off[1:][chain] - 1), off[:-1])
        else:
            q[1] = np.maximum.reduceat(np.where(far, k, off[:-1][chain]), off[:-1])
    tail = g.chain_nodes.ravel()  # dart 2c starts at chain_nodes[c, 0], 2c + 1 at [c, 1]
    src = np.stack(head, axis=1).ravel()
    dst = q.T.ravel()
    ang = np.arctan2(g.sample_xy[dst, 1] - g.sample_xy[src, 1], g.sample_xy[dst, 0] - g.sample_xy[src, 0])
    ring = np.lexsort((ang, tail))  # darts grouped by tail node, counter-clockwise in each group
    rank = np.empty(2 * nc, np.int64)
    rank[ring] = np.arange(2 * nc)
    group_start = np.searchsorted(tail[ring], tail, side="left")
    group_len = np.searchsorted(tail[ring], tail, side="right") - group_start
    twin = np.arange(2 * nc) ^ 1
    # First clockwise from the way back.
    nxt = ring[group_start[twin] + (rank[twin] - group_start[twin] - 1) % group_len[twin]].tolist()
    polys = [g.chain(c)[0] for c in range(nc)]
    seen = [False] * (2 * nc)
    faces: list[tuple[list[int], np.ndarray, float]] = []
    for d0 in range(2 * nc):
        if seen[d0]:
            continue
        cyc, d = [], d0
        while not seen[d]:
            seen[d] = True
            cyc.append(d)
            d = nxt[d]
        pts = np.vstack([polys[d // 2] if d % 2 == 0 else polys[d // 2][::-1] for d in cyc])
        x, y = pts[:, 0], pts[:, 1]
        # Elementwise, not np.dot: BLAS threads on strided views cost up to 20 ms on a busy machine.
        area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
        faces.append((cyc, pts, area))
    result = []
    for hole in holes:
        p = inside_point(hole)
        best: tuple[float, list[int]] | None = None
        for cyc, pts, area in faces:
            if area > 0 and _contains(pts, p) and (best is None or area < best[0]):
                best = (area, cyc)
        if best is None:
            result.append(np.zeros(0, np.int64))
            continue
        darts = set(best[1])
        chains = sorted({d // 2 for d in darts if (d ^ 1) not in darts})
        result.append(np.array(chains, dtype=np.int64))
    return tuple(result)

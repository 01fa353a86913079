"""Turn contracted chains into a MedialGraph, and find the medial loop round every hole."""

from __future__ import annotations

import numpy as np

from .graph import Chains, MedialGraph, Pruned, RawPieces, chain_polyline

__all__ = ["finalize", "hole_loops", "inside_point"]


def finalize(rp: RawPieces, ch: Chains, *, normal_xy: np.ndarray, normal_vertex: np.ndarray,
             normal_segment: np.ndarray, holes: list[np.ndarray], loop_offsets: np.ndarray,
             loop_names: tuple[str, ...], keep_nodes: set[int], tol: float,
             pruned: Pruned | None = None) -> MedialGraph:
    """Renumber the chain end nodes and pack everything into flat arrays."""
    used = sorted({u for pair in ch.nodes for u in pair} | set(keep_nodes))
    new = {u: i for i, u in enumerate(used)}
    old = np.array(used, dtype=np.int64)
    chain_nodes = np.array([[new[a], new[b]] for a, b in ch.nodes], dtype=np.int64).reshape(-1, 2)
    degree = np.bincount(chain_nodes.ravel(), minlength=len(used)).astype(np.int64)
    xs, rs, kinds, sites = [], [], [], []
    offs, poffs = [0], [0]
    for seq in ch.pieces:
        x, r = chain_polyline(rp, seq)
        xs.append(x)
        rs.append(r)
        offs.append(offs[-1] + len(r))
        js = [j for j, _ in seq]
        kinds.append(rp.piece_kind[js])
        sites.append(rp.piece_sites[js])
        poffs.append(poffs[-1] + len(js))
    sample_xy = np.vstack(xs) if xs else np.zeros((0, 2))
    sample_radius = np.concatenate(rs) if rs else np.zeros(0)
    # Touching points of the kept nodes.
    t_xy, t_site, t_off = [], [], [0]
    for u in used:
        a, b = rp.touch_offsets[u], rp.touch_offsets[u + 1]
        t_xy.append(rp.touch_xy[a:b])
        t_site.append(rp.touch_site[a:b])
        t_off.append(t_off[-1] + b - a)
    g = MedialGraph(
        node_xy=rp.node_xy[old] if len(old) else np.zeros((0, 2)),
        node_radius=rp.node_radius[old] if len(old) else np.zeros(0),
        node_degree=degree,
        touch_offsets=np.array(t_off, dtype=np.int64),
        touch_xy=np.vstack(t_xy) if t_xy else np.zeros((0, 2)),
        touch_site=np.concatenate(t_site).astype(np.int64) if t_site else np.zeros(0, np.int64),
        chain_nodes=chain_nodes,
        chain_offsets=np.array(offs, dtype=np.int64),
        sample_xy=sample_xy,
        sample_radius=sample_radius,
        chain_piece_offsets=np.array(poffs, dtype=np.int64),
        piece_kind=np.concatenate(kinds).astype(np.int8) if kinds else np.zeros(0, np.int8),
        piece_sites=np.vstack(sites).astype(np.int64) if sites else np.zeros((0, 2), np.int64),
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
    # Darts: 2c (chain c forward), 2c + 1 (backward). Outgoing angle at the tail.
    tail = np.empty(2 * nc, np.int64)
    ang = np.empty(2 * nc)
    for c in range(nc):
        x, _ = g.chain(c)
        for d, pts in ((2 * c, x), (2 * c + 1, x[::-1])):
            tail[d] = g.chain_nodes[c, 0 if d % 2 == 0 else 1]
            step = np.hypot(*(pts - pts[0]).T)
            far = np.flatnonzero(step > tol)
            q = pts[far[0]] if far.size else pts[-1]
            ang[d] = np.arctan2(q[1] - pts[0, 1], q[0] - pts[0, 0])
    out_at: dict[int, np.ndarray] = {}
    for u in np.unique(tail):
        ds = np.flatnonzero(tail == u)
        out_at[int(u)] = ds[np.argsort(ang[ds])]  # counter-clockwise order
    nxt = np.empty(2 * nc, np.int64)
    for d in range(2 * nc):
        twin = d ^ 1
        ring = out_at[int(tail[twin])]
        pos = int(np.flatnonzero(ring == twin)[0])
        nxt[d] = ring[(pos - 1) % len(ring)]  # first clockwise from the way back
    seen = np.zeros(2 * nc, bool)
    faces: list[tuple[list[int], np.ndarray, float]] = []
    for d0 in range(2 * nc):
        if seen[d0]:
            continue
        cyc, d = [], d0
        while not seen[d]:
            seen[d] = True
            cyc.append(d)
            d = nxt[d]
        pts = np.vstack([g.chain(d // 2)[0] if d % 2 == 0 else g.chain(d // 2)[0][::-1] for d in cyc])
        x, y = pts[:, 0], pts[:, 1]
        area = 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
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

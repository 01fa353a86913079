"""Pure-Python reference of the medial graph contraction (the C++ ``_core.contract_chains``).

Only the tests use it (tests/test_medial_contract.py compares the two on real domains and
random subsets of pieces); ``mbtopo.medial.graph.contract`` calls the C++ version.
"""

from __future__ import annotations

import numpy as np

from .graph import Chains, RawPieces

__all__ = ["contract_reference"]


def contract_reference(rp: RawPieces, alive: np.ndarray) -> Chains:
    """Walk the live pieces into chains between nodes of degree other than 2, in Python."""
    live = np.flatnonzero(alive)
    ends = dict(zip(live.tolist(), rp.piece_nodes[live].tolist()))
    inc: dict[int, list[tuple[int, int]]] = {}
    for j, (u, v) in ends.items():
        inc.setdefault(u, []).append((j, 0))
        inc.setdefault(v, []).append((j, 1))
    degree = {u: len(e) for u, e in inc.items()}
    used: set[int] = set()
    nodes: list[tuple[int, int]] = []
    pieces: list[list[tuple[int, bool]]] = []

    def walk(start: int, j: int, end: int) -> None:
        seq: list[tuple[int, bool]] = []
        while True:
            used.add(j)
            seq.append((j, end == 1))
            v = ends[j][1 - end]
            if degree[v] != 2 or v == start:
                break
            nxt = [(k, e) for k, e in inc[v] if k not in used]
            if not nxt:
                break
            j, end = nxt[0]
        nodes.append((start, v))
        pieces.append(seq)

    order = sorted(inc)
    for u in order:
        if degree[u] == 2:
            continue
        for j, end in inc[u]:
            if j not in used:
                walk(u, j, end)
    for u in order:  # closed loops made only of degree-2 nodes
        for j, end in inc[u]:
            if j not in used:
                walk(u, j, end)
    deg = np.zeros(len(rp.node_radius), np.int64)
    deg[list(degree)] = list(degree.values())
    offsets = np.zeros(len(pieces) + 1, np.int64)
    np.cumsum([len(seq) for seq in pieces], out=offsets[1:])
    return Chains(np.array(nodes, dtype=np.int64).reshape(-1, 2), offsets,
                  np.array([j for seq in pieces for j, _ in seq], dtype=np.int64),
                  np.array([r for seq in pieces for _, r in seq], dtype=bool), deg)

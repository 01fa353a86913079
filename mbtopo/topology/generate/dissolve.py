"""Fewer blocks: dissolve lines of block edges that run through 4-valent vertices (ALGORITHMS.md §4.2 rule 7).

A *line* starts at a boundary vertex where two blocks meet (one interior edge), goes straight
on through interior vertices of valence 4 (leaving each by the edge opposite the one it came
in by) and ends at another such boundary vertex. Removing it merges the two blocks on either
side of each of its edges into one quad; its interior vertices and its two end vertices
disappear (each end lies inside a merged wall side) and no valence elsewhere changes, so the
singularities, and the validity of a conforming all-quad layout, are kept. A line is dissolved
only if every merged block keeps its corners in ``[AUTOTOPO_DISSOLVE_MIN_DEG,
AUTOTOPO_DISSOLVE_MAX_DEG]`` (on the chords of its new sides) and its new sides do not bend
by more than ``AUTOTOPO_DISSOLVE_MAX_KINK_DEG`` where the removed vertices were.
"""

from __future__ import annotations

import numpy as np

from ... import constants

__all__ = ["dissolve_lines"]


def _turn_deg(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> float:
    """Turning angle (degrees, 0 = straight on) of the path p -> q -> r at q."""
    u, v = q - p, r - q
    c = float(np.clip(np.dot(u, v) / max(np.hypot(*u) * np.hypot(*v), 1e-300), -1.0, 1.0))
    return float(np.degrees(np.arccos(c)))


def _corner_deg(prev: np.ndarray, at: np.ndarray, nxt: np.ndarray) -> float:
    """Interior angle (degrees) at ``at`` of a CCW polygon ... prev, at, nxt ..."""
    a, b = nxt - at, prev - at
    return float(np.degrees(np.mod(np.arctan2(a[0] * b[1] - a[1] * b[0], np.dot(a, b)), 2 * np.pi)))


class _Mesh:
    """Adjacency of a quad layout: edge -> blocks, vertex -> neighbours, boundary edges."""

    def __init__(self, blocks: list[list[int]]):
        self.edge_blocks: dict[tuple[int, int], list[int]] = {}
        self.nbr: dict[int, set[int]] = {}
        for b, q in enumerate(blocks):
            for k in range(4):
                u, v = q[k], q[(k + 1) % 4]
                self.edge_blocks.setdefault((min(u, v), max(u, v)), []).append(b)
                self.nbr.setdefault(u, set()).add(v)
                self.nbr.setdefault(v, set()).add(u)
        self.boundary = {v for e, bs in self.edge_blocks.items() if len(bs) == 1 for v in e}

    def blocks_of(self, u: int, v: int) -> list[int]:
        return self.edge_blocks.get((min(u, v), max(u, v)), [])


def _trace(mesh: _Mesh, start: int, protected: set[int]) -> list[int] | None:
    """The line of edges from boundary vertex ``start`` through 4-valent vertices, or None."""
    inner = [w for w in mesh.nbr[start] if len(mesh.blocks_of(start, w)) == 2]
    if len(mesh.nbr[start]) != 3 or len(inner) != 1:
        return None
    path = [start, inner[0]]
    seen = set(path)
    while path[-1] not in mesh.boundary:
        prev, cur = path[-2], path[-1]
        if cur in protected or len(mesh.nbr[cur]) != 4:
            return None
        touching = set(mesh.blocks_of(prev, cur))
        nxt = [w for w in mesh.nbr[cur] if w != prev and not touching & set(mesh.blocks_of(cur, w))]
        if len(nxt) != 1 or nxt[0] in seen:
            return None
        path.append(nxt[0])
        seen.add(nxt[0])
    end = path[-1]
    if end in protected or len(mesh.nbr[end]) != 3 or sum(len(mesh.blocks_of(end, w)) == 2 for w in mesh.nbr[end]) != 1:
        return None
    return path


def _merge(blocks: list[list[int]], mesh: _Mesh, path: list[int]) -> list[tuple[int, int, list[int]]] | None:
    """For each edge of the line: the two blocks it separates and their merged quad (CCW)."""
    out = []
    for a, b in zip(path[:-1], path[1:]):
        bs = mesh.blocks_of(a, b)
        if len(bs) != 2:
            return None
        quads = []
        for blk in bs:
            q = blocks[blk]
            k = q.index(a)
            quads.append(q[k:] + q[:k])  # rotated to start at a
        # L goes a -> b, R goes a -> (its previous corner) b
        lq, rq = (quads[0], quads[1]) if quads[0][1] == b else (quads[1], quads[0])
        if lq[1] != b or rq[3] != b:
            return None
        # L = (a, b, c, d), R = (a, e, f, b): merged = (c, d, e, f)
        c, d = lq[2], lq[3]
        e, f = rq[1], rq[2]
        merged = [c, d, e, f]
        if len(set(merged)) != 4:
            return None
        out.append((bs[0], bs[1], merged))
    return out


def _acceptable(xy: np.ndarray, mesh: _Mesh, path: list[int], merges: list[tuple[int, int, list[int]]]) -> bool:
    """Corner and straightness checks of the merged blocks of one line."""
    lo, hi = constants.AUTOTOPO_DISSOLVE_MIN_DEG, constants.AUTOTOPO_DISSOLVE_MAX_DEG
    for _, _, q in merges:
        for k in range(4):
            ang = _corner_deg(xy[q[k - 1]], xy[q[k]], xy[q[(k + 1) % 4]])
            if not lo <= ang <= hi:
                return False
        # the new sides d-e and f-c (across the line) must not duplicate an existing edge
        c, d, e, f = q
        if e in mesh.nbr[d] or c in mesh.nbr[f]:
            return False
    # the side edges meeting at each removed interior vertex become one side: not too kinked
    for i in range(1, len(path) - 1):
        a = path[i]
        sides = [w for w in mesh.nbr[a] if w not in (path[i - 1], path[i + 1])]
        if len(sides) != 2:
            return False
        if _turn_deg(xy[sides[0]], xy[a], xy[sides[1]]) > constants.AUTOTOPO_DISSOLVE_MAX_KINK_DEG:
            return False
    return True


def dissolve_lines(xy: np.ndarray, blocks: np.ndarray, protected: set[int], min_loop_vertices: int = 4
                   ) -> tuple[np.ndarray, np.ndarray, dict[tuple[int, int], np.ndarray]]:
    """Dissolve lines of block edges while the merged blocks stay good (module docstring).

    Parameters
    ----------
    xy : (nv, 2) vertex coordinates; blocks : (nb, 4) CCW corner ids.
    protected : vertices never removed (loop features, wake vertices).
    min_loop_vertices : a boundary loop keeps at least this many vertices.

    Returns
    -------
    vertices, blocks (renumbered, unused vertices dropped) and the polyline of every interior
    side that now runs through removed vertices (keyed by the new ids, from the first to the
    second), for ``from_blocks(interior_points=...)``: the layout is not moved.

    Examples
    --------
    >>> xy = np.array([[x, y] for y in range(3) for x in range(3)], float)
    >>> blk = np.array([[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6], [4, 5, 8, 7]])
    >>> v, b, _ = dissolve_lines(xy, blk, {0, 2, 6, 8})
    >>> len(b)
    1
    """
    blocks_l = [list(map(int, q)) for q in blocks]
    alive = [True] * len(blocks_l)
    poly: dict[tuple[int, int], np.ndarray] = {}

    def side_poly(u: int, v: int) -> np.ndarray:
        key = (min(u, v), max(u, v))
        pts = poly.get(key, np.array([xy[key[0]], xy[key[1]]]))
        return pts if key[0] == u else pts[::-1]

    while True:
        live = [q for q, ok in zip(blocks_l, alive) if ok]
        ids = [b for b, ok in enumerate(alive) if ok]
        mesh = _Mesh(live)
        loop_of = _boundary_loops(mesh)
        loop_count: dict[int, int] = {}
        for v, l in loop_of.items():
            loop_count[l] = loop_count.get(l, 0) + 1
        used_blocks: set[int] = set()
        changed = False
        cands = []
        for v in sorted(mesh.boundary):
            if v in protected:
                continue
            path = _trace(mesh, v, protected)
            if path is None or path[-1] < v:  # each line once, from its lower end
                continue
            merges = _merge(live, mesh, path)
            if merges is None or not _acceptable(xy, mesh, path, merges):
                continue
            cands.append((-len(path), path, merges))
        cands.sort(key=lambda c: c[0])
        for _, path, merges in cands:
            touched = {ids[b] for m in merges for b in m[:2]}
            # blocks next to the line change too (their sides): keep lines of one round apart
            around = {ids[b] for w in path for u in mesh.nbr[w] for b in mesh.blocks_of(w, u)}
            ends = [loop_of[path[0]], loop_of[path[-1]]]
            if around & used_blocks or any(loop_count[l] - ends.count(l) < min_loop_vertices for l in set(ends)):
                continue
            for l in ends:
                loop_count[l] -= 1
            used_blocks |= around
            for i in range(1, len(path) - 1):
                a = path[i]
                s0, s1 = [w for w in mesh.nbr[a] if w not in (path[i - 1], path[i + 1])]
                joined = np.vstack([side_poly(s0, a), side_poly(a, s1)[1:]])
                key = (min(s0, s1), max(s0, s1))
                poly[key] = joined if key[0] == s0 else joined[::-1]
            for b1, b2, q in merges:
                blocks_l[ids[b1]] = q
                alive[ids[b2]] = False
            changed = True
        if not changed:
            break
    final = [q for q, ok in zip(blocks_l, alive) if ok]
    used = sorted({v for q in final for v in q})
    new = {v: k for k, v in enumerate(used)}
    out_blocks = np.array([[new[v] for v in q] for q in final], dtype=np.int64)
    curves = {}
    for (u, v), pts in poly.items():
        if u in new and v in new and len(pts) > 2:
            curves[(new[u], new[v])] = pts
    return xy[used], out_blocks, curves


def _boundary_loops(mesh: _Mesh) -> dict[int, int]:
    """Boundary vertex -> index of its boundary cycle (connected component of boundary edges)."""
    adj: dict[int, list[int]] = {}
    for (u, v), bs in mesh.edge_blocks.items():
        if len(bs) == 1:
            adj.setdefault(u, []).append(v)
            adj.setdefault(v, []).append(u)
    comp: dict[int, int] = {}
    n = 0
    for v0 in adj:
        if v0 in comp:
            continue
        stack = [v0]
        comp[v0] = n
        n += 1
        while stack:
            u = stack.pop()
            for w in adj[u]:
                if w not in comp:
                    comp[w] = comp[v0]
                    stack.append(w)
    return comp

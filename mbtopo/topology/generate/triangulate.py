"""Constrained triangulation of the domain: Delaunay with wall and wake edges recovered by splitting."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import Delaunay

from ... import constants
from ...errors import TopologyError
from ...geometry.domain import Domain
from ...geometry.validate import point_in_loop
from .steiner import encroaching

__all__ = ["Vertices", "triangulate"]


@dataclass
class Vertices:
    """Triangulation vertices: loop vertices by arclength, wake chains, free interior points."""

    loop_s: list[np.ndarray]
    wakes: list[np.ndarray]
    wake_ends: list[tuple[tuple[int, float] | None, tuple[int, float] | None]]
    steiner: np.ndarray
    extra: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)

    def assemble(self, domain: Domain) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[tuple[int, int]],
                                                 list[tuple[int, int, int]]]:
        """``(xy, loop, s, constraint edges, wall edges (a, b, loop))``."""
        xy, vl, vs = [], [], []
        walls: list[tuple[int, int, int]] = []
        cons: list[tuple[int, int]] = []
        index: dict[tuple[int, float], int] = {}
        for li, ss in enumerate(self.loop_s):
            lp = domain.loops[li]
            first = len(xy)
            for s in ss:
                index[(li, float(s))] = len(xy)
                xy.append(lp.point_at(float(s)))
                vl.append(li)
                vs.append(float(s))
            n = len(ss)
            for k in range(n):
                a, b = first + k, first + (k + 1) % n
                cons.append((a, b))
                walls.append((a, b, li))
        for chain, (e0, e1) in zip(self.wakes, self.wake_ends):
            ids = []
            for j, q in enumerate(chain):
                key = e0 if j == 0 else (e1 if j == len(chain) - 1 else None)
                if key is not None and (key[0], float(key[1])) in index:
                    ids.append(index[(key[0], float(key[1]))])
                    continue
                ids.append(len(xy))
                xy.append(q)
                vl.append(-1)
                vs.append(np.nan)
            cons.extend(zip(ids[:-1], ids[1:]))
        # a ring point that is also a wake point (an O-layer's trailing-edge point) is one vertex
        chain_at = {(float(xy[i][0]), float(xy[i][1])): i for i in range(len(xy)) if vl[i] == -1}
        for ring, _ in self.extra:
            ids = []
            for q in ring:
                key = (float(q[0]), float(q[1]))
                if key in chain_at:
                    ids.append(chain_at[key])
                    continue
                ids.append(len(xy))
                xy.append(q)
                vl.append(-1)
                vs.append(np.nan)
            n = len(ring)
            cons.extend((ids[k], ids[(k + 1) % n]) for k in range(n))
        for q in self.steiner:
            xy.append(q)
            vl.append(-1)
            vs.append(np.nan)
        return np.array(xy), np.array(vl), np.array(vs), cons, walls


def _edge_set(simplices: np.ndarray) -> set[tuple[int, int]]:
    e = np.vstack([simplices[:, [0, 1]], simplices[:, [1, 2]], simplices[:, [2, 0]]])
    e.sort(axis=1)
    return set(map(tuple, e.tolist()))


def triangulate(domain: Domain, verts: Vertices, holes: list[np.ndarray] | None = None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, set[tuple[int, int]]]:
    """Triangles inside the domain that keep every wall and wake edge.

    A missing constraint edge is split at its (arc) midpoint and interior points inside its
    diametral circle are dropped, for at most ``AUTOTOPO_RECOVERY_ROUNDS`` rounds.

    Returns
    -------
    xy, vertex_loop, vertex_s, triangles (CCW), constraint edge set (sorted pairs)

    Raises
    ------
    TopologyError
        A wall or wake edge could not be recovered (names the loop and the place).
    """
    for _ in range(constants.AUTOTOPO_RECOVERY_ROUNDS):
        xy, vl, vs, cons, walls = verts.assemble(domain)
        try:
            dt = Delaunay(xy)
        except Exception as exc:  # qhull errors
            raise TopologyError(f"automatic topology: Delaunay triangulation failed ({exc})") from exc
        tri = dt.simplices
        have = _edge_set(tri)
        missing = [(a, b) for a, b in cons if (min(a, b), max(a, b)) not in have]
        if not missing:
            break
        _refuse_dropped_ends(domain, xy, vl, dt.coplanar, missing)
        new_a, new_b = [], []
        wall_of = {(a, b): li for a, b, li in walls}
        for li in range(len(verts.loop_s)):
            ss = verts.loop_s[li]
            add = []
            lp = domain.loops[li]
            for (a, b) in missing:
                if (a, b) in wall_of and wall_of[(a, b)] == li:
                    d = lp.arc_length(vs[a], vs[b])
                    add.append(float(np.mod(vs[a] + 0.5 * d, lp.length)))
                    new_a.append(xy[a])
                    new_b.append(xy[b])
            if add:
                verts.loop_s[li] = np.unique(np.concatenate([ss, add]))
        for w, chain in enumerate(verts.wakes):
            out = [chain[0]]
            for j in range(1, len(chain)):
                q0, q1 = chain[j - 1], chain[j]
                if _is_missing_segment(xy, missing, q0, q1):
                    out.append(0.5 * (q0 + q1))
                    new_a.append(q0)
                    new_b.append(q1)
                out.append(q1)
            verts.wakes[w] = np.array(out)
        for r, (ring, tag) in enumerate(verts.extra):
            n = len(ring)
            out = []
            for j in range(n):
                q0, q1 = ring[j], ring[(j + 1) % n]
                out.append(q0)
                if _is_missing_segment(xy, missing, q0, q1):
                    out.append(0.5 * (q0 + q1))
                    new_a.append(q0)
                    new_b.append(q1)
            verts.extra[r] = (np.array(out), tag)
        if new_a and len(verts.steiner):
            bad = encroaching(verts.steiner, np.array(new_a), np.array(new_b), 1.1)
            verts.steiner = verts.steiner[~bad]
    else:
        a, b = missing[0]
        where = f"loop {domain.loops[vl[a]].name!r}" if vl[a] >= 0 else "a wake or layer line"
        raise TopologyError(f"automatic topology: could not recover the edge from {xy[a].round(6).tolist()} "
                            f"to {xy[b].round(6).tolist()} on {where} after "
                            f"{constants.AUTOTOPO_RECOVERY_ROUNDS} rounds of splitting")
    # classify by the polygons of the placed wall vertices (the recovered constraint edges),
    # not by the loops' own points: a wall chord cuts off a sliver of a curved loop, and a thin
    # triangle on the chord can have its centroid inside that sliver (a gap in the topology)
    cen = xy[tri].mean(axis=1)
    keep = _inside_polygons(cen, [xy[vl == li] for li in range(len(verts.loop_s))], holes)
    tri = tri[keep]
    p = xy[tri]
    area = (p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0])
    tri = np.where((area < 0)[:, None], tri[:, [0, 2, 1]], tri)
    cset = {(min(a, b), max(a, b)) for a, b in cons}
    return xy, vl, vs, tri, cset


def _refuse_dropped_ends(domain: Domain, xy: np.ndarray, vl: np.ndarray, coplanar: np.ndarray,
                         missing: list[tuple[int, int]]) -> None:
    """A missing edge with an end Qhull left out (too close to another point) is never recovered:
    splitting it only adds points as close, doubling each round (UIUC rhodesg34r hung)."""
    dropped = {int(i): int(v) for i, _, v in coplanar}
    for a, b in missing:
        for q in (a, b):
            if q in dropped:
                v = dropped[q]
                where = f"loop {domain.loops[vl[q]].name!r}" if vl[q] >= 0 else "a wake or layer line"
                other = xy[b if q == a else a]
                raise TopologyError(
                    f"automatic topology: the point {xy[q].round(9).tolist()} on {where} is "
                    f"{float(np.hypot(*(xy[q] - xy[v]))):.3g} from the point {xy[v].round(9).tolist()}, too close "
                    f"for the triangulation (Qhull left it out), so the edge to {other.round(9).tolist()} "
                    f"cannot be recovered")


def _inside_polygons(q: np.ndarray, polys: list[np.ndarray], holes: list[np.ndarray] | None) -> np.ndarray:
    """Inside ``polys[0]`` (the outer loop's vertices) and outside the elements' (or ``holes``)."""
    ok = point_in_loop(q, polys[0])
    for h in (holes if holes is not None else polys[1:]):
        ok &= ~point_in_loop(q, h)
    return ok


def _is_missing_segment(xy: np.ndarray, missing: list[tuple[int, int]], q0: np.ndarray, q1: np.ndarray) -> bool:
    for a, b in missing:
        if (np.array_equal(xy[a], q0) and np.array_equal(xy[b], q1)) or \
           (np.array_equal(xy[a], q1) and np.array_equal(xy[b], q0)):
            return True
    return False

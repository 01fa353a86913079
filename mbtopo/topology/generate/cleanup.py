"""Fewer blocks and singular vertices: valence clean-up of a quad block layout.

The operations of the quad-meshing literature (e.g. Kinney, "Cleanup of all-quadrilateral
meshes", 1997; Verma & Tautges 2011; Docampo-Sanchez & Haimes 2019), applied to the block
layout before it becomes a :class:`~mbtopo.topology.Topology` (straight block sides):

- **doublet removal**: a free vertex of valence 2 is removed and its two blocks become one;
- **diamond collapse**: a block whose two opposite corners are 3-valent free vertices is
  collapsed along that diagonal, the two vertices becoming one 4-valent vertex (one block fewer);
  a 3-valent free corner may also be collapsed onto a fixed opposite corner, which stays put;
- **edge swap**: the edge between two blocks is replaced by one of the other two diagonals of
  their hexagon (two ends lose an edge, two hexagon corners gain one).

Each operation is taken only if it lowers the *irregularity* ``sum |valence - ideal|`` over the
vertices it touches (ties broken by the sum of squares): ideal is 4 at an interior vertex and
``max(1, round(angle / 90)) + 1`` at a boundary vertex whose blocks' corners sum to ``angle``
(a straight wall 3, a right-angle corner 2), and only if every new or moved block is strictly
convex with corners in ``[AUTOTOPO_CLEANUP_MIN_DEG, AUTOTOPO_CLEANUP_MAX_DEG]``. Boundary edges
and edges between two fixed vertices (wake lines) are never removed, and fixed vertices (walls,
far field, features, wakes) never move, so the boundary discretisation is the generator's.

Two more moves get past local minima: an edge swap that keeps the irregularity is kept if an
operation next to it then lowers it (one step of lookahead), and (with ``neutral=True``,
``generate(cleanup="blocks")``) a diamond collapse that keeps it (two 3-valent vertices moved
onto the block's other two corners, one block fewer) is taken after the operations that lower
it, if the changed blocks keep their corners in ``[AUTOTOPO_CLEANUP_NEUTRAL_MIN_DEG,
AUTOTOPO_CLEANUP_NEUTRAL_MAX_DEG]``: the moved 3-valent vertices then meet 5-valent ones and
cancel. Between passes the layout is smoothed
(Laplacian), up to ``AUTOTOPO_CLEANUP_SMOOTH_PASSES`` times, so that an operation refused for
its corners is tried again.
"""

from __future__ import annotations

import math

import numpy as np

from ... import constants
from .smooth import smooth_vertices

__all__ = ["boundary_vertices", "cleanup_layout"]


def _quad_angles(xy: np.ndarray, q: list[int]) -> list[float]:
    """Interior corner angles (degrees, CCW, in [0, 360)) of the polygon ``q`` on straight sides.

    Plain floats: called for a few quads at a time, where numpy's overhead would dominate.
    """
    pts = [(float(xy[v, 0]), float(xy[v, 1])) for v in q]
    out = []
    for k in range(4):
        (x0, y0), (x1, y1), (x2, y2) = pts[k - 1], pts[k], pts[(k + 1) % 4]
        ax, ay, bx, by = x2 - x1, y2 - y1, x0 - x1, y0 - y1
        out.append(math.degrees(math.atan2(ax * by - ay * bx, ax * bx + ay * by)) % 360.0)
    return out


def boundary_vertices(blocks: np.ndarray) -> set[int]:
    """Vertices on block sides that only one block has (the layout's boundary).

    >>> sorted(boundary_vertices(np.array([[0, 1, 4, 3], [1, 2, 5, 4]])))
    [0, 1, 2, 3, 4, 5]
    """
    e = np.sort(np.vstack([blocks[:, [k, (k + 1) % 4]] for k in range(4)]), axis=1)
    u, c = np.unique(e, axis=0, return_counts=True)
    return set(u[c == 1].ravel().tolist())


class _Layout:
    """A mutable quad layout: blocks (CCW corner lists, ``None`` once removed) and their incidence."""

    def __init__(self, xy: np.ndarray, blocks: np.ndarray, fixed: set[int]):
        self.xy = np.array(xy, dtype=np.float64)
        self.blocks: list[list[int] | None] = [list(map(int, q)) for q in blocks]
        self.vblocks: dict[int, set[int]] = {}
        self._nbrs: dict[int, set[int]] = {}  # cache of nbrs(v), dropped for the vertices replace() touches
        for b, q in enumerate(self.blocks):
            for v in q:
                self.vblocks.setdefault(v, set()).add(b)
        self.boundary = boundary_vertices(np.asarray(blocks))
        self.fixed = set(fixed) | self.boundary
        self.ideal = {v: 4 for v in self.vblocks}
        for v in self.boundary:
            angle = sum(self.corner(b, v) for b in self.vblocks[v])
            self.ideal[v] = max(1, int(round(angle / 90.0))) + 1

    def corner(self, b: int, v: int) -> float:
        """Corner angle (degrees) of block ``b`` at its vertex ``v``."""
        q = self.blocks[b]
        assert q is not None
        return _quad_angles(self.xy, q)[q.index(v)]

    def nbrs(self, v: int, quads: list[list[int]] | None = None) -> set[int]:
        """Edge neighbours of ``v`` in ``quads`` (default: the blocks at ``v`` now)."""
        if quads is None and v in self._nbrs:
            return self._nbrs[v]
        out: set[int] = set()
        for q in [self.blocks[b] for b in self.vblocks[v]] if quads is None else quads:
            k = q.index(v)  # type: ignore[union-attr]
            out.add(q[k - 1])  # type: ignore[index]
            out.add(q[(k + 1) % 4])  # type: ignore[index]
        if quads is None:
            self._nbrs[v] = out
        return out

    def edge_blocks(self, u: int, v: int) -> list[int]:
        """Blocks with ``u-v`` as a side."""
        out = []
        for b in self.vblocks[u] & self.vblocks[v]:
            q = self.blocks[b]
            k = q.index(u)
            if v in (q[k - 1], q[(k + 1) % 4]):
                out.append(b)
        return out

    def cost(self, v: int, valence: int) -> tuple[int, int]:
        d = valence - self.ideal[v]
        return abs(d), d * d

    def gain(self, valences: dict[int, int | None]) -> tuple[int, int]:
        """Change of (irregularity, sum of squares) if the vertices of ``valences`` get those
        valences (``None``: the vertex disappears, its cost after is 0)."""
        d_abs = d_sq = 0
        for v, val in valences.items():
            before = self.cost(v, len(self.nbrs(v)))
            after = (0, 0) if val is None else self.cost(v, val)
            d_abs += after[0] - before[0]
            d_sq += after[1] - before[1]
        return d_abs, d_sq

    def good(self, quads: list[list[int]], xy: np.ndarray | None = None, strict: bool = False) -> bool:
        """Every quad strictly convex, CCW, corners within the clean-up bounds (``strict``: the
        narrower bounds of a collapse that does not lower the irregularity)."""
        pts = self.xy if xy is None else xy
        lo, hi = constants.AUTOTOPO_CLEANUP_MIN_DEG, constants.AUTOTOPO_CLEANUP_MAX_DEG
        if strict:
            lo, hi = constants.AUTOTOPO_CLEANUP_NEUTRAL_MIN_DEG, constants.AUTOTOPO_CLEANUP_NEUTRAL_MAX_DEG
        for q in quads:
            if len(set(q)) != 4:
                return False
            a = _quad_angles(pts, q)
            if min(a) < lo or max(a) > hi or abs(sum(a) - 360.0) > 1e-6:
                return False
        return True

    def replace(self, remove: list[int], add: list[list[int]]) -> list[int]:
        """Remove blocks ``remove``, add ``add``; returns the ids of the added blocks."""
        emptied = set()
        for b in remove:
            for v in self.blocks[b]:  # type: ignore[union-attr]
                self.vblocks[v].discard(b)
                emptied.add(v)
                self._nbrs.pop(v, None)
            self.blocks[b] = None
        for q in add:
            self.blocks.append(q)
            for v in q:
                self.vblocks.setdefault(v, set()).add(len(self.blocks) - 1)
                self._nbrs.pop(v, None)
        for v in emptied:
            if not self.vblocks[v]:
                del self.vblocks[v]
        return list(range(len(self.blocks) - len(add), len(self.blocks)))


Gain = tuple[int, int]


def _better(g: Gain, offset: Gain = (0, 0)) -> bool:
    """``g + offset`` lowers the irregularity, or keeps it and lowers the sum of squares."""
    a, b = g[0] + offset[0], g[1] + offset[1]
    return a < 0 or (a == 0 and b < 0)


def _rotated(q: list[int], v: int) -> list[int]:
    k = q.index(v)
    return q[k:] + q[:k]


def _doublet(lay: _Layout, v: int, offset: Gain = (0, 0)) -> Gain | None:
    """Remove the free 2-valent vertex ``v`` (its two blocks merged) if the merged block is good."""
    bs = sorted(lay.vblocks.get(v, ()))
    if v in lay.fixed or len(bs) != 2 or len(lay.nbrs(v)) != 2:
        return None
    q1, q2 = _rotated(lay.blocks[bs[0]], v), _rotated(lay.blocks[bs[1]], v)  # type: ignore[arg-type]
    # q1 = (v, a, c, b), q2 = (v, b, d, a): merged (a, c, b, d)
    if q1[3] != q2[1] or q1[1] != q2[3]:
        return None
    merged = [q1[1], q1[2], q1[3], q2[2]]
    g = lay.gain({v: None, q1[1]: len(lay.nbrs(q1[1])) - 1, q1[3]: len(lay.nbrs(q1[3])) - 1})
    if not lay.good([merged]) or not _better(g, offset):
        return None
    lay.replace(bs, [merged])
    return g


def _diamond(lay: _Layout, b: int, offset: Gain = (0, 0), neutral: bool = False) -> Gain | None:
    """Collapse block ``b`` along a diagonal joining a 3-valent free corner to its opposite corner.

    Only if that lowers the irregularity, or with ``neutral`` if it keeps it (and the sum of
    squares) and the changed blocks keep their corners in the narrower neutral bounds.
    """
    q = lay.blocks[b]
    if q is None:
        return None
    for k in range(2):
        a, c = q[k], q[k + 2]
        if a in lay.fixed and c in lay.fixed:
            continue
        na, nc = lay.nbrs(a), lay.nbrs(c)
        if c in lay.fixed:
            a, c, na, nc = c, a, nc, na  # a stays (a fixed one never moves); c goes
        if len(nc) != 3 and len(na) != 3:
            continue
        if c in na or len(na & nc) != 2 or len(lay.vblocks[a] & lay.vblocks[c]) != 1:
            continue  # an edge a-c, or a shared neighbour besides b and d, would make a double edge
        others = sorted((lay.vblocks[a] | lay.vblocks[c]) - {b})
        new = [[a if v == c else v for v in lay.blocks[o]] for o in others]  # type: ignore[union-attr]
        # c goes; a takes its edges but the two to b and d; b and d lose one each
        g = lay.gain({c: None, a: len(na) + len(nc) - 2,
                      **{w: len(lay.nbrs(w)) - 1 for w in q if w not in (a, c)}})
        strict = not _better(g, offset)
        if strict and not (neutral and g[0] + offset[0] <= 0 and g[1] + offset[1] <= 0):
            continue
        moved = a not in lay.fixed
        changed = new if moved else [n for n, o in zip(new, others) if c in lay.blocks[o]]  # type: ignore[operator]
        # the corners at the kept vertex must fill its full angle: 360 inside, the wall's angle on it
        full = sum(lay.corner(o, a) for o in lay.vblocks[a]) if a in lay.boundary else 360.0
        around = sorted(lay.nbrs(a, new))
        spots = [lay.xy[around].mean(axis=0), 0.5 * (lay.xy[a] + lay.xy[c]), lay.xy[a], lay.xy[c]] if moved else [lay.xy[a]]
        for pos in spots:
            xy = lay.xy.copy()
            xy[a] = pos
            if lay.good(changed, xy, strict) and abs(sum(_quad_angles(xy, n)[n.index(a)] for n in new) - full) < 1e-6:
                lay.xy[a] = pos
                lay.replace([b, *others], new)
                return g
    return None


def _swaps(lay: _Layout, u: int, v: int) -> list[tuple[Gain, list[int], list[list[int]]]]:
    """The edge swaps of ``u-v`` that do not raise the irregularity and whose blocks are good:
    (gain, the two blocks, the two new blocks), best first."""
    if u in lay.fixed and v in lay.fixed:
        return []  # a boundary edge, a wake edge or a block across a gap: kept
    bs = lay.edge_blocks(u, v)
    if len(bs) != 2:
        return []
    q1, q2 = _rotated(lay.blocks[bs[0]], u), _rotated(lay.blocks[bs[1]], u)  # type: ignore[arg-type]
    if q1[1] != v:
        q1, q2 = q2, q1
    if q1[1] != v or q2[3] != v:
        return []
    # q1 = (u, v, p1, p2), q2 = (u, r1, r2, v): the hexagon (v, p1, p2, u, r1, r2), CCW
    h = [v, q1[2], q1[3], u, q2[1], q2[2]]
    out = []
    for i in (1, 2):
        s, t = h[i], h[i + 3]
        if s == t or t in lay.nbrs(s):
            continue
        new = [[h[i], h[i + 1], h[i + 2], h[i + 3]], [h[i + 3], h[(i + 4) % 6], h[(i + 5) % 6], h[i]]]
        g = lay.gain({u: len(lay.nbrs(u)) - 1, v: len(lay.nbrs(v)) - 1, s: len(lay.nbrs(s)) + 1, t: len(lay.nbrs(t)) + 1})
        if g[0] <= 0 and lay.good(new):  # a swap that raises the irregularity is never taken
            out.append((g, bs, new))
    return sorted(out, key=lambda z: z[0])


def _swap(lay: _Layout, u: int, v: int, offset: Gain = (0, 0)) -> Gain | None:
    """Replace the edge ``u-v`` by the better of the other two diagonals of its blocks' hexagon."""
    for g, bs, new in _swaps(lay, u, v)[:1]:
        if _better(g, offset):
            lay.replace(bs, new)
            return g
    return None


def _swap_then(lay: _Layout, u: int, v: int) -> Gain | None:
    """A swap that keeps the irregularity, kept only if an operation next to it then lowers it."""
    for i in range(2):
        cands = _swaps(lay, u, v)
        if i >= len(cands) or cands[i][0][0] != 0:
            continue
        g, bs, new = cands[i]
        old = [lay.blocks[b] for b in bs]
        ids = lay.replace(bs, new)
        near = {w for q in new for w in q}
        for w in sorted(near):
            for op, args in [(_doublet, (w,))] + [(_diamond, (b,)) for b in sorted(lay.vblocks.get(w, ()))] + \
                    [(_swap, (w, x)) for x in sorted(lay.nbrs(w)) if w in lay.vblocks]:
                if w not in lay.vblocks:
                    break
                g2 = op(lay, *args, offset=g)  # type: ignore[operator]
                if g2 is not None:
                    return g[0] + g2[0], g[1] + g2[1]
        lay.replace(ids, old)  # type: ignore[arg-type]
    return None


def cleanup_layout(xy: np.ndarray, blocks: np.ndarray, fixed: set[int], max_rounds: int = 50,
                   lookahead: bool = True, neutral: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Doublet removal, diamond collapse and edge swaps while they lower the irregularity.

    Parameters
    ----------
    xy : (nv, 2) vertex coordinates; blocks : (nb, 4) CCW corner ids.
    fixed : vertices that never move or disappear (features, wake vertices); the vertices on
        the layout's boundary are added.
    max_rounds : sweeps over all blocks and edges at most.
    lookahead : also swaps that keep the irregularity when an operation next to them lowers it.
    neutral : also diamond collapses that keep it (one block fewer each).

    Returns
    -------
    vertices, blocks (renumbered, removed vertices dropped) and, per old vertex, its new id
    (-1 for a removed one).

    Examples
    --------
    A unit square cut in two blocks through a free vertex ``4`` of valence 2 (a doublet): the
    vertex is removed and the square is one block again.

    >>> xy = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.6, 0.4]])
    >>> v, b, new = cleanup_layout(xy, np.array([[4, 0, 1, 2], [4, 2, 3, 0]]), set())
    >>> b.tolist(), new.tolist()
    ([[0, 1, 2, 3]], [0, 1, 2, 3, -1])
    """
    lay = _Layout(xy, blocks, fixed)
    for sweep in range(constants.AUTOTOPO_CLEANUP_SMOOTH_PASSES + 1):
        if sweep:  # smoothing moves vertices away from the bounds that blocked operations
            live = np.array([q for q in lay.blocks if q is not None], dtype=np.int64)
            mask = np.ones(len(lay.xy), dtype=bool)
            mask[[v for v in lay.vblocks if v not in lay.fixed]] = False
            lay.xy = smooth_vertices(lay.xy, live, mask)
        total = 0
        for _ in range(max_rounds):
            changed = 0
            for v in sorted(lay.vblocks):
                if v in lay.vblocks:
                    changed += _doublet(lay, v) is not None
            for b in range(len(lay.blocks)):
                if lay.blocks[b] is not None:
                    changed += _diamond(lay, b) is not None
            edges = sorted({(min(q[k], q[(k + 1) % 4]), max(q[k], q[(k + 1) % 4]))
                            for q in lay.blocks if q is not None for k in range(4)})
            for u, v in edges:
                if u in lay.vblocks and v in lay.vblocks and v in lay.nbrs(u):
                    changed += _swap(lay, u, v) is not None
            if not changed and lookahead:
                for u, v in edges:
                    if u in lay.vblocks and v in lay.vblocks and v in lay.nbrs(u):
                        changed += _swap_then(lay, u, v) is not None
            if neutral:  # one block fewer, same irregularity: after the operations that lower it
                for b in range(len(lay.blocks)):
                    changed += _diamond(lay, b, neutral=True) is not None
            total += changed
            if not changed:
                break
        if sweep and not total:
            break
    final = [q for q in lay.blocks if q is not None]
    used = sorted({v for q in final for v in q})
    new = np.full(len(xy), -1, dtype=np.int64)
    new[used] = np.arange(len(used))
    return lay.xy[used], np.array([[new[v] for v in q] for q in final], dtype=np.int64).reshape(-1, 4), new

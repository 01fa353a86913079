"""Topology: vertices, curves (polylines of p points) and quad blocks with oriented sides.

The object is immutable. Its structure (which curve joins which vertices, which block uses
which curve and how) is held in a shared :class:`_Structure`, so that :meth:`Topology.with_points`
(called by optimisers at every accepted step) costs one array copy and shares every derived
table, which is computed once and cached.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .. import constants
from ..errors import TopologyError
from ..geometry.domain import Domain

if TYPE_CHECKING:  # pragma: no cover
    import os

__all__ = ["Topology", "CurveKind"]

CurveKind = Literal["interior", "exterior"]


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


class _UnionFind:
    """Minimal union-find over ``n`` items with path halving."""

    def __init__(self, n: int) -> None:
        self.parent = list(range(n))

    def find(self, i: int) -> int:
        par = self.parent
        while par[i] != i:
            par[i] = par[par[i]]
            i = par[i]
        return i

    def union(self, i: int, j: int) -> None:
        ri, rj = self.find(i), self.find(j)
        if ri != rj:
            self.parent[max(ri, rj)] = min(ri, rj)


class _Structure:
    """The connectivity of a topology (everything except the free point coordinates).

    Derived tables are cached properties; instances are shared between topologies that differ
    only in their interior curve points.
    """

    def __init__(self, curve_ends: np.ndarray, curve_interior: np.ndarray, curve_loop: np.ndarray,
                 curve_s: np.ndarray, blocks: np.ndarray, block_sides: np.ndarray,
                 vertex_fixed: np.ndarray, vertex_loop: np.ndarray, vertex_s: np.ndarray) -> None:
        self.curve_ends = _readonly(curve_ends.astype(np.int64))
        self.curve_interior = _readonly(curve_interior.astype(bool))
        self.curve_loop = _readonly(curve_loop.astype(np.int64))
        self.curve_s = _readonly(curve_s.astype(np.float64))
        self.blocks = _readonly(blocks.astype(np.int64))
        self.block_sides = _readonly(block_sides.astype(np.int64))
        self.vertex_fixed = _readonly(vertex_fixed.astype(bool))
        self.vertex_loop = _readonly(vertex_loop.astype(np.int64))
        self.vertex_s = _readonly(vertex_s.astype(np.float64))

    @property
    def nv(self) -> int:
        return len(self.vertex_fixed)

    @property
    def nc(self) -> int:
        return len(self.curve_ends)

    @property
    def nb(self) -> int:
        return len(self.blocks)

    @functools.cached_property
    def curve_uses(self) -> tuple[tuple[tuple[int, int], ...], ...]:
        uses: list[list[tuple[int, int]]] = [[] for _ in range(self.nc)]
        for b in range(self.nb):
            for s in range(4):
                uses[int(self.block_sides[b, s, 0])].append((b, s))
        return tuple(tuple(u) for u in uses)

    @functools.cached_property
    def vertex_valence(self) -> np.ndarray:
        d = np.zeros(self.nv, dtype=np.int64)
        np.add.at(d, self.curve_ends.ravel(), 1)
        return _readonly(d)

    @functools.cached_property
    def vertex_corner_count(self) -> np.ndarray:
        k = np.zeros(self.nv, dtype=np.int64)
        np.add.at(k, self.blocks.ravel(), 1)
        return _readonly(k)

    @functools.cached_property
    def opposite(self) -> np.ndarray:
        return _readonly(self.block_sides[:, [2, 3, 0, 1], :])

    @functools.cached_property
    def chord_of_side(self) -> np.ndarray:
        uf = _UnionFind(4 * self.nb)
        for b in range(self.nb):
            uf.union(4 * b, 4 * b + 2)
            uf.union(4 * b + 1, 4 * b + 3)
        for uses in self.curve_uses:
            for b, s in uses[1:]:
                uf.union(4 * uses[0][0] + uses[0][1], 4 * b + s)
        roots = np.array([uf.find(i) for i in range(4 * self.nb)], dtype=np.int64)
        _, labels = np.unique(roots, return_inverse=True)
        return _readonly(labels.reshape(self.nb, 4).astype(np.int64))


class Topology:
    """A multiblock block topology on a :class:`~mbtopo.geometry.Domain`.

    Build one with :meth:`from_blocks` (from vertex coordinates and block corners) or
    :func:`mbtopo.topology.load`; the constructor takes the full, already consistent tables and
    only checks their structure (shapes, ids, that every side's curve joins that side's
    corners and that curve ends equal the vertex coordinates). Geometric validity (positive
    areas, no crossings, tiling, Euler identity) is checked by :meth:`validate`.

    Parameters
    ----------
    domain : Domain
        The geometry.
    vertices : array_like, shape (nv, 2)
        Vertex coordinates.
    vertex_loop : array_like of int, shape (nv,)
        Index (into ``domain.loops``) of the loop each vertex lies on, ``-1`` for none.
    vertex_s : array_like, shape (nv,)
        Arclength parameter of each on-loop vertex on its loop (``nan`` for the others).
    curve_points : array_like, shape (nc, p, 2)
        Curve ``i`` from its first vertex to its second.
    curve_ends : array_like of int, shape (nc, 2)
    curve_loop : array_like of int, shape (nc,)
        Loop index of each exterior curve, ``-1`` for interior curves.
    curve_s : array_like, shape (nc, 2)
        ``(s0, s1)`` of each exterior curve: the arc runs from ``s0`` forward (in the loop
        direction) to ``s1``; ``s0 == s1`` is the whole loop. ``nan`` for interior curves.
    blocks : array_like of int, shape (nb, 4)
        Corner vertex ids, counter-clockwise.
    block_sides : array_like of int, shape (nb, 4, 2)
        ``(curve id, reversed)`` per side; side ``s`` runs corner ``s`` to corner ``s+1``.

    Raises
    ------
    TopologyError
        Inconsistent tables, naming the block, side, curve or vertex.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> t = two_block_shape(p=5)
    >>> t.n_blocks, t.n_curves, t.n_vertices, t.p
    (2, 7, 6, 5)
    >>> t.curve_kind(t.block_sides(0)[1][0])
    'interior'
    """

    def __init__(self, domain: Domain, vertices: Any, vertex_loop: Any, vertex_s: Any,
                 curve_points: Any, curve_ends: Any, curve_loop: Any, curve_s: Any,
                 blocks: Any, block_sides: Any) -> None:
        def arr(x: Any, dtype: Any, shape: tuple[int | None, ...], name: str) -> np.ndarray:
            try:
                a = np.array(x, dtype=dtype)
            except (TypeError, ValueError) as exc:
                raise TopologyError(f"{name}: not a numeric array ({exc})") from exc
            if a.ndim != len(shape) or any(w is not None and a.shape[k] != w for k, w in enumerate(shape)):
                want = "(" + ", ".join("n" if w is None else str(w) for w in shape) + ")"
                raise TopologyError(f"{name}: expected shape {want}, got {a.shape}")
            return a

        if not isinstance(domain, Domain):
            raise TopologyError(f"domain must be a mbtopo.geometry.Domain, not {type(domain).__name__}")
        xy = arr(vertices, np.float64, (None, 2), "vertices")
        nv = len(xy)
        vloop = arr(vertex_loop, np.int64, (nv,), "vertex_loop")
        vs = arr(vertex_s, np.float64, (nv,), "vertex_s")
        pts = arr(curve_points, np.float64, (None, None, 2), "curve_points")
        nc, p = pts.shape[0], pts.shape[1]
        ends = arr(curve_ends, np.int64, (nc, 2), "curve_ends")
        cloop = arr(curve_loop, np.int64, (nc,), "curve_loop")
        cs = arr(curve_s, np.float64, (nc, 2), "curve_s")
        blk = arr(blocks, np.int64, (None, 4), "blocks")
        nb = len(blk)
        sides = arr(block_sides, np.int64, (nb, 4, 2), "block_sides")
        nloops = len(domain.loops)
        if p < 2:
            raise TopologyError(f"curves need at least p = 2 points, got p = {p}")
        if nb == 0:
            raise TopologyError("a topology needs at least one block")
        if not np.isfinite(xy).all():
            raise TopologyError(f"vertex {int(np.flatnonzero(~np.isfinite(xy).all(axis=1))[0])}: coordinates not finite")
        if not np.isfinite(pts).all():
            bad = int(np.flatnonzero(~np.isfinite(pts).all(axis=(1, 2)))[0])
            raise TopologyError(f"curve {bad}: points not finite")
        big = constants.MAX_COORDINATE
        if (np.abs(xy) > big).any():
            raise TopologyError(f"vertex {int(np.flatnonzero((np.abs(xy) > big).any(axis=1))[0])}: coordinate "
                                f"beyond constants.MAX_COORDINATE = {big:g}")
        if (np.abs(pts) > big).any():
            raise TopologyError(f"curve {int(np.flatnonzero((np.abs(pts) > big).any(axis=(1, 2)))[0])}: a point "
                                f"beyond constants.MAX_COORDINATE = {big:g}")
        for v in np.flatnonzero((vloop < -1) | (vloop >= nloops)):
            raise TopologyError(f"vertex {v}: loop index {vloop[v]} out of range (domain has {nloops} loops)")
        on_tol = constants.ON_LOOP_REL * domain.diagonal
        for v in np.flatnonzero(vloop >= 0):
            lp = domain.loops[vloop[v]]
            if not (np.isfinite(vs[v]) and 0.0 <= vs[v] < lp.length):
                raise TopologyError(f"vertex {v}: arclength {float(vs[v])!r} is not in [0, {lp.length!r}) of "
                                    f"loop {lp.name!r}")
            off = float(np.hypot(*(lp.point_at(vs[v]) - xy[v])))
            if off > on_tol:
                raise TopologyError(f"vertex {v}: lies {off:.3g} from its loop {lp.name!r} at arclength "
                                    f"{float(vs[v])!r} (more than ON_LOOP_REL * diagonal = {on_tol:.3g})")
        for c in range(nc):
            for e in ends[c]:
                if not 0 <= e < nv:
                    raise TopologyError(f"curve {c}: end vertex {e} out of range 0..{nv - 1}")
            lp = cloop[c]
            if not -1 <= lp < nloops:
                raise TopologyError(f"curve {c}: loop index {lp} out of range (domain has {nloops} loops)")
            if lp >= 0:
                for e, s in zip(ends[c], cs[c]):
                    if vloop[e] != lp:
                        raise TopologyError(f"exterior curve {c} lies on loop {domain.loops[lp].name!r} but its "
                                            f"end vertex {e} is not on that loop")
                    if s != vs[e]:
                        raise TopologyError(f"exterior curve {c}: parameter {float(s)!r} differs from vertex {e}'s "
                                            f"arclength {float(vs[e])!r} on loop {domain.loops[lp].name!r}")
            if not (np.array_equal(pts[c, 0], xy[ends[c, 0]]) and np.array_equal(pts[c, -1], xy[ends[c, 1]])):
                raise TopologyError(f"curve {c}: end points differ from the coordinates of its vertices "
                                    f"{ends[c, 0]} and {ends[c, 1]}")
        for b in range(nb):
            for k in range(4):
                if not 0 <= blk[b, k] < nv:
                    raise TopologyError(f"block {b}: corner {k} is vertex {blk[b, k]}, out of range 0..{nv - 1}")
            for s in range(4):
                c, rev = sides[b, s]
                if not 0 <= c < nc:
                    raise TopologyError(f"block {b} side {s}: curve {c} out of range 0..{nc - 1}")
                if rev not in (0, 1):
                    raise TopologyError(f"block {b} side {s}: reversed flag must be 0 or 1, got {rev}")
                if rev and cloop[c] >= 0:
                    raise TopologyError(f"block {b} side {s} uses exterior curve {c} reversed; a block side on a "
                                        f"loop runs in the loop direction (the domain lies on its left)")
                a, z = blk[b, s], blk[b, (s + 1) % 4]
                want = (z, a) if rev else (a, z)
                if tuple(ends[c]) != want:
                    raise TopologyError(f"block {b} side {s} (vertices {a} -> {z}) uses curve {c}, which joins "
                                        f"vertices {ends[c, 0]} -> {ends[c, 1]}{' (reversed)' if rev else ''}")
        self._domain = domain
        self._vertices = _readonly(xy)
        self._points = _readonly(pts)
        self._st = _Structure(ends, cloop < 0, cloop, cs, blk, sides, vloop >= 0, vloop, vs)

    @classmethod
    def _from_structure(cls, domain: Domain, vertices: np.ndarray, points: np.ndarray,
                        st: _Structure) -> Topology:
        t = cls.__new__(cls)
        t._domain = domain
        t._vertices = _readonly(vertices)
        t._points = _readonly(points)
        t._st = st
        return t

    # --- construction -------------------------------------------------------------------
    @classmethod
    def from_blocks(cls, domain: Domain, vertices: Any, blocks: Any, p: int,
                    exterior: Sequence[tuple[int, int, str, Any]] | None = None,
                    interior_points: Mapping[tuple[int, int], Any] | None = None) -> Topology:
        """Build a topology from vertex coordinates and blocks given by their corners.

        See :func:`mbtopo.topology.build.from_blocks`, which this calls.

        Examples
        --------
        >>> from mbtopo.geometry import Domain, Loop
        >>> sq = Loop("box", [[0, 0], [2, 0], [2, 1], [0, 1]], kind="outer")
        >>> xy = [[0, 0], [1, 0], [2, 0], [2, 1], [1, 1], [0, 1]]
        >>> t = Topology.from_blocks(Domain(sq), xy, [[0, 1, 4, 5], [1, 2, 3, 4]], p=4)
        >>> t.n_curves, [t.curve_kind(c) for c, _ in t.block_sides(0)]
        (7, ['exterior', 'interior', 'exterior', 'exterior'])
        """
        from .build import from_blocks

        return from_blocks(domain, vertices, blocks, p, exterior=exterior, interior_points=interior_points)

    # --- accessors ----------------------------------------------------------------------
    @property
    def domain(self) -> Domain:
        """The geometry the topology lives on."""
        return self._domain

    @property
    def p(self) -> int:
        """Number of points on every curve."""
        return int(self._points.shape[1])

    @property
    def vertices(self) -> np.ndarray:
        """(nv, 2) read-only vertex coordinates."""
        return self._vertices

    @property
    def vertex_fixed(self) -> np.ndarray:
        """(nv,) bool, true for vertices on a geometry loop."""
        return self._st.vertex_fixed

    @property
    def vertex_loop(self) -> np.ndarray:
        """(nv,) loop index of each vertex (into ``domain.loops``), ``-1`` if free."""
        return self._st.vertex_loop

    @property
    def vertex_s(self) -> np.ndarray:
        """(nv,) arclength parameter of each on-loop vertex, ``nan`` for free vertices."""
        return self._st.vertex_s

    @property
    def blocks(self) -> np.ndarray:
        """(nb, 4) corner vertex ids, counter-clockwise."""
        return self._st.blocks

    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return self._st.nv

    @property
    def n_curves(self) -> int:
        """Number of curves."""
        return self._st.nc

    @property
    def n_blocks(self) -> int:
        """Number of blocks."""
        return self._st.nb

    @property
    def curve_points(self) -> np.ndarray:
        """(nc, p, 2) read-only points of all curves, each from its first vertex to its second."""
        return self._points

    def _check_curve(self, c: int) -> int:
        c = int(c)
        if not 0 <= c < self.n_curves:
            raise TopologyError(f"curve {c} out of range 0..{self.n_curves - 1}")
        return c

    def points_of(self, curve_id: int) -> np.ndarray:
        """(p, 2) points of a curve, from its first vertex to its second."""
        return self._points[self._check_curve(curve_id)]

    def curve_kind(self, curve_id: int) -> CurveKind:
        """``"interior"`` (movable) or ``"exterior"`` (on a geometry loop, fixed)."""
        return "interior" if self._st.curve_interior[self._check_curve(curve_id)] else "exterior"

    def curve_ends(self, curve_id: int) -> tuple[int, int]:
        """(v0, v1): the curve's first and last vertex (equal for a closed whole-loop curve)."""
        e = self._st.curve_ends[self._check_curve(curve_id)]
        return int(e[0]), int(e[1])

    def curve_loop(self, curve_id: int) -> tuple[int, float, float] | None:
        """(loop index, s0, s1) of an exterior curve (arc from s0 forward to s1), else None."""
        c = self._check_curve(curve_id)
        lp = int(self._st.curve_loop[c])
        if lp < 0:
            return None
        return lp, float(self._st.curve_s[c, 0]), float(self._st.curve_s[c, 1])

    def block_sides(self, block_id: int) -> tuple[tuple[int, bool], ...]:
        """The four ``(curve id, reversed)`` sides of a block.

        Side ``s`` runs from corner ``s`` to corner ``s+1``; ``reversed`` means the curve's own
        direction is corner ``s+1`` to corner ``s``.
        """
        b = int(block_id)
        if not 0 <= b < self.n_blocks:
            raise TopologyError(f"block {b} out of range 0..{self.n_blocks - 1}")
        return tuple((int(c), bool(r)) for c, r in self._st.block_sides[b])

    def side_points(self, block_id: int, side: int) -> np.ndarray:
        """(p, 2) points of a block side read from corner ``side`` to corner ``side+1``."""
        c, rev = self.block_sides(block_id)[side % 4]
        pts = self._points[c]
        return pts[::-1] if rev else pts

    # --- derived tables (cached on the shared structure) ---------------------------------
    def curve_blocks(self, curve_id: int) -> tuple[tuple[int, int], ...]:
        """The (block, side) pairs that use a curve."""
        return self._st.curve_uses[self._check_curve(curve_id)]

    @property
    def opposite_sides(self) -> np.ndarray:
        """(nb, 4, 2): the (curve id, reversed) of the side opposite each side (side s+2)."""
        return self._st.opposite

    @property
    def vertex_valence(self) -> np.ndarray:
        """(nv,) number of curve ends at each vertex (a closed curve counts twice)."""
        return self._st.vertex_valence

    @property
    def vertex_corner_count(self) -> np.ndarray:
        """(nv,) number of block corners at each vertex, with multiplicity."""
        return self._st.vertex_corner_count

    @property
    def chord_of_side(self) -> np.ndarray:
        """(nb, 4) chord class of each block side.

        Classes are the union-find closure of "side s ~ side s+2 of the same block" and "two
        sides using the same curve"; the grid stage gives all sides of a class one cell count.
        """
        return self._st.chord_of_side

    @property
    def n_chord_classes(self) -> int:
        """Number of chord classes."""
        return int(self._st.chord_of_side.max()) + 1

    def curve_chord(self, curve_id: int) -> int:
        """Chord class of a curve."""
        b, s = self.curve_blocks(curve_id)[0]
        return int(self._st.chord_of_side[b, s])

    # --- arrays for the C++ kernel --------------------------------------------------------
    def kernel_arrays(self) -> dict[str, np.ndarray]:
        """The flat, C-contiguous arrays the C++ cost kernel reads (fresh copies).

        Returns
        -------
        dict
            ``points`` (nc, p, 2) float64, ``curve_interior`` (nc,) uint8, ``curve_ends``
            (nc, 2) int64, ``vertex_xy`` (nv, 2) float64, ``vertex_free`` (nv,) uint8,
            ``block_corners`` (nb, 4) int64, ``block_sides`` (nb, 4, 2) int64 [curve, reversed].

        Examples
        --------
        >>> from mbtopo.topology.examples import two_block_shape
        >>> k = two_block_shape(p=5).kernel_arrays()
        >>> k["points"].shape, k["block_sides"].dtype.name, int(k["vertex_free"].sum())
        ((7, 5, 2), 'int64', 0)
        """
        st = self._st
        return {
            "points": np.array(self._points, dtype=np.float64, order="C"),
            "curve_interior": np.array(st.curve_interior, dtype=np.uint8, order="C"),
            "curve_ends": np.array(st.curve_ends, dtype=np.int64, order="C"),
            "vertex_xy": np.array(self._vertices, dtype=np.float64, order="C"),
            "vertex_free": np.array(~st.vertex_fixed, dtype=np.uint8, order="C"),
            "block_corners": np.array(st.blocks, dtype=np.int64, order="C"),
            "block_sides": np.array(st.block_sides, dtype=np.int64, order="C"),
        }

    def with_points(self, points: Any) -> Topology:
        """A topology with the same structure and new interior curve points.

        Parameters
        ----------
        points : array_like, shape (nc, p, 2)
            All curve points (as ``kernel_arrays()["points"]``). Exterior curves and curve ends
            at fixed vertices must be unchanged; free vertex positions are read from the curve
            ends, which must agree among the curves meeting at a vertex.

        Raises
        ------
        TopologyError
            Wrong shape, a changed fixed point, or curves disagreeing on a free vertex.

        Examples
        --------
        >>> from mbtopo.topology.examples import two_block_shape
        >>> t = two_block_shape(p=5, amp=0.0)
        >>> pts = t.kernel_arrays()["points"]
        >>> c = t.block_sides(0)[1][0]
        >>> pts[c, 1:-1, 0] += 0.1
        >>> float(t.with_points(pts).points_of(c)[2, 0])
        1.1
        """
        st = self._st
        try:
            pts = np.array(points, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise TopologyError(f"with_points: points are not numeric ({exc})") from exc
        if pts.shape != self._points.shape:
            raise TopologyError(f"with_points: points must have shape {self._points.shape}, got {pts.shape}")
        bad = ~(np.isfinite(pts) & (np.abs(pts) <= constants.MAX_COORDINATE)).all(axis=(1, 2))
        if bad.any():
            raise TopologyError(f"with_points: curve {int(np.flatnonzero(bad)[0])} has non-finite points or "
                                f"points beyond constants.MAX_COORDINATE")
        ext = ~st.curve_interior
        changed = ext & ~(pts == self._points).all(axis=(1, 2))
        if changed.any():
            c = int(np.flatnonzero(changed)[0])
            raise TopologyError(f"with_points: exterior curve {c} changed; exterior curves are fixed")
        xy = np.array(self._vertices)
        seen = np.zeros(st.nv, dtype=bool)
        for c in np.flatnonzero(st.curve_interior):
            for end, v in ((0, st.curve_ends[c, 0]), (-1, st.curve_ends[c, 1])):
                q = pts[c, end]
                if st.vertex_fixed[v]:
                    if not np.array_equal(q, self._vertices[v]):
                        raise TopologyError(f"with_points: curve {c} moved its end at fixed vertex {v}")
                elif seen[v]:
                    if not np.array_equal(q, xy[v]):
                        raise TopologyError(f"with_points: curve {c} puts free vertex {v} at {q.tolist()}, "
                                            f"another curve puts it at {xy[v].tolist()}")
                else:
                    xy[v] = q
                    seen[v] = True
        return Topology._from_structure(self._domain, xy, pts, st)

    def with_p(self, p: int) -> Topology:
        """The same topology with ``p`` points per curve.

        Exterior curves are sampled again from their loop arcs, ``p`` points equally spaced in
        arclength (as :meth:`from_blocks` builds them); interior curves are resampled along their
        polylines, ``p`` points equally spaced in arclength with the ends kept, so their shapes
        are kept to the polyline's resolution. Vertices, blocks and curve ids are unchanged.

        Raises
        ------
        TopologyError
            ``p`` not an integer of at least 2.

        Examples
        --------
        >>> from mbtopo.topology.examples import two_block_shape
        >>> t = two_block_shape(p=5)
        >>> t9 = t.with_p(9)
        >>> t9.p, t9.n_blocks == t.n_blocks, t9.errors()
        (9, True, [])
        >>> bool(abs(t9.with_p(5).points_of(2) - t.points_of(2)).max() < 0.01)
        True
        """
        from .build import resample

        if isinstance(p, bool) or not isinstance(p, (int, np.integer)) or p < 2:
            raise TopologyError(f"with_p: p must be an integer of at least 2, got {p!r}")
        st = self._st
        pts = np.empty((len(st.curve_ends), int(p), 2))
        for c in range(len(st.curve_ends)):
            lp = int(st.curve_loop[c])
            if lp >= 0:
                pts[c] = self._domain.loops[lp].sample(float(st.curve_s[c, 0]), float(st.curve_s[c, 1]), int(p))
            else:
                pts[c] = resample(self._points[c], int(p))
            pts[c, 0], pts[c, -1] = self._vertices[st.curve_ends[c, 0]], self._vertices[st.curve_ends[c, 1]]
        return Topology._from_structure(self._domain, np.array(self._vertices), pts, st)

    # --- validation, reports, files (implemented in sibling modules) ----------------------
    def errors(self) -> list[str]:
        """Every validity problem found, as messages (empty if valid). See :meth:`validate`."""
        from .validate import topology_errors

        return topology_errors(self)

    def validate(self) -> Topology:
        """Raise :class:`~mbtopo.errors.TopologyError` unless the topology is valid.

        Checks (see :func:`mbtopo.topology.validate.topology_errors`): 4 distinct corners per
        block (a pinch only across a closed whole-loop side), positive block areas, interior
        curves in exactly 2 block sides and exterior curves in 1, no crossing curves, blocks
        tiling the domain and the Euler identities. Returns ``self`` for chaining.

        Examples
        --------
        >>> from mbtopo.topology.examples import c3_naca0012
        >>> c3_naca0012(p=10, n=30).validate().n_blocks
        3
        """
        errs = self.errors()
        if errs:
            raise TopologyError(f"invalid topology ({len(errs)} problem{'s' if len(errs) > 1 else ''}): "
                                + "; ".join(errs))
        return self

    def diagnostics(self) -> dict[str, float | int]:
        """Counts of crossings, hairpins and kinks, and the smallest block area.

        See :func:`mbtopo.topology.validate.diagnostics`.
        """
        from .validate import diagnostics

        return diagnostics(self)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the versioned JSON file (atomically). See :func:`mbtopo.topology.jsonio.save`."""
        from .jsonio import save

        return save(self, path)

    # --- comparison -----------------------------------------------------------------------
    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Topology):
            return NotImplemented
        a, b = self._st, other._st
        return (self._domain.loops == other._domain.loops
                and np.array_equal(self._vertices, other._vertices)
                and np.array_equal(self._points, other._points)
                and all(np.array_equal(getattr(a, f), getattr(b, f), equal_nan=f in ("curve_s", "vertex_s"))
                        for f in ("curve_ends", "curve_loop", "curve_s", "blocks", "block_sides",
                                  "vertex_loop", "vertex_s")))

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return (f"Topology(blocks={self.n_blocks}, curves={self.n_curves}, vertices={self.n_vertices}, "
                f"p={self.p})")

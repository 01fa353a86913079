"""Build a Topology from vertex coordinates and blocks given by their four corners."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .. import constants
from ..errors import TopologyError
from ..geometry.domain import Domain
from ..geometry.loop import Loop
from .model import Topology

__all__ = ["from_blocks", "resample"]


def resample(points: Any, p: int) -> np.ndarray:
    """``p`` points equally spaced in arclength along a polyline, ends kept.

    Parameters
    ----------
    points : array_like, shape (m, 2)
        The polyline, m >= 2, not all points equal.
    p : int
        Number of output points, at least 2.

    Examples
    --------
    >>> resample([[0, 0], [1, 0], [1, 2]], 4).tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [1.0, 2.0]]
    """
    q = np.asarray(points, dtype=np.float64)
    seg = np.hypot(*np.diff(q, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] == 0.0:
        return np.repeat(q[:1], p, axis=0)
    t = np.linspace(0.0, s[-1], p)
    out = np.column_stack([np.interp(t, s, q[:, 0]), np.interp(t, s, q[:, 1])])
    out[0], out[-1] = q[0], q[-1]
    return out


def _locate_vertices(domain: Domain, xy: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Loop index and arclength of every vertex within ``tol`` of a loop; snap them onto it."""
    nv = len(xy)
    vloop = np.full(nv, -1, dtype=np.int64)
    vs = np.full(nv, np.nan)
    out = xy.copy()
    for v in range(nv):
        best = (np.inf, -1, 0.0)
        for li, lp in enumerate(domain.loops):
            s, d = lp.project(xy[v])
            if d < best[0]:
                best = (d, li, s)
        d, li, s = best
        if d > tol:
            continue
        lp = domain.loops[li]
        gap = np.abs(lp.arclength[:-1] - s)
        gap = np.minimum(gap, lp.length - gap)
        k = int(np.argmin(gap))
        # A vertex at a loop point (a far-field corner, a trailing edge) takes it exactly.
        if np.hypot(*(lp.points[k] - xy[v])) <= tol:
            nodes = lp.arclength
            s, q = float(nodes[k]), lp.points[k].copy()
        else:
            q = lp.point_at(s)
        vloop[v], vs[v], out[v] = li, float(s), q
    return vloop, vs, out


def _strictly_inside(lp: Loop, s_a: float, s_b: float, s_v: float) -> bool:
    """True if ``s_v`` lies strictly inside the arc from ``s_a`` forward to ``s_b``."""
    rel = float(np.mod(s_v - s_a, lp.length))
    return 0.0 < rel < lp.arc_length(s_a, s_b)


def _via_point(lp: Loop, via: Any, where: str) -> np.ndarray:
    if isinstance(via, (int, np.integer)) and not isinstance(via, bool):
        if not 0 <= int(via) < len(lp):
            raise TopologyError(f"{where}: via loop point {via} out of range 0..{len(lp) - 1} of loop {lp.name!r}")
        return lp.points[int(via)]
    try:
        q = np.asarray(via, dtype=np.float64).reshape(2)
    except (TypeError, ValueError) as exc:
        raise TopologyError(f"{where}: via must be None, a loop point index or an (x, y) point, "
                            f"got {via!r}") from exc
    return q


def from_blocks(domain: Domain, vertices: Any, blocks: Any, p: int,
                exterior: Sequence[tuple[int, int, str, Any]] | None = None,
                interior_points: Mapping[tuple[int, int], Any] | None = None) -> Topology:
    """Build a topology from vertex coordinates and blocks given by 4 corner ids.

    Parameters
    ----------
    domain : Domain
        The geometry.
    vertices : array_like, shape (nv, 2)
        Vertex coordinates. A vertex within ``constants.ON_LOOP_REL * domain.diagonal`` of a
        loop lies on it (the nearest loop): it is fixed, gets the loop's arclength parameter
        ``s`` and is moved onto the loop (onto the loop point itself when that is as close).
    blocks : array_like of int, shape (nb, 4)
        Corner ids of each block, counter-clockwise (the block on the left of each side).
    p : int
        Points per curve (at least 2).
    exterior : sequence of (a, b, loop_name, via), optional
        Sides ``a -> b`` to make exterior curves on loop ``loop_name`` explicitly, for vertices
        that are close to two loops. The arc is always the one from ``s_a`` forward (in the
        loop direction) to ``s_b``, since a counter-clockwise block lies left of its side and
        the domain left of the loop; ``a == b`` is the whole loop. ``via`` is ``None``, an
        index into the loop's points, or an ``(x, y)`` point that the arc must pass: a check
        that catches a side given against the loop direction (a clockwise block). Sides not
        listed follow the default rule below.
    interior_points : mapping (a, b) -> array_like (m, 2), optional
        Initial shape of the interior curve joining ``a`` and ``b`` (either order), from
        ``a`` to ``b``; resampled to ``p`` points equally spaced in arclength. Other interior
        curves start straight.

    Returns
    -------
    Topology
        Not yet validated; call :meth:`Topology.validate`.

    Notes
    -----
    Default rule: a side ``a -> b`` whose vertices lie on one loop, ``b`` being the next
    topology vertex after ``a`` in the loop direction, is that loop arc, an exterior curve
    sampled at ``p`` equal-arclength points (a loop with a single vertex ``a`` gives the closed
    side ``a -> a``). Every other side is an interior curve, one curve shared by the blocks
    that use the pair in either direction, oriented as the first block (in order) uses it.

    Raises
    ------
    TopologyError
        Bad shapes or ids, coinciding vertices on a loop, an explicit exterior side that is not
        a valid arc, or ``interior_points`` that do not fit their curve.

    Examples
    --------
    >>> from mbtopo.geometry import Domain, Loop
    >>> box = Loop("box", [[0, 0], [1, 0], [1, 1], [0, 1]], kind="outer")
    >>> t = from_blocks(Domain(box), [[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2, 3]], p=3)
    >>> t.points_of(0).tolist(), t.curve_loop(0)
    ([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0]], (0, 0.0, 1.0))
    """
    if not isinstance(domain, Domain):
        raise TopologyError(f"domain must be a mbtopo.geometry.Domain, not {type(domain).__name__}")
    if isinstance(p, bool) or not isinstance(p, (int, np.integer)) or p < 2:
        raise TopologyError(f"p must be an integer of at least 2, got {p!r}")
    p = int(p)
    try:
        xy = np.array(vertices, dtype=np.float64)
        blk = np.array(blocks)
    except (TypeError, ValueError) as exc:
        raise TopologyError(f"vertices and blocks must be numeric arrays ({exc})") from exc
    if xy.ndim != 2 or xy.shape[1] != 2 or len(xy) == 0:
        raise TopologyError(f"vertices must be an (nv, 2) array, got shape {xy.shape}")
    if not np.isfinite(xy).all():
        raise TopologyError(f"vertex {int(np.flatnonzero(~np.isfinite(xy).all(axis=1))[0])}: coordinates not finite")
    if (np.abs(xy) > constants.MAX_COORDINATE).any():
        v = int(np.flatnonzero((np.abs(xy) > constants.MAX_COORDINATE).any(axis=1))[0])
        raise TopologyError(f"vertex {v}: coordinate beyond constants.MAX_COORDINATE = {constants.MAX_COORDINATE:g}")
    if blk.ndim != 2 or blk.shape[1] != 4 or len(blk) == 0:
        raise TopologyError(f"blocks must be an (nb, 4) array of corner ids, got shape {blk.shape}")
    if not np.issubdtype(blk.dtype, np.integer):
        raise TopologyError(f"blocks must hold integer vertex ids, got dtype {blk.dtype}")
    blk = blk.astype(np.int64)
    nv = len(xy)
    for b, k in zip(*np.nonzero((blk < 0) | (blk >= nv))):
        raise TopologyError(f"block {b}: corner {k} is vertex {blk[b, k]}, out of range 0..{nv - 1}")

    tol = constants.ON_LOOP_REL * domain.diagonal
    vloop, vs, xy = _locate_vertices(domain, xy, tol)
    on_loop: list[list[int]] = [[] for _ in domain.loops]
    for v in np.flatnonzero(vloop >= 0):
        on_loop[vloop[v]].append(int(v))
    nxt = {}
    for li, vids in enumerate(on_loop):
        vids.sort(key=lambda v: vs[v])
        for k, v in enumerate(vids):
            w = vids[(k + 1) % len(vids)]
            if w != v and vs[w] == vs[v]:
                raise TopologyError(f"vertices {v} and {w} coincide on loop {domain.loops[li].name!r} "
                                    f"(arclength {float(vs[v]):.9g})")
            nxt[v] = w

    explicit: dict[tuple[int, int], tuple[int, Any]] = {}
    for entry in exterior or ():
        try:
            a, z, name, via = entry
            a, z = int(a), int(z)
        except (TypeError, ValueError) as exc:
            raise TopologyError(f"exterior entry {entry!r}: expected (a, b, loop_name, via)") from exc
        try:
            li = domain.loop_index(name)
        except KeyError as exc:
            raise TopologyError(f"exterior side {a} -> {z}: {exc.args[0]}") from exc
        for v in (a, z):
            if not 0 <= v < nv:
                raise TopologyError(f"exterior side {a} -> {z}: vertex {v} out of range 0..{nv - 1}")
            if vloop[v] != li:
                raise TopologyError(f"exterior side {a} -> {z}: vertex {v} is not on loop {name!r}")
        explicit[(a, z)] = (li, via)

    keys: dict[tuple[Any, ...], int] = {}
    ends: list[tuple[int, int]] = []
    cloop: list[int] = []
    sides = np.zeros((len(blk), 4, 2), dtype=np.int64)
    for b in range(len(blk)):
        for s in range(4):
            a, z = int(blk[b, s]), int(blk[b, (s + 1) % 4])
            where = f"block {b} side {s} ({a} -> {z})"
            li = -1
            if (a, z) in explicit:
                li, via = explicit[(a, z)]
                lp = domain.loops[li]
                for v in on_loop[li]:
                    if a == z and v != a:
                        raise TopologyError(f"{where}: a closed side needs vertex {a} to be the only vertex on "
                                            f"loop {lp.name!r}, but vertex {v} is on it too")
                    if v not in (a, z) and _strictly_inside(lp, vs[a], vs[z], vs[v]):
                        raise TopologyError(f"{where}: the arc of loop {lp.name!r} from vertex {a} forward to "
                                            f"vertex {z} passes vertex {v}; split the side there")
                if via is not None:
                    q = _via_point(lp, via, where)
                    sq, dq = lp.project(q)
                    if dq > tol or not (a == z or _strictly_inside(lp, vs[a], vs[z], sq)):
                        raise TopologyError(f"{where}: via point {q.tolist()} is not on the arc of loop "
                                            f"{lp.name!r} from vertex {a} forward to vertex {z}; is the block "
                                            f"clockwise?")
            elif vloop[a] >= 0 and vloop[a] == vloop[z] and nxt[a] == z:
                li = int(vloop[a])
            key: tuple[Any, ...] = ("e", li, a, z) if li >= 0 else ("i", min(a, z), max(a, z))
            if key not in keys:
                keys[key] = len(ends)
                ends.append((a, z))
                cloop.append(li)
            c = keys[key]
            sides[b, s] = (c, 0 if ends[c] == (a, z) else 1)

    used = {(int(blk[b, s]), int(blk[b, (s + 1) % 4])) for b in range(len(blk)) for s in range(4)}
    for a, z in explicit:
        if (a, z) not in used:
            raise TopologyError(f"exterior side {a} -> {z}: no block has a side from vertex {a} to vertex {z} "
                                f"(block sides run counter-clockwise)")

    nc = len(ends)
    pts = np.empty((nc, p, 2))
    cs = np.full((nc, 2), np.nan)
    for c, ((a, z), li) in enumerate(zip(ends, cloop)):
        if li >= 0:
            pts[c] = domain.loops[li].sample(vs[a], vs[z], p)
            cs[c] = (vs[a], vs[z])
        else:
            pts[c] = np.linspace(xy[a], xy[z], p)
        pts[c, 0], pts[c, -1] = xy[a], xy[z]

    end_tol = constants.CURVE_END_REL * domain.diagonal
    for pair, given in (interior_points or {}).items():
        try:
            a, z = (int(v) for v in pair)
        except (TypeError, ValueError) as exc:
            raise TopologyError(f"interior_points key {pair!r}: expected a vertex pair (a, b)") from exc
        c = keys.get(("i", min(a, z), max(a, z)))
        if c is None:
            raise TopologyError(f"interior_points ({a}, {z}): no interior curve joins vertices {a} and {z}")
        try:
            q = np.array(given, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise TopologyError(f"interior_points ({a}, {z}): points are not numeric ({exc})") from exc
        if q.ndim != 2 or q.shape[1] != 2 or len(q) < 2 or not np.isfinite(q).all():
            raise TopologyError(f"interior_points ({a}, {z}): need a finite (m >= 2, 2) array, got shape {q.shape}")
        for v, end in ((a, q[0]), (z, q[-1])):
            if np.hypot(*(end - xy[v])) > end_tol:
                raise TopologyError(f"interior_points ({a}, {z}): polyline end {end.tolist()} is not at vertex "
                                    f"{v} {xy[v].tolist()}")
        if ends[c] != (a, z):
            q = q[::-1]
        pts[c] = resample(q, p)
        pts[c, 0], pts[c, -1] = xy[ends[c][0]], xy[ends[c][1]]

    return Topology(domain, xy, vloop, vs, pts, np.array(ends, dtype=np.int64).reshape(nc, 2),
                    np.array(cloop, dtype=np.int64), cs, blk, sides)

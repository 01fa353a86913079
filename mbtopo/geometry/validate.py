"""Domain validation: self-intersecting loops, overlapping or touching elements, far-field escapes.

All loops' segments go through one uniform-grid broad phase (segments long compared with the grid
cell are tested against a bounding-box prefilter instead), then a vectorised narrow phase. Two
segments *intersect* when they cross properly (orientation predicates with strictly opposite
signs on both) or when some endpoint lies within ``tol`` of the other segment (touching, T
junction, collinear overlap). For segments that do not cross, the closest approach is always at
an endpoint of one of them, so that endpoint test is complete.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from .. import constants
from ..errors import InvalidGeometryError
from .loop import Loop

__all__ = ["Intersection", "find_intersections", "point_in_loop", "validate_loops"]

# A segment covering more grid cells than this goes to the long-segment path.
_MAX_CELLS_PER_SEGMENT = 64


@dataclass(frozen=True)
class Intersection:
    """One place where two loop segments meet.

    Attributes
    ----------
    loop_a, loop_b : int
        Indices of the two loops in the sequence passed in (equal for a self-intersection).
    seg_a, seg_b : int
        Segment indices within each loop: segment ``k`` joins points ``k`` and ``k + 1``.
    point : tuple of float
        Where they meet (the crossing point, or the touching endpoint).
    proper : bool
        True for a transversal crossing, False for touching or collinear overlap.
    """

    loop_a: int
    seg_a: int
    loop_b: int
    seg_b: int
    point: tuple[float, float]
    proper: bool


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance from points ``p`` to segments ``ab`` (row-wise) and the foot points."""
    d = b - a
    L2 = np.einsum("ij,ij->i", d, d)
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
    foot = a + d * t[:, None]
    return np.hypot(*(p - foot).T), foot


def _narrow_phase(A: np.ndarray, B: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Intersect segments ``A[i]`` and ``B[i]``; returns (hit, proper, point)."""
    a, b, c, d = A[:, 0], A[:, 1], B[:, 0], B[:, 1]
    ab, cd = b - a, d - c
    lab, lcd = np.hypot(*ab.T), np.hypot(*cd.T)

    def sgn(o: np.ndarray, length: np.ndarray) -> np.ndarray:
        # o / length is the signed distance of a point from the line: zero within tol.
        return np.where(np.abs(o) <= tol * length, 0, np.sign(o))

    s1, s2 = sgn(_cross(ab, c - a), lab), sgn(_cross(ab, d - a), lab)
    s3, s4 = sgn(_cross(cd, a - c), lcd), sgn(_cross(cd, b - c), lcd)
    proper = (s1 * s2 < 0) & (s3 * s4 < 0)
    # Endpoint distances (complete for everything that is not a proper crossing).
    dists, feet = [], []
    for p, (u, v) in ((c, (a, b)), (d, (a, b)), (a, (c, d)), (b, (c, d))):
        dist, foot = _point_segment_distance(p, u, v)
        dists.append(dist)
        feet.append(0.5 * (p + foot))
    D = np.stack(dists, axis=1)
    k = np.argmin(D, axis=1)
    touch = D[np.arange(len(D)), k] <= tol
    point = np.stack(feet, axis=1)[np.arange(len(D)), k]
    if proper.any():
        denom = _cross(ab[proper], cd[proper])
        t = _cross(c[proper] - a[proper], cd[proper]) / denom
        point[proper] = a[proper] + ab[proper] * t[:, None]
    return proper | touch, proper, point


_CHUNK_PAIRS = 250_000  # candidate pairs per vectorised batch: bounds memory, and time to the first hits


def _grid_pairs(segs: np.ndarray, h: float) -> Iterator[np.ndarray]:
    """Candidate pairs of segments sharing a grid cell of size ``h``, in (k, 2) int64 batches.

    A pair may come in several batches (once per shared cell); callers deduplicate results.
    """
    lo = np.minimum(segs[:, 0], segs[:, 1])
    hi = np.maximum(segs[:, 0], segs[:, 1])
    base = lo.min(axis=0)
    i0 = np.floor((lo - base) / h).astype(np.int64)
    i1 = np.floor((hi - base) / h).astype(np.int64)
    nx, ny = i1[:, 0] - i0[:, 0] + 1, i1[:, 1] - i0[:, 1] + 1
    counts = nx * ny
    seg_of = np.repeat(np.arange(len(segs), dtype=np.int64), counts)
    start = np.repeat(np.cumsum(counts) - counts, counts)
    local = np.arange(len(seg_of), dtype=np.int64) - start
    cx = i0[seg_of, 0] + local % nx[seg_of]
    cy = i0[seg_of, 1] + local // nx[seg_of]
    cell = cx * (np.int64(1) << 32) + cy
    order = np.argsort(cell, kind="stable")
    cell, seg_of = cell[order], seg_of[order]
    # Within each run of equal cells pair every entry with the ones after it.
    run_end = np.searchsorted(cell, cell, side="right")
    npairs = run_end - np.arange(len(cell)) - 1
    cum = np.cumsum(npairs)
    e0 = 0
    while e0 < len(cell):
        # Entries e0..e1-1 give at most _CHUNK_PAIRS pairs (at least one entry per batch).
        limit = (cum[e0 - 1] if e0 else 0) + _CHUNK_PAIRS
        e1 = max(e0 + 1, int(np.searchsorted(cum, limit, side="right")))
        npc = npairs[e0:e1]
        first = np.repeat(np.arange(e0, e1), npc)
        offs = np.arange(len(first)) - np.repeat(np.cumsum(npc) - npc, npc)
        second = first + 1 + offs
        p, q = seg_of[first], seg_of[second]
        pairs = np.stack([np.minimum(p, q), np.maximum(p, q)], axis=1)
        yield pairs[pairs[:, 0] != pairs[:, 1]]
        e0 = e1


def _long_pairs(segs: np.ndarray, long_idx: np.ndarray, tol: float) -> Iterator[np.ndarray]:
    """Pairs of each long segment with every segment whose bounding box meets its own, in batches."""
    lo = np.minimum(segs[:, 0], segs[:, 1]) - tol
    hi = np.maximum(segs[:, 0], segs[:, 1]) + tol
    chunk = max(1, _CHUNK_PAIRS // max(1, len(segs)))
    for c0 in range(0, len(long_idx), chunk):
        li = long_idx[c0:c0 + chunk]
        ov = ((lo[None, :, 0] <= hi[li, None, 0]) & (hi[None, :, 0] >= lo[li, None, 0])
              & (lo[None, :, 1] <= hi[li, None, 1]) & (hi[None, :, 1] >= lo[li, None, 1]))
        r, c = np.nonzero(ov)
        p, q = li[r], c
        pairs = np.stack([np.minimum(p, q), np.maximum(p, q)], axis=1)
        yield pairs[pairs[:, 0] != pairs[:, 1]]


def _test_pairs(i: np.ndarray, j: np.ndarray, segs: np.ndarray, owner: np.ndarray, local: np.ndarray,
                nseg: np.ndarray, tol: float, found: dict[tuple[int, int], Intersection],
                budget: int | None) -> None:
    """Narrow phase on candidate pairs (i < j); adds up to ``budget`` hits to ``found``, keyed by pair."""
    same = owner[i] == owner[j]
    n_own = nseg[owner[i]]
    gap = np.abs(local[i] - local[j])
    adjacent = same & ((gap == 1) | (gap == n_own - 1))
    # Non-adjacent pairs: the full test.
    ii, jj = i[~adjacent], j[~adjacent]
    if len(ii):
        hit, proper, point = _narrow_phase(segs[ii], segs[jj], tol)
        k = np.flatnonzero(hit)[:budget]
        for a, b, pr, xy in zip(ii[k], jj[k], proper[k], point[k]):
            found.setdefault((int(a), int(b)), Intersection(int(owner[a]), int(local[a]), int(owner[b]), int(local[b]),
                                                           (float(xy[0]), float(xy[1])), bool(pr)))
    # Adjacent pairs: only a fold back (collinear and reversed) meets beyond the shared vertex.
    ia, ja = i[adjacent], j[adjacent]
    if len(ia):
        wrap = (local[ja] - local[ia]) != 1  # order each pair as (first, second) along the loop
        f = np.where(wrap, ja, ia)
        s = np.where(wrap, ia, ja)
        d1 = segs[f, 1] - segs[f, 0]
        d2 = segs[s, 1] - segs[s, 0]
        l1, l2 = np.hypot(*d1.T), np.hypot(*d2.T)
        fold = (np.abs(_cross(d1, d2)) <= tol * np.maximum(l1, l2)) & (np.einsum("ij,ij->i", d1, d2) < 0)
        for a, b in zip(f[fold], s[fold]):
            xy = segs[a, 1]
            key = (int(min(a, b)), int(max(a, b)))
            found.setdefault(key, Intersection(int(owner[a]), int(local[a]), int(owner[b]), int(local[b]),
                                               (float(xy[0]), float(xy[1])), False))


def find_intersections(loops: Sequence[Loop] | Sequence[np.ndarray], tol: float | None = None,
                       max_hits: int | None = 10_000) -> list[Intersection]:
    """Every place where segments of the given closed loops meet, apart from shared vertices.

    Neighbouring segments of one loop share a vertex and are not reported, unless they fold back
    onto each other (a 180-degree turn).

    Parameters
    ----------
    loops : sequence of Loop or of (n, 2) arrays
        Closed polylines (no repeated closing point).
    tol : float, optional
        Touching distance. Default :data:`mbtopo.constants.SEGMENT_TOUCH_REL` times the
        bounding-box diagonal of all the points.
    max_hits : int or None
        Stop after about this many intersections (bounds time and memory on hopelessly tangled
        input; None: find all).

    Returns
    -------
    list of Intersection
        Sorted by loop and segment index.

    Examples
    --------
    >>> bow = np.array([[0, 0], [1, 1], [1, 0], [0, 1]], dtype=float)   # a bow tie
    >>> [(x.seg_a, x.seg_b, x.point) for x in find_intersections([bow])]
    [(0, 2, (0.5, 0.5))]
    """
    pts = [np.asarray(lp.points if isinstance(lp, Loop) else lp, dtype=np.float64) for lp in loops]
    if not pts:
        return []
    owner = np.concatenate([np.full(len(p), k, dtype=np.int64) for k, p in enumerate(pts)])
    local = np.concatenate([np.arange(len(p), dtype=np.int64) for p in pts])
    nseg = np.array([len(p) for p in pts], dtype=np.int64)
    segs = np.concatenate([np.stack([p, np.roll(p, -1, axis=0)], axis=1) for p in pts])
    allp = np.concatenate(pts)
    diag = float(np.hypot(*(allp.max(axis=0) - allp.min(axis=0))))
    if tol is None:
        tol = constants.SEGMENT_TOUCH_REL * diag
    lengths = np.hypot(*(segs[:, 1] - segs[:, 0]).T)
    h = max(float(np.median(lengths)), diag * 1e-6)
    ext = np.abs(segs[:, 1] - segs[:, 0]) / h + 2.0
    is_long = ext[:, 0] * ext[:, 1] > _MAX_CELLS_PER_SEGMENT
    short_idx = np.flatnonzero(~is_long)
    batches: list[Iterator[np.ndarray]] = []
    if len(short_idx) > 1:
        batches.append(short_idx[P] for P in _grid_pairs(segs[short_idx], h))
    if is_long.any():
        batches.append(_long_pairs(segs, np.flatnonzero(is_long), tol))
    found: dict[tuple[int, int], Intersection] = {}
    for P in itertools.chain.from_iterable(batches):
        if len(P) == 0:
            continue
        key = np.unique(P[:, 0] * np.int64(len(segs)) + P[:, 1])
        budget = None if max_hits is None else max_hits - len(found)
        _test_pairs(key // len(segs), key % len(segs), segs, owner, local, nseg, tol, found, budget)
        if max_hits is not None and len(found) >= max_hits:
            break
    out = list(found.values())
    out.sort(key=lambda x: (x.loop_a, x.loop_b, x.seg_a, x.seg_b))
    return out


def point_in_loop(xy: np.ndarray | Sequence[float], loop: Loop | np.ndarray) -> np.ndarray:
    """Whether points lie inside a closed polyline (crossing-number rule, vectorised).

    Examples
    --------
    >>> sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    >>> point_in_loop([[0.5, 0.5], [2, 0.5]], sq).tolist()
    [True, False]
    """
    q = np.atleast_2d(np.asarray(xy, dtype=np.float64))
    p = np.asarray(loop.points if isinstance(loop, Loop) else loop, dtype=np.float64)
    a, b = p, np.roll(p, -1, axis=0)
    inside = np.zeros(len(q), dtype=bool)
    for k0 in range(0, len(q), 512):
        qq = q[k0:k0 + 512]
        y = qq[:, None, 1]
        straddle = (a[None, :, 1] > y) != (b[None, :, 1] > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_at = a[None, :, 0] + (y - a[None, :, 1]) * (b[None, :, 0] - a[None, :, 0]) / (b[None, :, 1] - a[None, :, 1])
        cross = straddle & (x_at > qq[:, None, 0])
        inside[k0:k0 + 512] = (np.count_nonzero(cross, axis=1) % 2) == 1
    return inside


def _fmt(xy: tuple[float, float] | np.ndarray) -> str:
    return f"({float(xy[0]):.9g}, {float(xy[1]):.9g})"


def _seg_text(loop: Loop, k: int) -> str:
    return f"segment {k} (points {k}-{(k + 1) % len(loop)})"


def validate_loops(outer: Loop | None, elements: Sequence[Loop], tol: float | None = None) -> None:
    """Check that loops make a valid domain; raise on the first problem found.

    Checks, in this order: no loop intersects itself; no two elements overlap or touch; no
    element crosses or touches the far field; every element lies inside the far field; no
    element lies inside another.

    Parameters
    ----------
    outer : Loop or None
        The far-field loop (None: check the elements only).
    elements : sequence of Loop
        The element loops.
    tol : float, optional
        Touching distance; default :data:`mbtopo.constants.SEGMENT_TOUCH_REL` times the
        bounding-box diagonal of the elements (of the outer loop if there are none).

    Raises
    ------
    InvalidGeometryError
        Naming the loop(s), the segment and point indices, and the coordinates where they meet.

    Examples
    --------
    >>> a = Loop("a", [[0, 0], [1, 0], [1, 1], [0, 1]])
    >>> b = Loop("b", [[0.5, 0.5], [2, 0.5], [2, 2], [0.5, 2]])
    >>> validate_loops(None, [a, b])
    Traceback (most recent call last):
    ...
    mbtopo.errors.InvalidGeometryError: elements 'a' and 'b' overlap: segment 0 (points 0-1) of 'a' crosses segment 3 (points 3-0) of 'b' at (0.5, 1)
    """
    loops: list[Loop] = list(elements) + ([outer] if outer is not None else [])
    if not loops:
        return
    if tol is None:
        ref = list(elements) if elements else loops
        allp = np.concatenate([lp.points for lp in ref])
        tol = constants.SEGMENT_TOUCH_REL * float(np.hypot(*(allp.max(axis=0) - allp.min(axis=0))))
    hits = find_intersections(loops, tol=tol)
    n_el = len(elements)
    for x in hits:
        if x.loop_a == x.loop_b:
            lp = loops[x.loop_a]
            role = "far-field loop" if x.loop_a == n_el else "loop"
            more = sum(1 for y in hits if y.loop_a == y.loop_b == x.loop_a) - 1
            tail = f" ({more} more such places)" if more > 0 else ""
            what = "crosses" if x.proper else "touches"
            src = f" (from {lp.source})" if lp.source else ""
            raise InvalidGeometryError(
                f"{role} {lp.name!r}{src} intersects itself at {_fmt(x.point)}: {_seg_text(lp, x.seg_a)} "
                f"{what} {_seg_text(lp, x.seg_b)}{tail}")
    for x in hits:
        if x.loop_b < n_el:
            A, B = loops[x.loop_a], loops[x.loop_b]
            if x.proper:
                raise InvalidGeometryError(
                    f"elements {A.name!r} and {B.name!r} overlap: {_seg_text(A, x.seg_a)} of {A.name!r} crosses "
                    f"{_seg_text(B, x.seg_b)} of {B.name!r} at {_fmt(x.point)}")
            raise InvalidGeometryError(
                f"elements {A.name!r} and {B.name!r} touch at {_fmt(x.point)}: {_seg_text(A, x.seg_a)} of "
                f"{A.name!r} meets {_seg_text(B, x.seg_b)} of {B.name!r} (they must be separated by flow)")
    for x in hits:
        A, F = loops[x.loop_a], loops[x.loop_b]
        what = "crosses" if x.proper else "touches"
        raise InvalidGeometryError(
            f"element {A.name!r} {what} the far field {F.name!r} at {_fmt(x.point)}: {_seg_text(A, x.seg_a)} "
            f"of {A.name!r}, {_seg_text(F, x.seg_b)} of {F.name!r}; make the far field larger")
    if outer is not None:
        for e in elements:
            if not point_in_loop(e.points[0], outer)[0]:
                raise InvalidGeometryError(
                    f"element {e.name!r} lies outside the far field {outer.name!r} (its point 0 is at "
                    f"{_fmt(e.points[0])}, far-field bbox {tuple(round(v, 9) for v in outer.bbox)})")
    for ia, A in enumerate(elements):
        for B in elements[ia + 1:]:
            for P, Q in ((A, B), (B, A)):
                if point_in_loop(P.points[0], Q)[0]:
                    raise InvalidGeometryError(
                        f"elements {P.name!r} and {Q.name!r} overlap: {P.name!r} lies inside {Q.name!r} "
                        f"(its point 0 at {_fmt(P.points[0])})")

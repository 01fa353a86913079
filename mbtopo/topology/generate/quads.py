"""Triangles to quad blocks: merge good triangle pairs, then split every face into quads."""

from __future__ import annotations

import numpy as np

from ... import constants
from ...geometry.domain import Domain

__all__ = ["pair_triangles", "split_faces", "chord_split"]


def _angles(poly: np.ndarray) -> np.ndarray:
    nxt = np.roll(poly, -1, axis=0) - poly
    prv = np.roll(poly, 1, axis=0) - poly
    cross = nxt[:, 0] * prv[:, 1] - nxt[:, 1] * prv[:, 0]
    return np.degrees(np.mod(np.arctan2(cross, (nxt * prv).sum(axis=1)), 2 * np.pi))


def pair_triangles(xy: np.ndarray, tri: np.ndarray, constraints: set[tuple[int, int]],
                   walls: set[tuple[int, int]] = frozenset(), smooth: set[int] = frozenset()) -> list[list[int]]:
    """Faces (CCW vertex lists of 3 or 4) after greedily merging triangle pairs into quads.

    A pair across an unconstrained edge is merged when the quad is convex with every corner
    within ``AUTOTOPO_PAIR_MAX_DEV_DEG`` of 90 degrees, best pairs first. A corner at a vertex
    of ``smooth`` (wall vertices that are not loop features) between two ``walls`` edges
    (sorted pairs) is taken as flat, whatever its chords say: the block corner there is
    measured along the wall's tangents, and the wall goes straight on. Where a coarsely
    sampled wall bends (the 30P-30N slat's lower surface near its leading edge: 126 deg
    between the chords, 176.7 deg between the tangents) such a pair made a block with two wall
    sides at a flat corner, where no grid line leaves the wall (first cells 1419x the wall
    spacing).

    Examples
    --------
    >>> xy = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    >>> pair_triangles(xy, np.array([[0, 1, 2], [0, 2, 3]]), set())
    [[2, 3, 0, 1]]
    """
    owner: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for t, (a, b, c) in enumerate(tri.tolist()):
        for k, (u, v) in enumerate(((a, b), (b, c), (c, a))):
            owner.setdefault((min(u, v), max(u, v)), []).append((t, k))
    cands = []
    for e, ts in owner.items():
        if len(ts) != 2 or e in constraints:
            continue
        (t1, k1), (t2, k2) = ts
        a, b = int(tri[t1, k1]), int(tri[t1, (k1 + 1) % 3])
        c = int(tri[t1, (k1 + 2) % 3])
        d = int(tri[t2, (k2 + 2) % 3])
        quad = [a, d, b, c]
        ang = _angles(xy[quad])
        if (ang >= 180.0).any() or any(
                quad[k] in smooth and (min(quad[k - 1], quad[k]), max(quad[k - 1], quad[k])) in walls
                and (min(quad[k], quad[k - 3]), max(quad[k], quad[k - 3])) in walls for k in range(4)):
            continue
        dev = float(np.abs(ang - 90.0).max())
        if dev <= constants.AUTOTOPO_PAIR_MAX_DEV_DEG:
            cands.append((dev, t1, t2, quad))
    cands.sort(key=lambda z: z[0])
    used = np.zeros(len(tri), dtype=bool)
    faces: list[list[int]] = []
    for _, t1, t2, quad in cands:
        if used[t1] or used[t2]:
            continue
        used[t1] = used[t2] = True
        faces.append(quad)
    faces.extend(tri[t].tolist() for t in np.flatnonzero(~used))
    return faces


def split_faces(domain: Domain, xy: np.ndarray, vl: np.ndarray, vs: np.ndarray, faces: list[list[int]],
                walls: dict[tuple[int, int], int]) -> tuple[np.ndarray, np.ndarray]:
    """Midpoint subdivision of every face: a triangle gives 3 quads, a quad 4.

    Every edge gets one midpoint shared by its two faces, so the blocks conform. A wall edge's
    midpoint is the arclength midpoint of its loop arc.

    Returns
    -------
    vertices (nv, 2), blocks (nb, 4) CCW
    """
    pts = [q for q in xy]
    mids: dict[tuple[int, int], int] = {}

    def mid(u: int, v: int) -> int:
        key = (min(u, v), max(u, v))
        if key in mids:
            return mids[key]
        if (u, v) in walls or (v, u) in walls:
            a, b = (u, v) if (u, v) in walls else (v, u)
            lp = domain.loops[walls[(a, b)]]
            s = vs[a] + 0.5 * lp.arc_length(vs[a], vs[b])
            q = lp.point_at(float(np.mod(s, lp.length)))
        else:
            q = 0.5 * (xy[u] + xy[v])
        mids[key] = len(pts)
        pts.append(q)
        return mids[key]

    blocks = []
    for f in faces:
        n = len(f)
        c = len(pts)
        pts.append(xy[f].mean(axis=0))
        m = [mid(f[k], f[(k + 1) % n]) for k in range(n)]
        for k in range(n):
            blocks.append([f[k], m[k], c, m[k - 1]])
    return np.array(pts), np.array(blocks, dtype=np.int64)


def _chord(faces: list[list[int]], owner: dict[tuple[int, int], list[tuple[int, int]]], t: int, k: int
           ) -> tuple[list[tuple[int, int]], int | None] | None:
    """The chord from triangle ``t`` across its side ``k``: the face sides it crosses and its end.

    It goes straight on through quads (in by one side, out by the opposite one) and ends at a
    triangle (returned) or at a side on the boundary (``None``). ``None`` instead of a pair if
    it crosses a side twice, or if it would leave a midpoint with fewer than 3 edges (a chord
    straight onto the boundary or onto an adjacent triangle, crossing no quad).
    """
    f = faces[t]
    u, v = f[k], f[(k + 1) % 3]
    crossed: list[tuple[int, int]] = []
    seen: set[tuple[int, int]] = set()
    face = t
    while True:
        key = (min(u, v), max(u, v))
        if key in seen:
            return None
        seen.add(key)
        crossed.append(key)
        other = [fi for fi, _ in owner[key] if fi != face]
        if not other:
            return (crossed, None) if len(crossed) > 1 else None
        nb = other[0]
        if len(faces[nb]) == 3:
            return (crossed, nb) if len(crossed) > 1 and nb != t else None
        q = faces[nb]
        i = next(j for j in range(4) if {q[j], q[(j + 1) % 4]} == {u, v})
        u, v = q[(i + 2) % 4], q[(i + 3) % 4]
        face = nb


def _chord_ends(c: tuple) -> set[int]:
    """The triangles a candidate chord pairs: its own and the one (or, split in three, the ones) at its far end."""
    return {c[1]} | (set(c[2]) if isinstance(c[2], tuple) else {c[2]} - {None})


def _chord_order(c: tuple) -> tuple[int, int, int]:
    """Shortest chords first, then by triangle and side: the order both pairings try them in."""
    return c[0], c[1], c[4]


def _match(tris: list[int], cands: list[tuple[int, int, int | None, list[tuple[int, int]], int]]
           ) -> list[list[tuple[int, int]]] | set[int]:
    """Chords pairing every triangle (no triangle twice, no side crossed twice), or the unpaired triangles.

    Greedy, shortest chords first; then a bounded, seeded repair: an unpaired triangle takes
    the chord of its that conflicts with the fewest chosen ones, those are dropped, and the
    freed triangles are paired greedily again.
    """
    cands = sorted(cands, key=_chord_order)
    
    by_tri: dict[int, list[int]] = {}
    ends = [_chord_ends(c) for c in cands]
    for ci, e in enumerate(ends):
        for t in e:
            by_tri.setdefault(t, []).append(ci)
    if any(t not in by_tri for t in tris):
        return {t for t in tris if t not in by_tri}
    sides = [set(c[3]) for c in cands]
    chosen: set[int] = set()
    tri_of: dict[int, int] = {}  # triangle -> chosen chord
    side_of: dict[tuple[int, int], int] = {}

    def free(ci: int) -> bool:
        return not (ends[ci] & tri_of.keys()) and not any(e in side_of for e in sides[ci])

    def take(ci: int) -> None:
        chosen.add(ci)
        for t in ends[ci]:
            tri_of[t] = ci
        for e in sides[ci]:
            side_of[e] = ci

    def drop(ci: int) -> None:
        chosen.discard(ci)
        for t in ends[ci]:
            tri_of.pop(t, None)
        for e in sides[ci]:
            side_of.pop(e, None)

    def greedy() -> None:
        for ci in range(len(cands)):
            if ci not in chosen and free(ci):
                take(ci)

    greedy()
    rng = np.random.default_rng(constants.AUTOTOPO_MATCH_SEED)
    for _ in range(constants.AUTOTOPO_MATCH_REPAIRS):
        open_ = [t for t in tris if t not in tri_of]
        if not open_:
            break
        t = open_[int(rng.integers(len(open_)))]
        opts = by_tri[t]
        cost = [len({tri_of[u] for u in ends[ci] if u in tri_of} | {side_of[e] for e in sides[ci] if e in side_of})
                for ci in opts]
        best = [ci for ci, c in zip(opts, cost) if c == min(cost)]
        ci = best[int(rng.integers(len(best)))]
        for cj in {tri_of[u] for u in ends[ci] if u in tri_of} | {side_of[e] for e in sides[ci] if e in side_of}:
            drop(cj)
        take(ci)
        greedy()
    open_ = {t for t in tris if t not in tri_of}
    if open_:
        return open_
    return [cands[ci][3] for ci in sorted(chosen)]


def _exact_match(tris: list[int], cands: list[tuple[int, int, int | None, list[tuple[int, int]], int]],
                 limit: int) -> list[list[tuple[int, int]]] | None:
    """Chords pairing every triangle, by exhaustive search, or ``None`` (none exists, or ``limit`` steps).

    The pairing is an exact cover: every triangle is the end of exactly one chosen chord, every
    side is crossed by at most one. Knuth's Algorithm X (with the sides as secondary columns)
    branches on the triangle with the fewest chords left, trying its shortest chords first, so
    it finds a pairing whenever one exists within ``limit`` steps; the greedy search of
    :func:`_match` can miss one (a lonely triangle whose only chords are taken by chords that
    have alternatives).
    """
    order = sorted(range(len(cands)), key=lambda ci: _chord_order(cands[ci]))
    cols: dict[object, set[int]] = {}
    rows: dict[int, list[object]] = {}
    for ci in order:
        c = cands[ci]
        rows[ci] = [("t", t) for t in sorted(_chord_ends(c))] + [("s", e) for e in sorted(set(c[3]))]
        for col in rows[ci]:
            cols.setdefault(col, set()).add(ci)
    primary = {("t", t) for t in tris}
    if any(col not in cols for col in primary):
        return None
    rank = {ci: k for k, ci in enumerate(order)}
    steps = 0
    solution: list[int] = []

    def select(ci: int) -> list[set[int]]:
        removed = []
        for col in rows[ci]:
            for cj in cols[col]:
                for other in rows[cj]:
                    if other != col:
                        cols[other].discard(cj)
            removed.append(cols.pop(col))
        return removed

    def deselect(ci: int, removed: list[set[int]]) -> None:
        for col in reversed(rows[ci]):
            cols[col] = removed.pop()
            for cj in cols[col]:
                for other in rows[cj]:
                    if other != col:
                        cols[other].add(cj)

    def search() -> bool | None:
        nonlocal steps
        open_ = [col for col in primary if col in cols]
        if not open_:
            return True
        steps += 1
        if steps > limit:
            return None
        col = min(open_, key=lambda k: (len(cols[k]), k))
        for ci in sorted(cols[col], key=rank.__getitem__):
            solution.append(ci)
            removed = select(ci)
            found = search()
            deselect(ci, removed)
            if found is None:
                return None
            if found:
                return True
            solution.pop()
        return False

    if not search():
        return None
    return [cands[ci][3] for ci in sorted(solution, key=rank.__getitem__)]


def _candidates(faces: list[list[int]]) -> tuple[dict[tuple[int, int], list[tuple[int, int]]], list[int], list[tuple]]:
    """Side -> (face, local side) owners, the triangles, and every triangle's chords."""
    owner: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for fi, f in enumerate(faces):
        for k in range(len(f)):
            u, v = f[k], f[(k + 1) % len(f)]
            owner.setdefault((min(u, v), max(u, v)), []).append((fi, k))
    tris = [fi for fi, f in enumerate(faces) if len(f) == 3]
    cands = []
    for t in tris:
        f = faces[t]
        for k in range(3):
            c = _chord(faces, owner, t, k)
            if c is not None:
                cands.append((len(c[0]), t, c[1], c[0], k))
            key = (min(f[k], f[(k + 1) % 3]), max(f[k], f[(k + 1) % 3]))
            if len(owner[key]) == 1:
                # a midpoint on the triangle's own wall side: only as one side of a split in
                # three (alone it would leave a flat or reflex corner on the wall)
                cands.append((-1, t, None, [key], k))
            elif c is None:
                u = next(g for g, _ in owner[key] if g != t)
                if len(faces[u]) == 3:
                    # onto an adjacent triangle: only as one side of a split in three (the
                    # midpoint then has 3 edges); that triangle becomes a quad
                    cands.append((-1, t, u, [key], k))
    return owner, tris, cands


def _merge_lonely(xy: np.ndarray, faces: list[list[int]], owner: dict[tuple[int, int], list[tuple[int, int]]],
                  lonely: set[int], constraints: set[tuple[int, int]]) -> bool:
    """Merge each triangle that no chord can leave with a neighbouring triangle into a convex quad.

    Such a triangle (two sides on walls, the third onto a triangle) would otherwise force the
    midpoint split of every face. Merged faces are emptied in place (``[]``); True if any.
    """
    merged = False
    for t in sorted(lonely):
        f = faces[t]
        if len(f) != 3:
            continue
        for k in range(3):
            a, b, c = f[k], f[(k + 1) % 3], f[(k + 2) % 3]
            key = (min(a, b), max(a, b))
            other = [g for g, _ in owner.get(key, []) if g != t]
            if key in constraints or not other or len(faces[other[0]]) != 3:
                continue
            g = faces[other[0]]
            d = next(v for v in g if v not in (a, b))
            quad = [a, d, b, c]
            if (_angles(xy[quad]) < 180.0).all():
                faces[t] = quad
                faces[other[0]] = []
                merged = True
                break
    return merged


def _with_triples(cands: list[tuple], xy: np.ndarray, faces: list[list[int]]) -> list[tuple]:
    """``cands`` plus, for each triangle with a chord on each side, the three together (split in three).

    A side of a split in three may also be a wall side (its midpoint is then shared by two
    blocks) or a side onto an adjacent triangle, which becomes a quad (both marked ``-1`` in
    ``cands``: never chords on their own).
    """
    out = [c for c in cands if c[0] >= 0]
    mine: dict[int, dict[int, tuple]] = {}
    for c in sorted(cands, key=lambda z: -z[0]):  # a proper chord of a side before its -1 entry
        mine.setdefault(c[1], {}).setdefault(c[4], c)
    for t, cs in mine.items():
        # a sliver split in three gives flat corners at its side midpoints
        if len(cs) == 3 and _angles(xy[faces[t]]).min() >= constants.AUTOTOPO_TRIPLE_MIN_DEG:
            crossed = [e for c in cs.values() for e in c[3]]
            far = [c[2] for c in cs.values() if c[2] is not None]
            if len(set(crossed)) == len(crossed) and len(set(far)) == len(far):
                out.append((constants.AUTOTOPO_TRIPLE_COST + len(crossed), t, tuple(far), crossed, 3))
    return out


def chord_split(domain: Domain, xy: np.ndarray, vl: np.ndarray, vs: np.ndarray, faces: list[list[int]],
                walls: dict[tuple[int, int], int], constraints: set[tuple[int, int]] = frozenset()) -> tuple[np.ndarray, np.ndarray] | None:
    """All quads by splitting only along chords that pair the triangles, or ``None``.

    Every triangle is paired with another triangle, or with the boundary, by a chord through
    quads; a midpoint is put on every side a chord crosses, each crossed quad is split in two
    (in four where two chords cross), and each triangle becomes a quad with the midpoint of
    its crossed side as fourth corner (moved a quarter of the way along the chord, so that the
    corner there is not flat). Quads no chord crosses stay whole, so there are far fewer
    blocks than after :func:`split_faces`. ``None`` when some triangle cannot be paired
    (chords are chosen greedily, shortest first, no side crossed twice).
    """
    faces = [list(f) for f in faces]
    for _ in range(constants.AUTOTOPO_MATCH_MERGE_ROUNDS):
        owner, tris, cands = _candidates(faces)
        # a triangle that nothing could pair is merged with a neighbouring triangle first
        both = _with_triples(cands, xy, faces)
        paired = {t for c in both for t in _chord_ends(c)}
        if _merge_lonely(xy, faces, owner, set(tris) - paired, constraints):
            faces = [f for f in faces if f]
            continue
        chosen = _match(tris, both)
        if not isinstance(chosen, set):
            break
        # an unpaired triangle is merged with a neighbouring triangle (a convex quad) and the
        # pairing is tried again; if none can be, the exhaustive search may still pair them all
        if not _merge_lonely(xy, faces, owner, chosen, constraints):
            chosen = _exact_match(tris, both, constants.AUTOTOPO_MATCH_EXACT_STEPS)
            if chosen is None:
                return None
            break
        faces = [f for f in faces if f]
    else:
        owner, tris, cands = _candidates(faces)
        chosen = _exact_match(tris, _with_triples(cands, xy, faces), constants.AUTOTOPO_MATCH_EXACT_STEPS)
        if chosen is None:
            return None
    used = {e for crossed in chosen for e in crossed}
    pts = [q for q in xy]
    mids: dict[tuple[int, int], int] = {}
    for key in used:
        u, v = key
        if (u, v) in walls or (v, u) in walls:
            a, b = (u, v) if (u, v) in walls else (v, u)
            lp = domain.loops[walls[(a, b)]]
            q = lp.point_at(float(np.mod(vs[a] + 0.5 * lp.arc_length(vs[a], vs[b]), lp.length)))
        else:
            q = 0.5 * (xy[u] + xy[v])
        mids[key] = len(pts)
        pts.append(q)
    # the midpoint of a triangle's one crossed side: pulled along the chord into the quad beyond
    for fi, f in enumerate(faces):
        if len(f) != 3:
            continue
        marked = [(min(f[k], f[(k + 1) % 3]), max(f[k], f[(k + 1) % 3])) for k in range(3)]
        marked = [e for e in marked if e in mids]
        if len(marked) != 1 or len(owner[marked[0]]) != 2:
            continue
        q = faces[next(g for g, _ in owner[marked[0]] if g != fi)]
        if len(q) == 3:  # the triangle beyond is split in three: towards its centre
            m = mids[marked[0]]
            pts[m] = pts[m] + constants.AUTOTOPO_CHORD_PULL * (xy[q].mean(axis=0) - pts[m])
            continue
        i = next(j for j in range(4) if {q[j], q[(j + 1) % 4]} == set(marked[0]))
        far = (min(q[(i + 2) % 4], q[(i + 3) % 4]), max(q[(i + 2) % 4], q[(i + 3) % 4]))
        if far in mids:
            m = mids[marked[0]]
            pts[m] = pts[m] + constants.AUTOTOPO_CHORD_PULL * (pts[mids[far]] - pts[m])
    P = np.array(pts)
    blocks = []
    for f in faces:
        n = len(f)
        marks = [k for k in range(n) if (min(f[k], f[(k + 1) % n]), max(f[k], f[(k + 1) % n])) in mids]
        m = {k: mids[(min(f[k], f[(k + 1) % n]), max(f[k], f[(k + 1) % n]))] for k in marks}
        if n == 3 and len(marks) == 1:
            k = marks[0]
            blocks.append([f[k], m[k], f[(k + 1) % 3], f[(k + 2) % 3]])
        elif n == 3 and len(marks) == 3:
            P = np.vstack([P, xy[f].mean(axis=0)])
            c = len(P) - 1
            for k in range(3):
                blocks.append([f[k], m[k], c, m[(k - 1) % 3]])
        elif n == 3:
            return None
        elif not marks:
            blocks.append(list(f))
        elif len(marks) == 2 and (marks[1] - marks[0]) == 2:
            i = marks[0]
            g = f[i:] + f[:i]  # marked sides 0 and 2 of g
            m0, m2 = m[i], m[(i + 2) % 4]
            blocks.append([g[0], m0, m2, g[3]])
            blocks.append([m0, g[1], g[2], m2])
        elif len(marks) == 4:
            P = np.vstack([P, xy[f].mean(axis=0)])
            c = len(P) - 1
            for k in range(4):
                blocks.append([f[k], m[k], c, m[(k - 1) % 4]])
        else:
            return None
    return P, np.array(blocks, dtype=np.int64)

"""Triangles to quad blocks: merge good triangle pairs, then split every face into quads."""

from __future__ import annotations

import numpy as np

from ... import constants
from ...geometry.domain import Domain

__all__ = ["pair_triangles", "split_faces"]


def _angles(poly: np.ndarray) -> np.ndarray:
    nxt = np.roll(poly, -1, axis=0) - poly
    prv = np.roll(poly, 1, axis=0) - poly
    cross = nxt[:, 0] * prv[:, 1] - nxt[:, 1] * prv[:, 0]
    return np.degrees(np.mod(np.arctan2(cross, (nxt * prv).sum(axis=1)), 2 * np.pi))


def pair_triangles(xy: np.ndarray, tri: np.ndarray, constraints: set[tuple[int, int]]) -> list[list[int]]:
    """Faces (CCW vertex lists of 3 or 4) after greedily merging triangle pairs into quads.

    A pair across an unconstrained edge is merged when the quad is convex with every corner
    within ``AUTOTOPO_PAIR_MAX_DEV_DEG`` of 90 degrees, best pairs first.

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
        if (ang >= 180.0).any():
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

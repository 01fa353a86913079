"""Target block size along the boundary and in the domain, from the medial axis."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ... import constants
from ...geometry.domain import Domain
from ...geometry.loop import Loop
from ...medial.graph import MedialGraph

__all__ = ["medial_tree", "loop_density", "grade"]


def medial_tree(graph: MedialGraph) -> tuple[cKDTree | None, np.ndarray]:
    """KD-tree of the medial samples on chains that do not end at a leaf, and their radii.

    Leaf chains run into convex corners where the radius falls to zero; keeping them would
    make every box corner demand tiny blocks. With no such chain, all chains are used.

    Examples
    --------
    >>> from mbtopo.geometry import Domain, naca
    >>> from mbtopo.medial import medial_axis
    >>> d = Domain.with_farfield([naca("0012", n=40)], "box:5")
    >>> tree, r = medial_tree(medial_axis(d))
    >>> tree is not None and bool((r > 0).all())
    True
    """
    deg = graph.node_degree
    keep = []
    for c in range(graph.n_chains):
        a, b = graph.chain_nodes[c]
        if deg[a] != 1 and deg[b] != 1:
            keep.append(c)
    if not keep:
        keep = list(range(graph.n_chains))
    pts, rad = [], []
    for c in keep:
        xy, r = graph.chain(c)
        pts.append(xy)
        rad.append(r)
    if not pts:
        return None, np.zeros(0)
    xy = np.vstack(pts)
    r = np.concatenate(rad)
    ok = r > 0
    if not ok.any():
        return None, np.zeros(0)
    xy, r = xy[ok], r[ok]
    # a node shared by chains is a sample of each (with each edge's radius); sorted samples make
    # the nearest-sample query break such ties the same way whatever the order of the chains
    order = np.lexsort((r, xy[:, 1], xy[:, 0]))
    return cKDTree(xy[order]), r[order]


def grade(s: np.ndarray, h: np.ndarray, length: float, g: float) -> np.ndarray:
    """Limit ``h`` along a closed loop so that it grows at most ``g`` per unit arclength.

    Examples
    --------
    >>> grade(np.array([0.0, 1.0, 2.0, 3.0]), np.array([0.1, 9.0, 9.0, 9.0]), 4.0, 0.5).tolist()
    [0.1, 0.6, 1.1, 0.6]
    """
    out = h.copy()
    n = len(s)
    for _ in range(2):
        for k in range(1, 2 * n):
            i, j = k % n, (k - 1) % n
            ds = (s[i] - s[j]) % length
            out[i] = min(out[i], out[j] + g * ds)
        for k in range(2 * n - 2, -1, -1):
            i, j = k % n, (k + 1) % n
            ds = (s[j] - s[i]) % length
            out[i] = min(out[i], out[j] + g * ds)
    return out


def loop_density(domain: Domain, loop: Loop, tree: cKDTree | None, rad: np.ndarray, *,
                 density: float, min_gap_blocks: int, hmax: float) -> tuple[np.ndarray, np.ndarray]:
    """Target block size ``h`` at every loop point, and the loop points' arclengths.

    ``h`` is the triangle size, ``AUTOTOPO_SPLIT_SIZE_FACTOR`` times the block size (the
    midpoint split halves every side); it is the smallest of: ``F * AUTOTOPO_LFS_FACTOR * lfs / density`` (``lfs`` the distance to
    the medial axis), ``2 r / min_gap_blocks`` (``r`` the radius of the nearest medial
    sample, so a gap of width 2r gets that many blocks), the turning limit
    ``F * AUTOTOPO_MAX_TURN / curvature`` and ``hmax`` (``F`` the split factor); then graded along the loop.

    Examples
    --------
    >>> from mbtopo.geometry import Domain, naca
    >>> from mbtopo.medial import medial_axis
    >>> d = Domain.with_farfield([naca("0012", n=40)], "box:5")
    >>> tree, r = medial_tree(medial_axis(d))
    >>> h, s = loop_density(d, d.elements[0], tree, r, density=1.0, min_gap_blocks=1, hmax=1.0)
    >>> bool((h > 0).all() and (h <= 1.0).all())
    True
    """
    pts = loop.points
    s = loop.arclength[:-1]
    h = np.full(len(pts), hmax)
    if tree is not None:
        dist, idx = tree.query(pts)
        lfs = np.maximum(dist, 1e-300)
        h = np.minimum(h, constants.AUTOTOPO_SPLIT_SIZE_FACTOR * constants.AUTOTOPO_LFS_FACTOR * lfs / density)
        h = np.minimum(h, 2.0 * rad[idx] / max(1, min_gap_blocks))
    # curvature: turning at a point over the mean of its two neighbouring segments
    seg = np.hypot(*np.diff(np.vstack([pts, pts[:1]]), axis=0).T)
    half = 0.5 * (seg + np.roll(seg, 1))
    turn = np.abs(loop.turning_angles())
    smooth = turn < constants.FEATURE_TURN_ANGLE  # sharp corners are vertices, not curvature
    with np.errstate(divide="ignore"):
        hc = np.where(smooth & (turn > 0), constants.AUTOTOPO_SPLIT_SIZE_FACTOR * constants.AUTOTOPO_MAX_TURN * half / np.maximum(turn, 1e-300), np.inf)
    h = np.minimum(h, hc)
    h = np.maximum(h, constants.AUTOTOPO_MIN_SIZE_REL * domain.diagonal)
    h = grade(s, h, loop.length, constants.AUTOTOPO_GRADING)
    return h, s


def interior_size(xy: np.ndarray, bpts: np.ndarray, bh: np.ndarray, hmax: float) -> np.ndarray:
    """Size at points ``xy``: ``min_b (h_b + g |x - b|)`` over boundary vertices, capped at ``hmax``.

    Examples
    --------
    >>> interior_size(np.array([[1.0, 0.0]]), np.array([[0.0, 0.0]]), np.array([0.1]), 9.0).round(3).tolist()
    [0.9]
    """
    q = np.atleast_2d(xy)
    out = np.full(len(q), hmax)
    for k0 in range(0, len(q), 2048):
        d = np.hypot(q[k0:k0 + 2048, None, 0] - bpts[None, :, 0], q[k0:k0 + 2048, None, 1] - bpts[None, :, 1])
        out[k0:k0 + 2048] = np.minimum(hmax, (bh[None, :] + constants.AUTOTOPO_INTERIOR_GRADING * d).min(axis=1))
    return out

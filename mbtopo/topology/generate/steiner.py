"""Interior points for the triangulation: centres of a quadtree graded by the size field."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ...geometry.domain import Domain
from ...geometry.validate import point_in_loop
from .sizing import interior_size

__all__ = ["inside_domain", "quadtree_points", "encroaching"]

_MAX_CELLS = 400_000


def inside_domain(domain: Domain, xy: np.ndarray, holes: list[np.ndarray] | None = None) -> np.ndarray:
    """Whether points are inside the outer loop and outside every element (or given hole polygons).

    Examples
    --------
    >>> from mbtopo.geometry import Loop
    >>> d = Domain(Loop("b", [[0, 0], [2, 0], [2, 2], [0, 2]], kind="outer"))
    >>> inside_domain(d, np.array([[1.0, 1.0], [3.0, 1.0]])).tolist()
    [True, False]
    """
    ok = point_in_loop(xy, domain.outer)
    for h in (holes if holes is not None else [e.points for e in domain.elements]):
        ok &= ~point_in_loop(xy, h)
    return ok


def encroaching(q: np.ndarray, a: np.ndarray, b: np.ndarray, factor: float = 1.05) -> np.ndarray:
    """Points of ``q`` inside the diametral circle (times ``factor``) of any segment a-b.

    Examples
    --------
    >>> encroaching(np.array([[0.5, 0.1], [0.5, 2.0]]), np.array([[0.0, 0.0]]), np.array([[1.0, 0.0]])).tolist()
    [True, False]
    """
    if len(q) == 0 or len(a) == 0:
        return np.zeros(len(q), dtype=bool)
    mid = 0.5 * (a + b)
    rad = 0.5 * np.hypot(*(b - a).T) * factor
    tree = cKDTree(q)
    bad = np.zeros(len(q), dtype=bool)
    for k in range(len(mid)):
        for j in tree.query_ball_point(mid[k], rad[k]):
            bad[j] = True
    return bad


def quadtree_points(domain: Domain, bpts: np.ndarray, bh: np.ndarray, hmax: float,
                    holes: list[np.ndarray] | None = None) -> np.ndarray:
    """Centres of the leaves of a quadtree whose cells are no larger than the local size.

    Only centres inside the domain and at least half the local size from every boundary
    vertex are kept.

    Examples
    --------
    >>> from mbtopo.geometry import Loop
    >>> d = Domain(Loop("b", [[0, 0], [4, 0], [4, 4], [0, 4]], kind="outer"))
    >>> 10 <= len(quadtree_points(d, np.array([[0.0, 0.0]]), np.array([4.0]), 1.0)) <= 16
    True
    """
    x0, y0, x1, y1 = domain.bbox
    side = max(x1 - x0, y1 - y0)
    cells = np.array([[0.5 * (x0 + x1), 0.5 * (y0 + y1)]])
    size = side
    leaves: list[np.ndarray] = []
    for _ in range(40):
        if len(cells) == 0:
            break
        h = interior_size(cells, bpts, bh, hmax)
        split = size > h
        leaves.append(cells[~split])
        c = cells[split]
        q = 0.25 * size
        cells = np.vstack([c + [-q, -q], c + [q, -q], c + [-q, q], c + [q, q]])
        size *= 0.5
        if len(cells) > _MAX_CELLS:
            break
    pts = np.vstack(leaves) if leaves else np.zeros((0, 2))
    if len(pts) == 0:
        return pts
    pts = pts[inside_domain(domain, pts, holes)]
    if len(pts) == 0:
        return pts
    h = interior_size(pts, bpts, bh, hmax)
    # a fixed-seed jitter of 5 % of the size breaks the cocircular lattice that makes the
    # Delaunay triangulation degenerate (flat triangles, dropped points)
    rng = np.random.default_rng(20240605)
    pts = pts + rng.uniform(-0.05, 0.05, size=pts.shape) * h[:, None]
    d, _ = cKDTree(bpts).query(pts)
    keep = (d >= 0.5 * h) & inside_domain(domain, pts, holes)
    return pts[keep]

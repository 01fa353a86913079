"""Transfinite interpolation of one block from its four edge node arrays (ALGORITHMS.md 6.2)."""

from __future__ import annotations

import numpy as np

from .. import constants
from ..errors import GridError

__all__ = ["tfi", "normalised_arclength"]


def normalised_arclength(nodes: np.ndarray) -> np.ndarray:
    """Cumulative chord length of a node array, scaled to run from 0 to 1.

    Examples
    --------
    >>> normalised_arclength(np.array([[0.0, 0], [1, 0], [3, 0]])).tolist()
    [0.0, 0.3333333333333333, 1.0]
    """
    d = np.hypot(*np.diff(nodes, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(d)])
    if s[-1] <= 0:
        raise GridError("an edge of zero length cannot be interpolated")
    s /= s[-1]
    s[-1] = 1.0
    return s


def _edge(name: str, a: np.ndarray, n: int | None) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 2 or len(a) < 2:
        raise GridError(f"TFI {name} edge must be an (n >= 2, 2) array, got shape {a.shape}")
    if n is not None and len(a) != n:
        raise GridError(f"TFI {name} edge has {len(a)} nodes, its opposite edge {n}")
    if not np.isfinite(a).all():
        raise GridError(f"TFI {name} edge has non-finite coordinates")
    return a


def tfi(bottom: np.ndarray, right: np.ndarray, top: np.ndarray, left: np.ndarray, *,
        tol: float = constants.ON_LOOP_REL) -> np.ndarray:
    """Linear (Coons) TFI with boundary-blended parameters.

    Parameters
    ----------
    bottom, top : ndarray, shape (ni, 2)
        Nodes of the j = 0 and j = nj - 1 edges, both in the direction of increasing i.
    left, right : ndarray, shape (nj, 2)
        Nodes of the i = 0 and i = ni - 1 edges, both in the direction of increasing j.
    tol : float
        Corners of adjacent edges must agree to ``tol`` times the block's size.

    Returns
    -------
    ndarray, shape (ni, nj, 2)
        The block; its edge nodes are the given nodes, bit for bit.

    Raises
    ------
    GridError
        Shapes differ between opposite edges, or the edges do not meet at the corners.

    Notes
    -----
    s_ij and t_ij are the intersection, in the unit square, of the line from (s_B(i), 0) to
    (s_T(i), 1) with the line from (0, t_L(j)) to (1, t_R(j)); s_B, s_T, t_L and t_R are the
    normalised arclengths of the edge nodes. The interpolant uses the NODES of the edges, so a
    rectangle with uniform (or any product) distribution is the bilinear map exactly.

    Examples
    --------
    >>> b = np.array([[0.0, 0], [1, 0], [2, 0]]); t = b + [0, 1]
    >>> l = np.array([[0.0, 0], [0, 1]]); r = l + [2, 0]
    >>> tfi(b, r, t, l)[1, 1].tolist()
    [1.0, 1.0]
    """
    bottom = _edge("bottom", bottom, None)
    top = _edge("top", top, len(bottom))
    left = _edge("left", left, None)
    right = _edge("right", right, len(left))
    size = max(np.ptp(np.vstack([bottom, top, left, right]), axis=0).max(), 1e-300)
    corners = {"bottom-left": (bottom[0], left[0]), "bottom-right": (bottom[-1], right[0]),
               "top-left": (top[0], left[-1]), "top-right": (top[-1], right[-1])}
    for name, (p, q) in corners.items():
        if np.hypot(*(p - q)) > tol * size:
            raise GridError(f"TFI edges do not meet at the {name} corner: {p.tolist()} vs {q.tolist()}")
    sb = normalised_arclength(bottom)[:, None]
    st = normalised_arclength(top)[:, None]
    tl = normalised_arclength(left)[None, :]
    tr = normalised_arclength(right)[None, :]
    ds = st - sb
    dt = tr - tl
    den = 1.0 - ds * dt
    s = (sb + tl * ds) / den
    t = (tl + sb * dt) / den
    s3 = s[..., None]
    t3 = t[..., None]
    x00, x10, x01, x11 = bottom[0], bottom[-1], top[0], top[-1]
    x = ((1 - s3) * left[None, :, :] + s3 * right[None, :, :]
         + (1 - t3) * bottom[:, None, :] + t3 * top[:, None, :]
         - ((1 - s3) * (1 - t3) * x00 + s3 * (1 - t3) * x10 + (1 - s3) * t3 * x01 + s3 * t3 * x11))
    x[:, 0] = bottom
    x[:, -1] = top
    x[0, :] = left
    x[-1, :] = right
    return np.ascontiguousarray(x)

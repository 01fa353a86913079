"""The kernel arrays of a topology, normalised and checked before they reach mbtopo._core."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ProcessingError

_SPEC = {
    "points": (np.float64, 3),
    "curve_interior": (np.uint8, 1),
    "curve_ends": (np.int64, 2),
    "vertex_xy": (np.float64, 2),
    "vertex_free": (np.uint8, 1),
    "block_corners": (np.int64, 2),
    "block_sides": (np.int64, 3),
}


def kernel_arrays(topology: Any) -> dict[str, np.ndarray]:
    """``topology.kernel_arrays()`` as C-contiguous arrays of the contract's dtypes.

    Raises
    ------
    ProcessingError
        The object has no ``kernel_arrays``, an array is missing, of the wrong rank, or not
        finite.
    """
    getter = getattr(topology, "kernel_arrays", None)
    if getter is None:
        raise ProcessingError(f"expected a Topology (with kernel_arrays()), got {type(topology).__name__}")
    raw = getter()
    out: dict[str, np.ndarray] = {}
    for key, (dtype, ndim) in _SPEC.items():
        if key not in raw:
            raise ProcessingError(f"kernel arrays: missing {key!r}")
        a = np.ascontiguousarray(raw[key], dtype=dtype)
        if a.ndim != ndim:
            raise ProcessingError(f"kernel arrays: {key!r} must have {ndim} dimensions, got shape {a.shape}")
        if dtype == np.float64 and not np.isfinite(a).all():
            raise ProcessingError(f"kernel arrays: {key!r} has non-finite values")
        out[key] = a
    return out


def wall_tangents(topology: Any) -> np.ndarray | None:
    """Exact unit tangents of every exterior curve at its two ends, pointing into the curve.

    ``(nc, 2, 2)``: entry ``[c, 0]`` is at the curve's start (arclength ``s0`` on its loop,
    tangent of the loop segment after ``s0``), ``[c, 1]`` at its end (minus the tangent of the
    segment before ``s1``); NaN for interior curves. None if the object has no geometry
    (``curve_loop``/``domain``), in which case the kernel uses the polyline tangent.
    """
    getter = getattr(topology, "curve_loop", None)
    domain = getattr(topology, "domain", None)
    if getter is None or domain is None:
        return None
    nc = int(topology.n_curves)
    out = np.full((nc, 2, 2), np.nan)
    for c in range(nc):
        info = getter(c)
        if info is None:
            continue
        lp, s0, s1 = info
        loop = domain.loops[lp]
        out[c, 0] = loop.tangent_at(s0, +1)
        out[c, 1] = -np.asarray(loop.tangent_at(s1, -1))
    return np.ascontiguousarray(out)


def corner_targets(arrays: dict[str, np.ndarray], theta: np.ndarray, corner_block: np.ndarray,
                   corner_index: np.ndarray) -> np.ndarray:
    """Equal-angle targets ``alpha_v / k_v`` of every block corner, ``(nb, 4)`` radians.

    ``k_v`` is the number of corners at vertex ``v`` that carry a C_v term and ``alpha_v`` the
    sum of their angles: ``2 pi`` at a free vertex, the measured (move-invariant) sum at a
    vertex on the geometry. Corners without a term get pi/2 (unused).
    """
    nb = arrays["block_corners"].shape[0]
    target = np.full((nb, 4), np.pi / 2)
    verts = arrays["block_corners"][corner_block, corner_index]
    free = arrays["vertex_free"].astype(bool)
    for v in np.unique(verts):
        sel = verts == v
        alpha = 2 * np.pi if free[v] else float(theta[sel].sum())
        target[corner_block[sel], corner_index[sel]] = alpha / int(sel.sum())
    return target

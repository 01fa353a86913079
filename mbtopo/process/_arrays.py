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

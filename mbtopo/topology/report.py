"""Summary figures of a topology: corner angles, valences, the report of ``mbtopo check``."""

from __future__ import annotations

from typing import Any

import numpy as np

from .model import Topology
from .validate import diagnostics, euler_sums

__all__ = ["oriented_sides", "corner_angles", "corner_angle_stats", "valence_histogram", "check_report"]


def oriented_sides(topo: Topology) -> np.ndarray:
    """(nb, 4, p, 2) points of every block side, each read from corner s to corner s+1.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> oriented_sides(two_block_shape(p=3, amp=0.0))[0, 1].tolist()
    [[1.0, 0.0], [1.0, 0.5], [1.0, 1.0]]
    """
    sides = topo.kernel_arrays()["block_sides"]
    pts = topo.curve_points[sides[:, :, 0]]
    rev = sides[:, :, 1].astype(bool)
    return np.where(rev[:, :, None, None], pts[:, :, ::-1], pts)


def corner_angles(topo: Topology) -> np.ndarray:
    """(nb, 4) interior angle of each block corner, degrees, in [0, 360).

    Measured inside the block, counter-clockwise from the first segment of the side leaving the
    corner (side s) to the first segment, read from the corner, of the side arriving at it
    (side s-1). A convex corner is below 180.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> corner_angles(two_block_shape(p=5, amp=0.0)).round(9).tolist()
    [[90.0, 90.0, 90.0, 90.0], [90.0, 90.0, 90.0, 90.0]]
    """
    P = oriented_sides(topo)
    out = P[:, :, 1] - P[:, :, 0]
    prev = np.roll(P, 1, axis=1)
    back = prev[:, :, -2] - prev[:, :, -1]
    cross = out[..., 0] * back[..., 1] - out[..., 1] * back[..., 0]
    dot = (out * back).sum(axis=-1)
    return np.degrees(np.mod(np.arctan2(cross, dot), 2.0 * np.pi))


def corner_angle_stats(topo: Topology) -> dict[str, float]:
    """``min``, ``max``, ``mean_abs_dev_from_90`` and ``max_abs_dev_from_90`` of the corner angles (degrees).

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> corner_angle_stats(two_block_shape(p=5, amp=0.0))["max_abs_dev_from_90"] < 1e-9
    True
    """
    a = corner_angles(topo).ravel()
    dev = np.abs(a - 90.0)
    return {"min": float(a.min()), "max": float(a.max()), "mean_abs_dev_from_90": float(dev.mean()),
            "max_abs_dev_from_90": float(dev.max())}


def valence_histogram(topo: Topology, which: str = "all") -> dict[str, int]:
    """How many vertices have each valence (number of curve ends at the vertex).

    Parameters
    ----------
    which : {"all", "free", "fixed"}
        Which vertices to count.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> valence_histogram(two_block_shape())
    {'2': 4, '3': 2}
    """
    if which not in ("all", "free", "fixed"):
        raise ValueError(f"which must be 'all', 'free' or 'fixed', not {which!r}")
    d = topo.vertex_valence
    if which != "all":
        d = d[topo.vertex_fixed == (which == "fixed")]
    vals, counts = np.unique(d, return_counts=True)
    return {str(int(v)): int(c) for v, c in zip(vals, counts)}


def check_report(topo: Topology) -> dict[str, Any]:
    """The report printed by ``mbtopo check``: validity, errors and summary figures.

    Examples
    --------
    >>> from mbtopo.topology.examples import c3_naca0012
    >>> r = check_report(c3_naca0012(p=10, n=30))
    >>> r["valid"], r["n_blocks"], r["n_free_vertices"], r["valence_histogram"]
    (True, 3, 0, {'2': 2, '3': 3, '5': 1})
    >>> r["singularities"], r["boundary_singularities"]
    ([], [])
    """
    from .generate.report import singularity_lists

    errs = topo.errors()
    sing = singularity_lists(topo) if not errs else {"singularities": [], "boundary_singularities": []}
    return {
        "valid": not errs,
        "errors": errs,
        "n_blocks": topo.n_blocks,
        "n_curves": topo.n_curves,
        "n_interior_curves": sum(topo.curve_kind(c) == "interior" for c in range(topo.n_curves)),
        "n_vertices": topo.n_vertices,
        "n_free_vertices": int((~topo.vertex_fixed).sum()),
        "p": topo.p,
        "n_chord_classes": topo.n_chord_classes,
        "corner_angles_deg": corner_angle_stats(topo),
        "valence_histogram": valence_histogram(topo),
        "free_valence_histogram": valence_histogram(topo, "free"),
        "euler": euler_sums(topo),
        "diagnostics": diagnostics(topo),
        "domain_area": topo.domain.area,
        "singularities": sing["singularities"],
        "boundary_singularities": sing["boundary_singularities"],
    }

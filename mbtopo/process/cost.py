"""C_t of a topology and its terms, per curve and per corner, from the C++ kernel."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _core
from ._arrays import corner_targets, kernel_arrays, wall_tangents
from .weights import Weights

__all__ = ["CostBreakdown", "cost", "prepared_arrays"]


@dataclass(frozen=True)
class CostBreakdown:
    """The cost of one topology, with every term.

    Attributes
    ----------
    total, cv, cs, ce : float
        ``C_t = kv*cv + ks*cs + ke*ce`` and the unweighted elements C_v, C_s, C_e (with
        ``normalise_cs``, ``ks`` is ``weights.ks_for(p)`` and ``cs`` stays the raw C_s).
    weights : Weights
    curve_cs, curve_ce : ndarray, shape (nc,)
        C_s and C_e of each curve (zero for exterior curves).
    corner_block, corner_index : ndarray of int
        Block and local corner (0-3) of each corner that carries a C_v term.
    corner_theta : ndarray
        Interior angle of each such corner, radians in (0, 2 pi).
    corner_cost : ndarray
        Its term ``|theta - pi/2|^1.1`` (in the weights' unit).
    abar, bbar : ndarray, shape (nc,)
        Mean distances to the two opposite sides used as scales (eqs. 3-4).
    cv_floor : float
        The part of C_v no move can remove: ``sum_v k_v |alpha_v / k_v - target|^1.1`` over the
        vertices ``v`` with ``k_v`` active corners whose angles sum to ``alpha_v`` (``2 pi`` at a
        free vertex, fixed by the walls on the geometry). By convexity of ``|x|^1.1`` it is the
        smallest C_v the corners of ``v`` can reach (equal angles). Zero for ``target="equal"``
        (up to rounding). See :attr:`cv_excess`.
    """

    total: float
    cv: float
    cs: float
    ce: float
    weights: Weights
    curve_cs: np.ndarray = field(repr=False)
    curve_ce: np.ndarray = field(repr=False)
    corner_block: np.ndarray = field(repr=False)
    corner_index: np.ndarray = field(repr=False)
    corner_theta: np.ndarray = field(repr=False)
    corner_cost: np.ndarray = field(repr=False)
    abar: np.ndarray = field(repr=False)
    bbar: np.ndarray = field(repr=False)
    cv_floor: float = 0.0

    @property
    def cv_excess(self) -> float:
        """``cv - cv_floor``: C_v without its constant offset (>= 0).

        Examples
        --------
        >>> from mbtopo.process.cases import star
        >>> c = cost(star(3, p=10))  # a 3-valent free vertex: 120 degree corners at best
        >>> c.cv > 0.5, abs(c.cv_excess) < 1e-9
        (True, True)
        """
        return self.cv - self.cv_floor

    @property
    def corner_degrees(self) -> np.ndarray:
        """Corner angles in degrees.

        Examples
        --------
        >>> from mbtopo.topology.examples import two_block_shape
        >>> cost(two_block_shape(p=10, amp=0.0)).corner_degrees.round(6).tolist()
        [90.0, 90.0, 90.0, 90.0]
        """
        return np.degrees(self.corner_theta)


def cost(topology: Any, weights: Weights | None = None, *, abar: Any = None, bbar: Any = None) -> CostBreakdown:
    """Evaluate C_t = k_v C_v + k_s C_s + k_e C_e (paper eqs. 1-6) on a topology.

    Parameters
    ----------
    topology : Topology
        Any object with ``kernel_arrays()`` (see :meth:`mbtopo.topology.Topology.kernel_arrays`).
    weights : Weights, optional
        Defaults to ``Weights()``.
    abar, bbar : array_like, shape (nc,), optional
        Lagged scales. By default they are computed from this shape (eqs. 3-4), which is how
        final costs are compared.

    Returns
    -------
    CostBreakdown

    Raises
    ------
    TopologyError
        The topology cannot be processed (an interior curve not in two blocks, p < 3, a
        curve coinciding with its opposite side).
    ProcessingError
        Not a topology, or non-finite points.

    Notes
    -----
    Corner angles use the one-sided three-point tangent at each curve end and only corners
    with at least one interior curve count; see docs/cost-function.md.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> c = cost(two_block_shape(p=10, amp=0.0))
    >>> round(c.total, 12), len(c.corner_theta)
    (0.0, 4)
    """
    w = weights if weights is not None else Weights()
    arrays = prepared_arrays(topology, w)
    nc = arrays["points"].shape[0]

    def lag(v: Any) -> list[float] | None:
        return None if v is None else [float(t) for t in np.broadcast_to(np.asarray(v, float), (nc,))]

    ks = w.ks_for(arrays["points"].shape[1])
    r = _core.process_cost(arrays, w.kv, ks, w.ke, w.flags, 0.0, lag(abar), lag(bbar))
    cb, ci = np.asarray(r["corner_block"]).astype(np.int64), np.asarray(r["corner_index"]).astype(np.int64)
    floor = _cv_floor(arrays, np.asarray(r["corner_theta"]), cb, ci, w)
    return CostBreakdown(
        total=float(r["total"]), cv=float(r["cv"]), cs=float(r["cs"]), ce=float(r["ce"]), weights=w,
        curve_cs=np.asarray(r["curve_cs"]), curve_ce=np.asarray(r["curve_ce"]),
        corner_block=np.asarray(r["corner_block"]).astype(np.int64),
        corner_index=np.asarray(r["corner_index"]).astype(np.int64),
        corner_theta=np.asarray(r["corner_theta"]), corner_cost=np.asarray(r["corner_cost"]),
        abar=np.asarray(r["abar"]), bbar=np.asarray(r["bbar"]), cv_floor=floor)


def prepared_arrays(topology: Any, weights: Weights) -> dict[str, np.ndarray]:
    """Kernel arrays with the exact wall tangents and corner targets the weights ask for.

    Examples
    --------
    >>> from mbtopo.topology.examples import o8_naca0012
    >>> a = prepared_arrays(o8_naca0012(p=10), Weights())
    >>> a["end_tangent"].shape[1:], "corner_target" in a
    ((2, 2), False)
    """
    arrays = kernel_arrays(topology)
    if weights.wall_tangent == "exact":
        t = wall_tangents(topology)
        if t is not None:
            arrays["end_tangent"] = t
    if weights.target == "equal":
        r = _core.process_cost(arrays, 0.0, 0.0, 0.0, 0, 0.0, None, None)
        arrays["corner_target"] = np.ascontiguousarray(corner_targets(
            arrays, np.asarray(r["corner_theta"]), np.asarray(r["corner_block"]).astype(np.int64),
            np.asarray(r["corner_index"]).astype(np.int64)))
    return arrays


def _cv_floor(arrays: dict[str, np.ndarray], theta: np.ndarray, cb: np.ndarray, ci: np.ndarray,
              w: Weights) -> float:
    """The constant part of C_v (see :attr:`CostBreakdown.cv_floor`)."""
    if theta.size == 0:
        return 0.0
    target = arrays.get("corner_target")
    tk = np.full(theta.shape, np.pi / 2) if target is None else target[cb, ci]
    verts = arrays["block_corners"][cb, ci]
    free = arrays["vertex_free"].astype(bool)
    total = 0.0
    for v in np.unique(verts):
        sel = verts == v
        k = int(sel.sum())
        alpha = 2 * np.pi if free[v] else float(theta[sel].sum())
        d = alpha / k - tk[sel]
        if w.degrees:
            d = np.degrees(d)
        total += float(np.sum(np.abs(d) ** 1.1))
    return total

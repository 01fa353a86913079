"""C_t of a topology and its terms, per curve and per corner, from the C++ kernel."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _core
from ._arrays import kernel_arrays
from .weights import Weights

__all__ = ["CostBreakdown", "cost"]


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
    arrays = kernel_arrays(topology)
    nc = arrays["points"].shape[0]

    def lag(v: Any) -> list[float] | None:
        return None if v is None else [float(t) for t in np.broadcast_to(np.asarray(v, float), (nc,))]

    ks = w.ks_for(arrays["points"].shape[1])
    r = _core.process_cost(arrays, w.kv, ks, w.ke, w.flags, 0.0, lag(abar), lag(bbar))
    return CostBreakdown(
        total=float(r["total"]), cv=float(r["cv"]), cs=float(r["cs"]), ce=float(r["ce"]), weights=w,
        curve_cs=np.asarray(r["curve_cs"]), curve_ce=np.asarray(r["curve_ce"]),
        corner_block=np.asarray(r["corner_block"]).astype(np.int64),
        corner_index=np.asarray(r["corner_index"]).astype(np.int64),
        corner_theta=np.asarray(r["corner_theta"]), corner_cost=np.asarray(r["corner_cost"]),
        abar=np.asarray(r["abar"]), bbar=np.asarray(r["bbar"]))

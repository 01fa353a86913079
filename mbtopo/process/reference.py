"""A plain numpy implementation of C_t, written for clarity; the tests check the kernel with it.

It derives everything (opposite sides, index correspondence, corner tangents) directly from
the block tables, independently of the C++ code. It is slow (Python loops over curves and
corners) and is not used by the optimisers.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .weights import Weights

__all__ = ["reference_cost"]


def _side_points(arrays: dict[str, np.ndarray], b: int, s: int) -> np.ndarray:
    """Points of side s of block b in the block's counter-clockwise order."""
    c, rev = arrays["block_sides"][b, s]
    pts = arrays["points"][c]
    return pts[::-1] if rev else pts


def _polyline_length(q: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(q, axis=0), axis=1).sum())


def _end_tangent(q: np.ndarray) -> np.ndarray:
    """One-sided three-point tangent at q[0], pointing along q."""
    return -3.0 * q[0] + 4.0 * q[1] - q[2]


def _angle_cost(theta: float, degrees: bool, eps: float, target: float = np.pi / 2) -> float:
    d = theta - target
    if degrees:
        d = np.degrees(d)
    if eps > 0:
        return float((d * d + eps * eps) ** 0.55 - eps ** 1.1)
    return float(abs(d) ** 1.1)


def reference_cost(arrays: dict[str, np.ndarray], weights: Weights, abar: Any = None, bbar: Any = None,
                   eps: float = 0.0) -> dict[str, float]:
    """C_t and its elements, from kernel arrays.

    Parameters
    ----------
    arrays : dict
        As returned by ``Topology.kernel_arrays()``, optionally with ``end_tangent`` and
        ``corner_target`` (see :func:`mbtopo.process.cost.prepared_arrays`).
    weights : Weights
    abar, bbar : array_like, optional
        Lagged scales per curve; computed from the shape if not given.
    eps : float
        Smoothing of the angle cost (0: the exact ``|x|^1.1``), in the weights' unit.

    Returns
    -------
    dict
        ``total``, ``cv``, ``cs``, ``ce`` and the scales ``abar``, ``bbar``.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> r = reference_cost(two_block_shape(p=10, amp=0.0).kernel_arrays(), Weights())
    >>> round(r["total"], 12)
    0.0
    """
    pts = arrays["points"]
    nc = pts.shape[0]
    sides = arrays["block_sides"]
    interior = arrays["curve_interior"].astype(bool)
    uses: list[list[tuple[int, int]]] = [[] for _ in range(nc)]
    for b in range(sides.shape[0]):
        for s in range(4):
            uses[int(sides[b, s, 0])].append((b, s))

    # distances a_j (first block) and b_j (second block) of every interior curve
    dist: dict[int, list[np.ndarray]] = {}
    for i in np.flatnonzero(interior):
        d = []
        for b, s in uses[i]:
            own = _side_points(arrays, b, s)
            opposite = _side_points(arrays, b, (s + 2) % 4)[::-1]  # j = 0 at the same block end
            if sides[b, s, 1]:  # back to the curve's storage order
                own, opposite = own[::-1], opposite[::-1]
            d.append(np.linalg.norm(own - opposite, axis=1))
        dist[int(i)] = d
    ab = np.zeros(nc) if abar is None else np.asarray(abar, float).copy()
    bb = np.zeros(nc) if bbar is None else np.asarray(bbar, float).copy()
    for i, (da, db) in dist.items():
        if abar is None:
            ab[i] = da.mean()
        if bbar is None:
            bb[i] = db.mean()

    cs = ce = 0.0
    for i, (da, db) in dist.items():
        A = da[2:] - 2 * da[1:-1] + da[:-2]
        B = db[2:] - 2 * db[1:-1] + db[:-2]
        cs += bb[i] / (ab[i] + bb[i]) * np.sum((A / ab[i]) ** 2) + ab[i] / (ab[i] + bb[i]) * np.sum((B / bb[i]) ** 2)
        li = _polyline_length(pts[i])
        (b0, s0), (b1, s1) = uses[i]
        la = _polyline_length(_side_points(arrays, b0, (s0 + 2) % 4))
        lb = _polyline_length(_side_points(arrays, b1, (s1 + 2) % 4))
        if weights.expansion == "log":
            ce += np.log(li / la) ** 2 + np.log(li / lb) ** 2
        else:
            ce += (li - la) ** 2 / (li * ab[i]) + (li - lb) ** 2 / (li * bb[i])

    exact = arrays.get("end_tangent")
    targets = arrays.get("corner_target")
    cv = 0.0
    for b in range(sides.shape[0]):
        for k in range(4):
            out_side, in_side = k, (k + 3) % 4
            if not (interior[sides[b, out_side, 0]] or interior[sides[b, in_side, 0]]):
                continue
            u = _end_tangent(_side_points(arrays, b, out_side))
            w = _end_tangent(_side_points(arrays, b, in_side)[::-1])
            if exact is not None:  # the geometry's own tangent on a fixed side
                c, rev = sides[b, out_side]
                if not interior[c]:
                    u = exact[c, 1 if rev else 0]
                c, rev = sides[b, in_side]
                if not interior[c]:
                    w = exact[c, 0 if rev else 1]
            theta = np.arctan2(u[0] * w[1] - u[1] * w[0], u @ w)
            if theta < 0:
                theta += 2 * np.pi
            tk = np.pi / 2 if targets is None else float(targets[b, k])
            cv += _angle_cost(float(theta), weights.degrees, eps, tk)

    ks = weights.ks_for(pts.shape[1])
    total = weights.kv * cv + ks * cs + weights.ke * ce
    return {"total": float(total), "cv": float(cv), "cs": float(cs), "ce": float(ce), "abar": ab, "bbar": bb}

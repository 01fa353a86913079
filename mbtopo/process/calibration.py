"""The two-block shape-following calibration of ALGORITHMS.md §5.6 (paper Fig. 9)."""

from __future__ import annotations

import numpy as np

from ..topology.examples import two_block_shape
from .optimise import optimise
from .weights import Weights

__all__ = ["shared_curve_shape", "calibration_row"]


def shared_curve_shape(points: np.ndarray) -> tuple[float, float, float]:
    """Bulge and end angles of the shared curve of the two-block case.

    Parameters
    ----------
    points : ndarray, shape (p, 2)
        The shared curve from (1, 0) to (1, 1).

    Returns
    -------
    bulge : float
        ``max x - 1``.
    angle_first_segment : float
        Acute angle (degrees) between the curve's first segment and the bottom wall
        (90 = orthogonal), the §5.6 definition.
    angle_tangent : float
        The same with the three-point end tangent that C_v measures.

    Examples
    --------
    >>> q = np.column_stack([np.ones(5), np.linspace(0, 1, 5)])
    >>> shared_curve_shape(q)
    (0.0, 90.0, 90.0)
    """
    q = np.asarray(points, dtype=float)
    seg = q[1] - q[0]
    tan = -3 * q[0] + 4 * q[1] - q[2]

    def acute(v: np.ndarray) -> float:
        return float(np.degrees(np.arctan2(abs(v[1]), abs(v[0]))))

    return float(q[:, 0].max() - 1.0), acute(seg), acute(tan)


def calibration_row(kv: float, method: str = "lbfgs", p: int = 10, trials_per_curve: int = 15_000,
                    seed: int = 0) -> dict[str, float]:
    """Process the §5.6 case at ``k_v`` (``k_s = 1``, ``k_e = 0``) and measure the shared curve.

    Returns
    -------
    dict
        ``kv``, ``bulge``, ``angle`` (first segment), ``angle_tangent``, ``cost`` (final C_t,
        a-bar and b-bar on the final shape).

    Examples
    --------
    >>> r = calibration_row(0.0)
    >>> 0 < r["bulge"] < 0.4, r["angle"] < 85
    (True, True)
    """
    topo = two_block_shape(p=p)
    res = optimise(topo, Weights(kv=kv, ks=1.0, ke=0.0), method=method, seed=seed,
                   trials_per_curve=trials_per_curve)
    a = res.topology.kernel_arrays()
    c = int(np.flatnonzero(a["curve_interior"])[0])
    q = a["points"][c]
    if q[0, 1] > q[-1, 1]:
        q = q[::-1]
    bulge, ang, tang = shared_curve_shape(q)
    return {"kv": kv, "bulge": bulge, "angle": ang, "angle_tangent": tang, "cost": res.final.total}

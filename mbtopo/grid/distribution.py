"""Point distributions on an edge: uniform and Vinokur (1983) one- and two-sided stretching.

Every function returns the normalised arclength ``t`` of the ``n + 1`` nodes of ``n`` intervals,
increasing from exactly 0 to exactly 1 (ALGORITHMS.md section 6.1).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from .. import constants
from ..errors import GridError

__all__ = ["uniform", "vinokur", "vinokur_map", "cluster", "end_spacings", "end_remap"]


def _check_n(n: int) -> int:
    if int(n) != n or n < 1:
        raise GridError(f"a distribution needs a whole number of intervals >= 1, got {n!r}")
    return int(n)


def _check_spacing(name: str, s: float | None) -> float | None:
    if s is None:
        return None
    s = float(s)
    if not math.isfinite(s) or not 0.0 < s < 1.0:
        raise GridError(f"normalised end spacing {name} must lie in (0, 1), got {s!r}")
    return s


def uniform(n: int) -> np.ndarray:
    """Equally spaced nodes.

    Parameters
    ----------
    n : int
        Number of intervals.

    Returns
    -------
    ndarray, shape (n + 1,)

    Examples
    --------
    >>> uniform(4).tolist()
    [0.0, 0.25, 0.5, 0.75, 1.0]
    """
    n = _check_n(n)
    t = np.arange(n + 1, dtype=np.float64) / n
    t[-1] = 1.0
    return t


def _log_sinhc(y: float) -> float:
    """log(sinh(y)/y), without overflow for large y."""
    if y < 1e-4:
        return y * y / 6.0 - y ** 4 / 180.0
    return y + math.log1p(-math.exp(-2.0 * y)) - math.log(2.0) - math.log(y)


def _solve_sinhc(b: float) -> float:
    """Root y > 0 of sinh(y)/y = b, for b > 1."""
    lb = math.log(b)
    hi = 1.0
    while _log_sinhc(hi) < lb:
        hi *= 2.0
    return float(brentq(lambda y: _log_sinhc(y) - lb, 0.0, hi, xtol=constants.VINOKUR_ROOT_XTOL,
                        rtol=4 * np.finfo(float).eps, maxiter=500))


def _solve_sinc(b: float) -> float:
    """Root y in (0, pi) of sin(y)/y = b, for 0 < b < 1."""
    def f(y: float) -> float:
        return (math.sin(y) / y if y > 0 else 1.0) - b
    return float(brentq(f, 0.0, math.pi, xtol=constants.VINOKUR_ROOT_XTOL,
                        rtol=4 * np.finfo(float).eps, maxiter=500))


def _stretch_sym(xi: np.ndarray, b: float) -> np.ndarray:
    """Vinokur's symmetric two-sided map u(xi) with end slopes u'(0) = u'(1) = 1/b.

    u = (1 + tanh(y(xi - 1/2))/tanh(y/2))/2 is evaluated as sinh(y xi)/(2 cosh(y(xi - 1/2))
    sinh(y/2)) (tanh a + tanh b = sinh(a + b)/(cosh a cosh b)), which has no cancellation
    near xi = 0, where the first interval may be 1e-12 of the length.
    """
    if abs(b - 1.0) < constants.VINOKUR_UNIFORM_TOL:
        return xi.copy()
    if b > 1.0:
        y = _solve_sinhc(b)
        return np.sinh(y * xi) / (2.0 * np.cosh(y * (xi - 0.5)) * math.sinh(0.5 * y))
    y = _solve_sinc(b)
    return np.sin(y * xi) / (2.0 * np.cos(y * (xi - 0.5)) * math.sin(0.5 * y))


def _stretch_one(xi: np.ndarray, b: float) -> np.ndarray:
    """Vinokur's one-sided map with slope t'(0) = 1/b, clustered at xi = 0 when b > 1.

    t = 1 + tanh(y(xi - 1)/2)/tanh(y/2), evaluated without cancellation near xi = 0 as
    sinh(y xi/2)/(cosh(y(xi - 1)/2) sinh(y/2)) (tan/sin/cos for b < 1).
    """
    if abs(b - 1.0) < constants.VINOKUR_UNIFORM_TOL:
        return xi.copy()
    if b > 1.0:
        y = _solve_sinhc(b)
        return np.sinh(0.5 * y * xi) / (np.cosh(0.5 * y * (xi - 1.0)) * math.sinh(0.5 * y))
    y = _solve_sinc(b)
    return np.sin(0.5 * y * xi) / (np.cos(0.5 * y * (xi - 1.0)) * math.sin(0.5 * y))


def vinokur_map(xi: np.ndarray | float, n: int, s0: float | None = None,
                s1: float | None = None) -> np.ndarray:
    """The continuous Vinokur map t(xi) behind :func:`vinokur` (defined for any real xi).

    Parameters
    ----------
    xi : array_like
        Computational coordinate; 0 and 1 are the ends.
    n, s0, s1
        As for :func:`vinokur`.

    Returns
    -------
    ndarray
        t(xi), with t'(0)/n = s0 and t'(1)/n = s1.

    Examples
    --------
    >>> h = 1e-6
    >>> d = (vinokur_map(h, 10, 0.02, 0.05) - vinokur_map(-h, 10, 0.02, 0.05)) / (2 * h) / 10
    >>> round(float(d), 8)
    0.02
    """
    n = _check_n(n)
    s0 = _check_spacing("s0", s0)
    s1 = _check_spacing("s1", s1)
    xi = np.asarray(xi, dtype=np.float64)
    if s0 is None and s1 is None:
        return xi.copy()
    if s0 is not None and s1 is not None:
        a = math.sqrt(s1 / s0)
        b = 1.0 / (n * math.sqrt(s0 * s1))
        u = _stretch_sym(xi, b)
        # near xi = 1 use 1 - u(xi) = u(1 - xi) (the symmetric map), so that 1 - t is formed
        # without cancellation: 1 - t = A w / (1 + (A - 1) w), w = u(1 - xi)
        w = _stretch_sym(1.0 - xi, b)
        near0 = u / (a + (1.0 - a) * u)
        near1 = 1.0 - a * w / (1.0 + (a - 1.0) * w)
        return np.asarray(np.where(xi <= 0.5, near0, near1), dtype=np.float64)
    one = s0 if s0 is not None else s1
    assert one is not None
    b = 1.0 / (n * one)
    if s0 is not None:
        return _stretch_one(xi, b)
    return 1.0 - _stretch_one(1.0 - xi, b)


def vinokur(n: int, s0: float | None = None, s1: float | None = None) -> np.ndarray:
    """Vinokur's stretching with prescribed end SLOPES.

    The nodes are ``t(i/n)`` of a smooth map ``t`` with ``t'(0)/n = s0`` and ``t'(1)/n = s1``:
    ``s0`` and ``s1`` are the normalised end spacings in the limit of fine grids. Give both for
    two-sided, one for one-sided (the other end free), none for uniform.

    Parameters
    ----------
    n : int
        Number of intervals.
    s0, s1 : float, optional
        Normalised end spacings at t = 0 and t = 1, in (0, 1).

    Returns
    -------
    ndarray, shape (n + 1,)
        Strictly increasing, from exactly 0 to exactly 1.

    Raises
    ------
    GridError
        ``n`` is not a whole number >= 1, or a spacing is outside (0, 1), or (one-sided) the
        nodes would not be strictly increasing in float64.

    Notes
    -----
    Two-sided (ALGORITHMS.md 6.1): A = sqrt(s1/s0), B = 1/(n sqrt(s0 s1)); solve
    sinh(y)/y = B (B > 1) or sin(y)/y = B (B < 1); u = (1 + tanh(y(xi - 1/2))/tanh(y/2))/2
    (tan for B < 1); t = u/(A + (1 - A)u). One-sided at t = 0: sinh(y)/y = 1/(n s0),
    t = 1 + tanh(y(xi - 1)/2)/tanh(y/2); at t = 1 the mirror image.

    Examples
    --------
    >>> t = vinokur(10, 0.01, 0.05)
    >>> bool(np.all(np.diff(t) > 0)), float(t[0]), float(t[-1])
    (True, 0.0, 1.0)
    """
    n = _check_n(n)
    xi = np.arange(n + 1, dtype=np.float64) / n
    xi[-1] = 1.0
    t = vinokur_map(xi, n, s0, s1)
    t[0], t[-1] = 0.0, 1.0
    if not np.all(np.diff(t) > 0):
        raise GridError(f"Vinokur distribution with n={n}, s0={s0}, s1={s1} is not increasing "
                        "in float64 (spacing below rounding); use fewer intervals or larger spacing")
    return t


def end_remap(t: np.ndarray, d0: float, d1: float | None = None) -> tuple[np.ndarray, float, float] | None:
    """``t`` re-mapped by ``F(t) = t + c0 t (1 - t)^2 - c1 t^2 (1 - t)`` so that its first
    interval becomes ``d0`` and, given ``d1``, its last ``d1`` (``c1 = 0`` without it).

    F fixes 0 and 1, scales the intervals near 0 by about ``1 + c0`` and near 1 by ``1 + c1``,
    and is increasing for ``-1 < c0, c1 < 3``: the caller checks that the result increases.
    Used by the wall layer (a TFI line's first cell made the wall spacing) and by the interior
    edges (a distribution's end intervals kept on a spline longer than its polyline).

    Returns
    -------
    (ndarray, c0, c1), or None
        None when both ends are asked for with one interior node (the two conditions are then
        one equation in two unknowns).

    Examples
    --------
    >>> f, c0, c1 = end_remap(np.linspace(0.0, 1.0, 11), 0.05, 0.2)
    >>> [round(float(f[1]), 12), round(float(1 - f[-2]), 12), bool(np.all(np.diff(f) > 0))]
    [0.05, 0.2, True]
    >>> end_remap(np.array([0.0, 0.5, 1.0]), 0.1, 0.1) is None
    True
    """
    a = t[1]
    if d1 is None:
        c0, c1 = (d0 / a - 1.0) / (1.0 - a) ** 2, 0.0
    else:
        b = t[-2]
        # F(a) = d0 and 1 - F(b) = d1: linear in (c0, c1)
        m = np.array([[a * (1 - a) ** 2, -a * a * (1 - a)], [b * (1 - b) ** 2, -b * b * (1 - b)]])
        try:
            c0, c1 = (float(c) for c in np.linalg.solve(m, [d0 - a, 1.0 - d1 - b]))
        except np.linalg.LinAlgError:
            return None
    f = t + c0 * t * (1 - t) ** 2 - c1 * t * t * (1 - t)
    f[0], f[-1] = 0.0, 1.0
    return f, c0, c1


def end_spacings(t: np.ndarray) -> tuple[float, float]:
    """First and last interval of a distribution.

    Examples
    --------
    >>> end_spacings(uniform(4))
    (0.25, 0.25)
    """
    return float(t[1] - t[0]), float(t[-1] - t[-2])


def cluster(n: int, d0: float | None = None, d1: float | None = None, *,
            rtol: float = constants.CLUSTER_SPACING_RTOL) -> np.ndarray:
    """Vinokur stretching whose ACTUAL first and last intervals are ``d0`` and ``d1``.

    :func:`vinokur` prescribes end slopes; with strong stretching the first interval differs
    from the slope by several per cent. This iterates the slopes (a secant-free fixed point,
    s <- s * d/actual) until the first and last intervals match to ``rtol``.

    Parameters
    ----------
    n : int
        Number of intervals.
    d0, d1 : float, optional
        Wanted first and last interval, as fractions of the length; ``None`` leaves an end free.
    rtol : float
        Relative tolerance on the intervals.

    Returns
    -------
    ndarray, shape (n + 1,)

    Raises
    ------
    GridError
        The spacings cannot be met with ``n`` intervals (``d0 + d1 >= 1``, or a spacing outside
        (0, 1)), or the iteration does not converge.

    Examples
    --------
    >>> t = cluster(40, 1e-4)
    >>> bool(abs((t[1] - t[0]) / 1e-4 - 1) < 1e-9)
    True
    """
    n = _check_n(n)
    d0 = _check_spacing("d0", d0)
    d1 = _check_spacing("d1", d1)
    if d0 is not None and d1 is not None and d0 + d1 >= 1.0 and n > 1:
        raise GridError(f"end spacings {d0:.6g} + {d1:.6g} leave no room for {n} intervals")
    if n == 1 or (d0 is None and d1 is None):
        return uniform(n)
    if n == 2 and d0 is not None and d1 is not None:
        # two intervals add up to the length: both ends are met only if d0 + d1 is 1 (to rtol)
        t = np.array([0.0, d0 / (d0 + d1), 1.0])
        if max(abs(t[1] / d0 - 1.0), abs((1.0 - t[1]) / d1 - 1.0)) >= rtol:
            raise GridError(f"cannot reach end spacings d0={d0}, d1={d1} with {n} intervals "
                            f"(two intervals must add up to 1)")
        return t
    if n == 2:  # one end given: the middle node is fixed by it
        return np.array([0.0, d0 if d0 is not None else 1.0 - d1, 1.0])
    s0, s1 = d0, d1
    t = vinokur(n, s0, s1)
    # Nodes are numbers in [0, 1]: near t = 1 an interval is only known to ~eps absolute, so an
    # end also counts as met within a few eps (the first interval, near 0, has no such limit).
    floor = 8 * np.finfo(float).eps
    best, since = np.inf, 0
    for _ in range(200):
        a0, a1 = end_spacings(t)
        e0 = 0.0 if d0 is None or abs(a0 - d0) <= floor else abs(a0 / d0 - 1.0)
        e1 = 0.0 if d1 is None or abs(a1 - d1) <= floor else abs(a1 / d1 - 1.0)
        if max(e0, e1) < rtol:
            return t
        # no progress in 20 rounds: the spacings cannot be met (too few intervals)
        if max(e0, e1) < 0.999 * best:
            best, since = max(e0, e1), 0
        else:
            since += 1
            if since >= 20:
                break
        # an end already met is frozen, so rounding noise at one end cannot stall the other
        if s0 is not None and d0 is not None and e0 >= rtol:
            s0 = min(max(s0 * d0 / a0, 1e-300), 0.999)
        if s1 is not None and d1 is not None and e1 >= rtol:
            s1 = min(max(s1 * d1 / a1, 1e-300), 0.999)
        t = vinokur(n, s0, s1)
    a0, a1 = end_spacings(t)
    raise GridError(f"cannot reach end spacings d0={d0}, d1={d1} with {n} intervals "
                    f"(reached {a0:.6g}, {a1:.6g})")

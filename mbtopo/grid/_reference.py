"""A numpy-vectorised Jacobi sweep of the smoother's equations: the benchmark baseline and an
independent check of the C++ point update (same equations, written from ALGORITHMS.md 6.3)."""

from __future__ import annotations

import numpy as np

__all__ = ["numpy_jacobi_sweep"]


def numpy_jacobi_sweep(xy: np.ndarray, free: np.ndarray, nbr: np.ndarray, phi: np.ndarray | None,
                       psi: np.ndarray | None, omega: float) -> np.ndarray:
    """One Jacobi sweep: every free node moves toward its TTM target from the old positions.

    Parameters
    ----------
    xy : ndarray, shape (n, 2)
    free : ndarray of int, shape (m,)
    nbr : ndarray of int, shape (m, 8)
        E, NE, N, NW, W, SW, S, SE neighbours.
    phi, psi : ndarray, shape (m,), or None
    omega : float

    Returns
    -------
    ndarray, shape (n, 2)

    Examples
    --------
    >>> xy = np.array([[1.0, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [0.2, 0.1]])
    >>> numpy_jacobi_sweep(xy, np.array([8]), np.arange(8)[None, :], None, None, 1.0)[8].tolist()
    [0.0, 0.0]
    """
    e, ne, n, nw, w, sw, s, se = (xy[nbr[:, k]] for k in range(8))
    r_xi = 0.5 * (e - w)
    r_eta = 0.5 * (n - s)
    r_xe = 0.25 * (ne - se - nw + sw)
    alpha = (r_eta * r_eta).sum(1)[:, None]
    beta = (r_xi * r_eta).sum(1)[:, None]
    gamma = (r_xi * r_xi).sum(1)[:, None]
    p = np.zeros((len(free), 1)) if phi is None else np.asarray(phi)[:, None]
    q = np.zeros((len(free), 1)) if psi is None else np.asarray(psi)[:, None]
    target = (alpha * (e + w + p * r_xi) + gamma * (n + s + q * r_eta) - 2.0 * beta * r_xe) / (2.0 * (alpha + gamma))
    out = xy.copy()
    out[free] = xy[free] + omega * (target - xy[free])
    return out

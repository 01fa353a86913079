"""NACA 4- and 5-digit sections."""

from __future__ import annotations

import numpy as np

from ..errors import InvalidGeometryError
from .loop import Loop

__all__ = ["naca"]

# 5-digit standard camber lines (designation "LPQ" with Q = 0): m and k1 per first three digits.
_FIVE_DIGIT = {
    "210": (0.0580, 361.400),
    "220": (0.1260, 51.640),
    "230": (0.2025, 15.957),
    "240": (0.2900, 6.643),
    "250": (0.3910, 3.230),
}


def _thickness(x: np.ndarray, t: float, sharp_te: bool) -> np.ndarray:
    a4 = -0.1036 if sharp_te else -0.1015
    return 5.0 * t * (0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x**2 + 0.2843 * x**3 + a4 * x**4)


def _camber(code: str, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if len(code) == 4:
        m, p = int(code[0]) / 100.0, int(code[1]) / 10.0
        if m == 0.0 or p == 0.0:
            return np.zeros_like(x), np.zeros_like(x)
        fwd = x < p
        yc = np.where(fwd, m / p**2 * (2 * p * x - x**2), m / (1 - p) ** 2 * ((1 - 2 * p) + 2 * p * x - x**2))
        dyc = np.where(fwd, 2 * m / p**2 * (p - x), 2 * m / (1 - p) ** 2 * (p - x))
        return yc, dyc
    r, k1 = _FIVE_DIGIT[code[:3]]
    fwd = x < r
    yc = np.where(fwd, k1 / 6 * (x**3 - 3 * r * x**2 + r**2 * (3 - r) * x), k1 * r**3 / 6 * (1 - x))
    dyc = np.where(fwd, k1 / 6 * (3 * x**2 - 6 * r * x + r**2 * (3 - r)), -k1 * r**3 / 6)
    cl = 1.5 * int(code[0]) / 10.0
    scale = cl / 0.3
    return yc * scale, dyc * scale


def naca(code: str, n: int = 100, *, sharp_te: bool = True, chord: float = 1.0, name: str | None = None) -> Loop:
    """A NACA 4- or 5-digit section as an element loop, cosine spaced.

    Parameters
    ----------
    code : str
        ``"0012"``, ``"4412"``, ``"23012"`` ...
    n : int
        Number of points on each surface (upper and lower), leading and trailing edge included.
    sharp_te : bool
        Closed (sharp) trailing edge with the modified last coefficient, or the classic open,
        blunt trailing edge (a short base joins the two surfaces).
    chord : float
        Chord length; the leading edge is at the origin.

    Returns
    -------
    Loop
        Element loop (clockwise), trailing edge vertex (or both base corners) as features.

    Examples
    --------
    >>> lp = naca("0012", n=50)
    >>> len(lp), round(lp.bbox[2], 12)
    (98, 1.0)
    >>> len(naca("0012", n=50, sharp_te=False))
    99
    """
    code = str(code).strip()
    if not code.isdigit() or len(code) not in (4, 5):
        raise InvalidGeometryError(f"NACA designation must be 4 or 5 digits, got {code!r}")
    if len(code) == 5 and code[:3] not in _FIVE_DIGIT:
        raise InvalidGeometryError(f"NACA 5-digit series {code!r}: only the standard camber lines "
                                   f"{sorted(_FIVE_DIGIT)} (reflex digit 0) are supported")
    t = int(code[-2:]) / 100.0
    if t <= 0.0:
        raise InvalidGeometryError(f"NACA {code}: thickness must be positive")
    if n < 5:
        raise InvalidGeometryError(f"NACA {code}: n must be at least 5 points per surface, got {n}")
    beta = np.linspace(0.0, np.pi, n)
    x = 0.5 * (1.0 - np.cos(beta))
    yt = _thickness(x, t, sharp_te)
    yc, dyc = _camber(code, x)
    th = np.arctan(dyc)
    xu, yu = x - yt * np.sin(th), yc + yt * np.cos(th)
    xl, yl = x + yt * np.sin(th), yc - yt * np.cos(th)
    # Selig order: TE -> upper -> LE -> lower -> TE (clockwise for an element).
    upper = np.column_stack([xu, yu])[::-1]
    lower = np.column_stack([xl, yl])[1:]
    if sharp_te:
        lower = lower[:-1]
        upper[0] = (x[-1], yc[-1])
    pts = np.vstack([upper, lower]) * chord
    return Loop(name or f"naca{code}", pts, kind="element", features=[0] if sharp_te else [0, len(pts) - 1],
                source=f"NACA {code}")

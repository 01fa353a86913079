"""Multi-element assembly: place an element, or deploy a flap or slat by gap, overlap and deflection.

Sign convention: a positive *deflection* turns a flap trailing-edge-down, which is a
**clockwise** rotation (flow from left to right), and turns a slat leading-edge-down, which is
a **counter-clockwise** rotation. :func:`place` takes the flap convention: positive ``angle_deg``
is clockwise.

Definitions used by :func:`deploy` and :func:`measure_deployment` (trailing edge ``TE``: the
sharp corner or the midpoint of the blunt base, see :func:`mbtopo.geometry.features.trailing_edge`;
leading edge ``LE``: the vertex farthest from ``TE``; chord angle: direction of ``LE -> TE``):

* flap: deflection = chord angle of the main element minus chord angle of the flap (degrees);
  gap = smallest distance from the main element's ``TE`` to the flap's surface (its polyline);
  overlap = ``x(TE of main) - x(LE of flap)``, positive when the flap's leading edge lies
  upstream of the main trailing edge (under the main element). The flap lies below the main TE.
* slat: deflection = chord angle of the slat minus chord angle of the main element;
  gap = smallest distance from the slat's ``TE`` to the main element's surface;
  overlap = ``x(TE of slat) - x(LE of main)``, positive when the slat trailing edge lies
  downstream of the main leading edge (over the main element). The slat lies above.

Distances along x are in the global frame (the main element's chord line is usually near
horizontal; measure with the main element un-rotated if that matters).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .. import constants
from ..errors import InvalidGeometryError
from .features import chord_angle, leading_edge, trailing_edge
from .loop import Loop

__all__ = ["Deployment", "deploy", "measure_deployment", "place"]

ElementKind = Literal["flap", "slat"]


def place(loop: Loop, scale: float = 1.0, angle_deg: float = 0.0, hinge: Sequence[float] = (0.0, 0.0),
          offset: Sequence[float] = (0.0, 0.0), name: str | None = None) -> Loop:
    """Scale by ``scale`` and rotate **clockwise** by ``angle_deg`` about ``hinge``, then translate.

    Positive ``angle_deg`` deflects a flap trailing-edge-down.

    Examples
    --------
    >>> from mbtopo.geometry import naca
    >>> flap = place(naca("0012", 30), scale=0.3, angle_deg=90, offset=(1, 0), name="flap")
    >>> flap.name, [round(v, 6) for v in flap.bbox]     # chord now from (1, 0) down to (1, -0.3)
    ('flap', [0.982014, -0.3, 1.017986, 0.0])
    """
    if not (np.isfinite(scale) and scale > 0):
        raise InvalidGeometryError(f"place {loop.name!r}: scale must be positive and finite, got {scale!r}")
    if not np.isfinite(angle_deg):
        raise InvalidGeometryError(f"place {loop.name!r}: angle_deg must be finite, got {angle_deg!r}")
    return loop.transformed(scale=scale, angle_deg=-float(angle_deg), about=hinge, offset=offset, name=name)


@dataclass(frozen=True)
class Deployment:
    """Measured deployment of a flap or slat relative to the main element (see module definitions)."""

    deflection_deg: float
    gap: float
    overlap: float


def measure_deployment(element: Loop, main: Loop, kind: ElementKind = "flap") -> Deployment:
    """Deflection, gap and overlap of ``element`` relative to ``main``, by the module's definitions.

    Examples
    --------
    >>> from mbtopo.geometry import naca
    >>> main = naca("0012", 40)
    >>> flap = place(naca("0012", 40), scale=0.3, angle_deg=20, offset=(0.9, -0.05))
    >>> m = measure_deployment(flap, main)
    >>> round(m.deflection_deg, 9), round(m.overlap, 9)
    (20.0, 0.1)
    """
    _check_kind(kind)
    if kind == "flap":
        te = trailing_edge(main).point
        gap = element.project(te)[1]
        overlap = float(te[0] - leading_edge(element)[0])
        defl = chord_angle(main) - chord_angle(element)
    else:
        te = trailing_edge(element).point
        gap = main.project(te)[1]
        overlap = float(te[0] - leading_edge(main)[0])
        defl = chord_angle(element) - chord_angle(main)
    return Deployment(float(defl), float(gap), overlap)


def _check_kind(kind: str) -> None:
    if kind not in ("flap", "slat"):
        raise InvalidGeometryError(f"deploy: kind must be 'flap' or 'slat', not {kind!r}")


def _top_crossing(loop: Loop, x: float) -> float | None:
    """Largest y where the vertical line at ``x`` meets the loop, or None."""
    a = loop.points
    b = np.roll(a, -1, axis=0)
    span = (np.minimum(a[:, 0], b[:, 0]) <= x) & (np.maximum(a[:, 0], b[:, 0]) >= x) & (a[:, 0] != b[:, 0])
    if not span.any():
        return None
    t = (x - a[span, 0]) / (b[span, 0] - a[span, 0])
    return float(np.max(a[span, 1] + t * (b[span, 1] - a[span, 1])))


def deploy(element: Loop, main: Loop, deflection_deg: float, gap: float, overlap: float,
           kind: ElementKind = "flap", name: str | None = None) -> Loop:
    """Place a flap (or slat) relative to ``main`` so it has the requested deflection, gap and overlap.

    The element is first rotated about its own leading edge (flap) or trailing edge (slat) to
    the deflection, then moved along x to the overlap, then along y to the gap, solved with
    :func:`scipy.optimize.brentq`: the flap goes below the main trailing edge, the slat's
    trailing edge above the main element, starting from where they touch and moving apart.

    Parameters
    ----------
    element, main : Loop
        The flap or slat (any position; its shape and size are kept) and the main element.
    deflection_deg : float
        Deflection relative to the main element's chord line (module definitions).
    gap : float
        Required gap (> 0), same units as the coordinates.
    overlap : float
        Required overlap (module definitions).
    kind : {"flap", "slat"}
    name : str, optional
        Name of the result (default the element's name).

    Returns
    -------
    Loop

    Raises
    ------
    InvalidGeometryError
        Non-positive gap, or a gap that cannot be reached at this overlap (the element never
        comes that close to the point, which happens when the overlap is negative).

    Examples
    --------
    >>> from mbtopo.geometry import naca
    >>> main = naca("2412", 60, name="main")
    >>> flap = deploy(naca("0012", 60, chord=0.3), main, 25.0, gap=0.02, overlap=0.01, name="flap")
    >>> m = measure_deployment(flap, main)
    >>> [round(v, 9) for v in (m.deflection_deg, m.gap, m.overlap)]
    [25.0, 0.02, 0.01]
    """
    from scipy.optimize import brentq, minimize_scalar  # lazy: scipy.optimize costs 0.4 s to import

    _check_kind(kind)
    for what, v in (("deflection_deg", deflection_deg), ("gap", gap), ("overlap", overlap)):
        if not np.isfinite(v):
            raise InvalidGeometryError(f"deploy {element.name!r}: {what} must be finite, got {v!r}")
    if gap <= 0:
        raise InvalidGeometryError(f"deploy {element.name!r}: gap must be positive, got {gap!r}")
    te_e = trailing_edge(element)
    le_e = leading_edge(element, te_e)
    te_m = trailing_edge(main).point
    le_m = leading_edge(main)
    if kind == "flap":
        target = chord_angle(main) - deflection_deg
        pivot = le_e
    else:
        target = chord_angle(main) + deflection_deg
        pivot = te_e.point
    rotated = element.transformed(angle_deg=target - chord_angle(element), about=pivot, name=name)
    te_r = trailing_edge(rotated).point
    le_r = leading_edge(rotated)
    if kind == "flap":
        dx = float(te_m[0] - overlap - le_r[0])
        moved = rotated.transformed(offset=(dx, 0.0))
        probe = te_m

        def dist(dy: float) -> float:  # distance from the main TE to the flap moved by dy
            return moved.project(probe - np.array([0.0, dy]))[1]

        top = _top_crossing(moved, float(probe[0]))
        sign = -1.0  # the flap moves down, away from the main TE
        start = None if top is None else float(probe[1] - top)
    else:
        dx = float(le_m[0] + overlap - te_r[0])
        moved = rotated.transformed(offset=(dx, 0.0))
        probe = te_r + np.array([dx, 0.0])

        def dist(dy: float) -> float:  # distance from the slat TE moved by dy to the main element
            return main.project(probe + np.array([0.0, dy]))[1]

        top = _top_crossing(main, float(probe[0]))
        sign = +1.0  # the slat moves up, away from the main element
        start = None if top is None else float(top - probe[1])
    scale = max(main.chord, element.chord)
    if start is None:  # no vertical overlap: start at the closest approach
        res = minimize_scalar(dist, bounds=(-2 * scale, 2 * scale), method="bounded",
                              options={"xatol": constants.DEPLOY_XTOL_REL * scale})
        start = float(res.x)
        if dist(start) > gap:
            raise InvalidGeometryError(
                f"deploy {element.name!r}: gap {gap:g} cannot be reached at overlap {overlap:g}; the smallest "
                f"gap possible is {dist(start):.6g} (increase the overlap or the gap)")
    step = gap
    while dist(start + sign * step) - gap < 0:
        step *= 2.0
        if step > 1e3 * scale:
            raise InvalidGeometryError(f"deploy {element.name!r}: no position gives gap {gap:g}")
    a, b = sorted((start, start + sign * step))
    dy = brentq(lambda y: dist(y) - gap, a, b, xtol=constants.DEPLOY_XTOL_REL * scale, rtol=1e-15, maxiter=200)
    return moved.transformed(offset=(0.0, float(dy)))

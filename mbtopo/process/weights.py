"""The weights k_v, k_s, k_e of the cost C_t = k_v C_v + k_s C_s + k_e C_e (paper eq. 6)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ProcessingError

__all__ = ["Weights"]


@dataclass(frozen=True)
class Weights:
    """Relative importance of the three cost elements.

    Parameters
    ----------
    kv : float
        Weight of the corner-angle cost C_v (paper eq. 1). Default 0.001, the paper's value.
    ks : float
        Weight of the shape-following cost C_s (eq. 2). Default 1.
    ke : float
        Weight of the block-expansion cost C_e (eq. 5). Default 0.001.
    angle_unit : {"rad", "deg"}
        Unit of the corner-angle deviation in C_v. The paper's calibration is reproduced in
        radians (docs/cost-function.md); ``k_v,deg = k_v,rad / (180/pi)^1.1``.
    expansion : {"log", "paper"}
        Form of C_e per side: ``log^2(l / l_o)`` (default), whose optimum is a geometric
        progression of lengths and which keeps O-type rings where they are, or the paper's
        ``(l - l_o)^2 / (l a-bar)``, which drives an O8 ring at k_e = 0.001 from radius 1.6 to
        3.2-5.2 of a 5-chord far field (figures in docs/cost-function.md).
    normalise_cs : bool
        Scale C_s by ``((p - 1) / 9)^4``, i.e. measure the second differences as if the curves
        had the paper's p = 10 (ALGORITHMS.md §9.13). Off by default (the paper's form).
    target : {"right", "equal"}
        Target angle of each corner in C_v: the paper's pi/2 (default), or the equal share
        ``alpha / k`` of the ``k`` corners at a vertex (``2 pi / n`` at a free vertex, the
        geometric angle over ``k`` on a wall; ALGORITHMS.md §9.14).
    wall_tangent : {"exact", "polyline"}
        Tangent of a fixed (exterior) side at a corner: the geometry loop's own tangent at the
        vertex (default; it cannot be changed by the optimiser or by the curve's sampling), or
        the three-point tangent of the curve's points.

    Raises
    ------
    ProcessingError
        A weight that is negative or not finite, or an unknown unit.

    Examples
    --------
    >>> Weights()
    Weights(kv=0.001, ks=1.0, ke=0.001, angle_unit='rad', expansion='log', normalise_cs=False, target='right', wall_tangent='exact')
    >>> Weights(normalise_cs=True).ks_for(p=19)
    16.0
    >>> Weights(kv=-1)
    Traceback (most recent call last):
    ...
    mbtopo.errors.ProcessingError: weight kv must be a finite number >= 0, got -1
    """

    kv: float = 0.001
    ks: float = 1.0
    ke: float = 0.001
    angle_unit: str = "rad"
    expansion: str = "log"
    normalise_cs: bool = False
    target: str = "right"
    wall_tangent: str = "exact"

    def __post_init__(self) -> None:
        for name in ("kv", "ks", "ke"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise ProcessingError(f"weight {name} must be a finite number >= 0, got {v!r}")
        if self.angle_unit not in ("rad", "deg"):
            raise ProcessingError(f"angle_unit must be 'rad' or 'deg', got {self.angle_unit!r}")
        if self.expansion not in ("paper", "log"):
            raise ProcessingError(f"expansion must be 'paper' or 'log', got {self.expansion!r}")
        if self.target not in ("right", "equal"):
            raise ProcessingError(f"target must be 'right' or 'equal', got {self.target!r}")
        if self.wall_tangent not in ("exact", "polyline"):
            raise ProcessingError(f"wall_tangent must be 'exact' or 'polyline', got {self.wall_tangent!r}")
        if not isinstance(self.normalise_cs, bool):
            raise ProcessingError(f"normalise_cs must be True or False, got {self.normalise_cs!r}")

    @property
    def degrees(self) -> bool:
        """True if C_v is measured in degrees."""
        return self.angle_unit == "deg"

    @property
    def flags(self) -> int:
        """The unit and the expansion form as the kernel's flag bits (1: degrees, 2: log form)."""
        return int(self.degrees) | (2 if self.expansion == "log" else 0)

    def ks_for(self, p: int) -> float:
        """The weight applied to the raw C_s for curves of ``p`` points."""
        return self.ks * ((p - 1) / 9.0) ** 4 if self.normalise_cs else float(self.ks)

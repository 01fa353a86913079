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

    Raises
    ------
    ProcessingError
        A weight that is negative or not finite, or an unknown unit.

    Examples
    --------
    >>> Weights()
    Weights(kv=0.001, ks=1.0, ke=0.001, angle_unit='rad')
    >>> Weights(kv=-1)
    Traceback (most recent call last):
    ...
    mbtopo.errors.ProcessingError: weight kv must be a finite number >= 0, got -1
    """

    kv: float = 0.001
    ks: float = 1.0
    ke: float = 0.001
    angle_unit: str = "rad"

    def __post_init__(self) -> None:
        for name in ("kv", "ks", "ke"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise ProcessingError(f"weight {name} must be a finite number >= 0, got {v!r}")
        if self.angle_unit not in ("rad", "deg"):
            raise ProcessingError(f"angle_unit must be 'rad' or 'deg', got {self.angle_unit!r}")

    @property
    def degrees(self) -> bool:
        """True if C_v is measured in degrees."""
        return self.angle_unit == "deg"

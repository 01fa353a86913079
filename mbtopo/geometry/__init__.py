"""Geometry input: aerofoil files, NACA sections, element placement, far fields, domains.

Examples
--------
>>> from mbtopo.geometry import Loop, Domain
"""

from __future__ import annotations

from .domain import Domain
from .loop import Loop, LoopKind
from .naca import naca

__all__ = ["Domain", "Loop", "LoopKind", "naca"]

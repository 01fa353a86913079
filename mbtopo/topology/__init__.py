"""The block topology model: vertices, curves and quad blocks, validation and the JSON format.

Examples
--------
>>> from mbtopo.topology import examples
>>> examples.c3_naca0012(p=10, n=30).validate().n_blocks
3
"""

from __future__ import annotations

from . import examples
from .build import from_blocks, resample
from .generate import generate
from .jsonio import load, save
from .model import CurveKind, Topology

__all__ = ["Topology", "CurveKind", "from_blocks", "resample", "load", "save", "examples", "generate"]

"""Multiblock grid generation: interval assignment, edge distributions, TFI, elliptic smoothing.

Examples
--------
>>> import mbtopo as mt
>>> from mbtopo.topology.examples import two_block_shape
>>> g = mt.grid.generate(two_block_shape(p=5), wall_spacing=None, max_cells=100)
>>> g.n_blocks
2
"""

from __future__ import annotations

from .distribution import cluster, uniform, vinokur
from .generate import algebraic_grid, generate
from .intervals import assign_intervals
from .multiblock import Interface, MultiBlockGrid, Patch
from .quality import quality
from .smooth import SmoothReport, smooth_grid, smooth_nodes
from .tfi import tfi

__all__ = [
    "generate", "algebraic_grid", "assign_intervals", "uniform", "vinokur", "cluster", "tfi",
    "MultiBlockGrid", "Interface", "Patch", "smooth_grid", "smooth_nodes", "SmoothReport",
    "quality",
]

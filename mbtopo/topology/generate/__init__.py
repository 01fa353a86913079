"""Automatic initial block topology of a domain (issue 5; docs/automatic-topology.md).

Examples
--------
>>> from mbtopo.geometry import Domain, naca
>>> generate(Domain.with_farfield([naca("0012", n=60)], "box:5"), p=4).n_blocks > 10
True
"""

from __future__ import annotations

from .api import generate
from .report import topology_report

__all__ = ["generate", "topology_report"]

"""Shared test topologies and grids for the tests/test_io_*.py files."""

from __future__ import annotations

import numpy as np

from mbtopo.geometry.domain import Domain
from mbtopo.geometry.loop import Loop
from mbtopo.topology.build import from_blocks
from mbtopo.topology.examples import square_farfield


def o4_cylinder(p: int = 10, n: int = 128, half: float = 5.0):
    """Four blocks round a circular cylinder (diameter 1) in a square far field: walls, no corners."""
    t = np.linspace(0.0, 2 * np.pi, n + 1)[:-1]
    circ = Loop("cylinder", np.column_stack([0.5 + 0.5 * np.cos(-t), 0.5 * np.sin(-t)]), kind="element")
    ang = np.radians([45.0, 135.0, 225.0, 315.0])
    a = np.array([0.5, 0.0]) + 0.5 * np.column_stack([np.cos(ang), np.sin(ang)])
    f = np.array([0.5, 0.0]) + half * np.column_stack([np.sign(np.cos(ang)), np.sign(np.sin(ang))])
    blocks = [[(k + 1) % 4, k, 4 + k, 4 + (k + 1) % 4] for k in range(4)]
    return from_blocks(Domain(square_farfield(half), [circ]), np.vstack([a, f]), blocks, p).validate()


def dart(c: float):
    """One valid block whose corner quad has a reflex corner at (c, c): blockMesh rejects it for c
    below about 0.523 (tests/test_io_openfoam.py)."""
    pts = np.array([[0, 0], [2, 0], [c, c], [0, 2]], dtype=float)
    t = from_blocks(Domain(Loop("dart", pts, kind="outer")), pts, np.array([[0, 1, 2, 3]]), 5)
    assert t.errors() == []
    return t

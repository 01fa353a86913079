"""Geometry input: aerofoil files, NACA sections, element placement, far fields, domains.

Examples
--------
>>> from mbtopo.geometry import Loop, Domain, read_airfoil, box, parse_farfield
"""

from __future__ import annotations

from .assembly import Deployment, deploy, measure_deployment, place
from .domain import Domain
from .farfield import FarField, box, c_shape, circle, overall_chord, parse_farfield
from .features import TrailingEdge, chord_angle, leading_edge, trailing_edge
from .loop import Loop, LoopKind
from .naca import naca
from .readers import AirfoilFile, parse_airfoil, read_airfoil
from .section import mesh_section
from .validate import Intersection, find_intersections, validate_loops

__all__ = [
    "AirfoilFile", "Deployment", "Domain", "FarField", "Intersection", "Loop", "LoopKind", "TrailingEdge",
    "box", "c_shape", "chord_angle", "circle", "deploy", "find_intersections", "leading_edge", "measure_deployment",
    "mesh_section", "naca", "overall_chord", "parse_airfoil", "place", "read_airfoil", "trailing_edge",
    "validate_loops",
]

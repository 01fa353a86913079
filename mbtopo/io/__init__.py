"""Solver-ready export: OpenFOAM, CGNS, Plot3D, VTK, SU2 and Gmsh writers (and readers).

Every writer refuses to replace an existing output unless ``overwrite=True`` and writes
atomically (see each function for how its multi-file outputs are put in place).
"""

from __future__ import annotations

from .cgns import read_cgns, write_cgns
from .gmsh import write_gmsh
from .openfoam import blockmeshdict_text, rejected_blocks, write_blockmeshdict
from .plot3d import read_nmf, read_plot3d, write_plot3d
from .polymesh import read_polymesh, write_polymesh
from .su2 import read_su2, write_su2
from .vtk import read_vtk, write_vtk

__all__ = ["write_blockmeshdict", "blockmeshdict_text", "rejected_blocks", "write_polymesh", "read_polymesh",
           "write_cgns", "read_cgns", "write_plot3d", "read_plot3d", "read_nmf", "write_vtk",
           "read_vtk", "write_su2", "read_su2", "write_gmsh", "FORMATS"]

#: Formats of ``mbtopo export --format``.
FORMATS = ("openfoam", "polymesh", "cgns", "plot3d", "vtk", "su2", "gmsh")

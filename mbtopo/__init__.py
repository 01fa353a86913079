"""mbtopo: automatic multiblock structured-grid topology generation and processing.

The pipeline, one topic module per stage::

    mbtopo.geometry   aerofoil files, NACA sections, far fields -> Domain
    mbtopo.medial     exact medial axis (CGAL segment Delaunay graph) -> MedialGraph
    mbtopo.topology   block topology model, validation, JSON format -> Topology
    mbtopo.process    topology processing: the paper's cost and its optimisers -> Result
    mbtopo.grid       multiblock grids: intervals, distributions, TFI, elliptic smoothing
    mbtopo.io         solver formats: OpenFOAM, CGNS, Plot3D, VTK, SU2, Gmsh
    mbtopo.plot       figures of domains and topologies

``medial``, ``process``, ``io`` and ``plot`` are imported on first use, so ``import mbtopo``
stays fast.

Example
-------
>>> import mbtopo as mt
>>> loop = mt.geometry.naca("0012", n=60)
>>> loop.is_clockwise
True
"""

from __future__ import annotations

from . import errors, geometry, grid, topology
from ._version import __version__
from .errors import InvalidGeometryError, MbtopoError, MedialAxisError, TopologyError

__all__ = [
    "__version__",
    "build_info",
    "errors",
    "geometry",
    "grid",
    "io",
    "medial",
    "plot",
    "process",
    "topology",
    "MbtopoError",
    "InvalidGeometryError",
    "TopologyError",
    "MedialAxisError",
]


def build_info() -> dict[str, str]:
    """How the C++ core was built.

    Returns
    -------
    dict
        ``version`` (package), ``core_version``, ``cgal_version``, ``compiler`` and
        ``build_type`` (CMake).

    Examples
    --------
    >>> info = build_info()
    >>> sorted(info)
    ['build_type', 'cgal_version', 'compiler', 'core_version', 'version']
    """
    from . import _core

    return {
        "version": __version__,
        "core_version": _core.core_version(),
        "cgal_version": _core.cgal_version(),
        "compiler": _core.compiler(),
        "build_type": _core.build_type(),
    }


_LAZY = ("io", "medial", "plot", "process")


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        module = importlib.import_module(f".{name}", __name__)
        globals()[name] = module
        return module
    raise AttributeError(f"module 'mbtopo' has no attribute {name!r}")

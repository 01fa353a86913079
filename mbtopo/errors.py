"""mbtopo's exception hierarchy.

Every error mbtopo raises on purpose is an :class:`MbtopoError`. The message says what was
wrong, where (file and line, element name, block/curve/vertex id) and, where it helps, what to do.
The C++ core raises its own classes, which ``mbtopo._core`` translates into these in one place.
"""

from __future__ import annotations

__all__ = [
    "MbtopoError",
    "InvalidGeometryError",
    "TopologyError",
    "MedialAxisError",
    "ProcessingError",
    "GridError",
    "ExportError",
    "InternalError",
]


class MbtopoError(Exception):
    """Base class of every error mbtopo raises on purpose."""


class InvalidGeometryError(MbtopoError, ValueError):
    """Geometry input that cannot be used: unreadable file, degenerate or intersecting loops."""


class TopologyError(MbtopoError, ValueError):
    """A block topology that is not valid, or cannot be built as asked."""


class MedialAxisError(MbtopoError):
    """The medial axis could not be computed (CGAL failures are translated into this)."""


class ProcessingError(MbtopoError):
    """Topology processing (cost minimisation) could not run as asked."""


class GridError(MbtopoError):
    """The multiblock grid could not be generated."""


class ExportError(MbtopoError, OSError):
    """A file could not be written (unwritable path, existing file without overwrite)."""


class InternalError(MbtopoError, RuntimeError):
    """A broken internal contract between mbtopo's Python layer and its C++ core: a bug."""

"""Plane sections of 3-D surface meshes (STL, OBJ, PLY) as element loops, through trimesh.

In-plane coordinates. With unit normal ``n`` and the plane origin ``o``, the first in-plane axis
``u`` is the global x axis projected onto the plane and normalised (the global y axis instead
when ``n`` is within 30 degrees of x), and ``v = n x u``. A point ``p`` of the section has the
2-D coordinates ``((p - o) . u, (p - o) . v)``. So a plane of normal +z gives ``(x - ox, y - oy)``:
slicing a wing spanning z reproduces its aerofoil, in the wing's own x and y.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InvalidGeometryError
from .features import with_trailing_edge_features
from .loop import Loop

if TYPE_CHECKING:
    import trimesh

__all__ = ["plane_basis", "mesh_section", "extrude"]

_MESH_SUFFIXES = (".stl", ".obj", ".ply")


def plane_basis(plane_normal: Sequence[float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The in-plane axes ``u``, ``v`` and the unit normal ``n`` (module description).

    Examples
    --------
    >>> [a.tolist() for a in plane_basis((0, 0, 2))]
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    """
    n = np.asarray(plane_normal, dtype=np.float64).reshape(-1)
    if n.shape != (3,) or not np.isfinite(n).all() or np.hypot.reduce(n) == 0.0:
        raise InvalidGeometryError(f"plane normal must be three finite numbers, not all zero; got {plane_normal!r}")
    n = n / np.linalg.norm(n)
    ref = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < np.cos(np.radians(30.0)) else np.array([0.0, 1.0, 0.0])
    u = ref - np.dot(ref, n) * n
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    return u, v, n


def _chains(edges: np.ndarray, verts3: np.ndarray) -> list[np.ndarray]:
    """Split an edge list (vertex index pairs) into closed chains; every vertex must have degree 2."""
    adj: dict[int, list[int]] = {}
    for a, b in edges:
        if a == b:
            continue
        adj.setdefault(int(a), []).append(int(b))
        adj.setdefault(int(b), []).append(int(a))
    for v, nb in adj.items():
        if len(nb) != 2:
            x, y, z = verts3[v]
            raise InvalidGeometryError(
                f"the section is not a set of closed curves: {len(nb)} section edge(s) meet at "
                f"({x:.9g}, {y:.9g}, {z:.9g}) (is the mesh watertight and free of self-intersections there?)")
    seen: set[int] = set()
    chains = []
    for start in sorted(adj):
        if start in seen:
            continue
        chain = [start]
        seen.add(start)
        prev, cur = start, adj[start][0]
        while cur != start:
            chain.append(cur)
            seen.add(cur)
            nxt = adj[cur][0] if adj[cur][0] != prev else adj[cur][1]
            prev, cur = cur, nxt
        chains.append(np.array(chain, dtype=np.int64))
    return chains


def mesh_section(path: str | os.PathLike[str], plane_origin: Sequence[float], plane_normal: Sequence[float],
                 names: Sequence[str] | None = None) -> list[Loop]:
    """Cut a surface mesh with a plane; return one element loop per closed section curve.

    Parameters
    ----------
    path : path-like
        STL, OBJ or PLY file (read with :func:`trimesh.load`).
    plane_origin, plane_normal : sequence of 3 float
        The cutting plane; in-plane coordinates as in the module description.
    names : sequence of str, optional
        Loop names in the order returned (by increasing smallest x); default the file stem, or
        ``stem-0``, ``stem-1`` ... when the plane cuts several bodies.

    Returns
    -------
    list of Loop
        Element loops, ordered by their smallest in-plane x.

    Raises
    ------
    InvalidGeometryError
        Missing or unreadable file, not a mesh format, a plane that misses the mesh, a section
        that is not closed, or a degenerate section polygon.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from mbtopo.geometry import naca
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "wing.stl"
    >>> _ = extrude(naca("0012", 30), span=2.0).export(f)
    >>> [(lp.name, round(lp.bbox[2], 9)) for lp in mesh_section(f, (0, 0, 0.5), (0, 0, 1))]
    [('wing', 1.0)]
    """
    import trimesh

    p = Path(path)
    if not p.is_file():
        raise InvalidGeometryError(f"{p}: no such file")
    if p.suffix.lower() not in _MESH_SUFFIXES:
        raise InvalidGeometryError(f"{p}: not a surface mesh file (expected one of {', '.join(_MESH_SUFFIXES)})")
    u, v, n = plane_basis(plane_normal)
    o = np.asarray(plane_origin, dtype=np.float64).reshape(-1)
    if o.shape != (3,) or not np.isfinite(o).all():
        raise InvalidGeometryError(f"plane origin must be three finite numbers, got {plane_origin!r}")
    try:
        mesh = trimesh.load(str(p), force="mesh")
    except Exception as exc:  # trimesh raises many kinds for a bad file
        raise InvalidGeometryError(f"{p}: cannot be read as a mesh ({type(exc).__name__}: {exc})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InvalidGeometryError(f"{p}: contains no triangles")
    section = mesh.section(plane_origin=o, plane_normal=n)
    if section is None or len(section.entities) == 0:
        raise InvalidGeometryError(
            f"{p}: the plane through {tuple(o.tolist())} with normal {tuple(n.tolist())} does not cut the mesh")
    verts3 = np.asarray(section.vertices, dtype=np.float64)
    edges = np.concatenate([np.stack([e.points[:-1], e.points[1:]], axis=1) for e in section.entities])
    try:
        chains = _chains(edges, verts3)
    except InvalidGeometryError as exc:
        raise InvalidGeometryError(f"{p}: {exc}") from None
    rel = verts3 - o
    uv = np.column_stack([rel @ u, rel @ v])
    polys = sorted((uv[c] for c in chains), key=lambda q: float(q[:, 0].min()))
    if names is not None and len(names) != len(polys):
        raise InvalidGeometryError(f"{p}: {len(names)} names given, but the section has {len(polys)} curves")
    loops = []
    for k, q in enumerate(polys):
        nm = names[k] if names is not None else (p.stem if len(polys) == 1 else f"{p.stem}-{k}")
        lp = Loop(nm, q, kind="element", source=f"{p} section")
        try:
            lp = with_trailing_edge_features(lp)
        except InvalidGeometryError:
            pass  # a body without a trailing edge (a cylinder) keeps its sharp-corner features only
        loops.append(lp)
    return loops


def extrude(loop: Loop, span: float = 1.0, z0: float | None = None) -> "trimesh.Trimesh":
    """A closed triangle mesh of ``loop`` extruded along z over ``[z0, z0 + span]`` (default centred).

    The side wall has two triangles per loop segment; the end caps are fans about the loop's
    vertex centroid, which is valid for star-shaped sections (any aerofoil that is convex, or
    nearly). Meant for tests and examples.

    Examples
    --------
    >>> from mbtopo.geometry import naca
    >>> m = extrude(naca("0012", 20), span=3.0)
    >>> bool(m.is_watertight), [round(float(b), 6) for b in m.bounds[:, 2]]
    (True, [-1.5, 1.5])
    """
    import trimesh

    if not (np.isfinite(span) and span > 0):
        raise InvalidGeometryError(f"extrude {loop.name!r}: span must be positive, got {span!r}")
    z0 = -0.5 * span if z0 is None else float(z0)
    pts = loop.points
    m = len(pts)
    c = pts.mean(axis=0)
    bottom = np.column_stack([pts, np.full(m, z0)])
    top = np.column_stack([pts, np.full(m, z0 + span)])
    verts = np.vstack([bottom, top, [[c[0], c[1], z0], [c[0], c[1], z0 + span]]])
    i = np.arange(m)
    j = (i + 1) % m
    cb, ct = 2 * m, 2 * m + 1
    faces = np.vstack([
        np.column_stack([i, j, m + j]), np.column_stack([i, m + j, m + i]),   # side wall
        np.column_stack([np.full(m, cb), j, i]), np.column_stack([np.full(m, ct), m + i, m + j]),  # caps
    ])
    mesh = trimesh.Trimesh(verts, faces, process=False)
    mesh.fix_normals()
    return mesh

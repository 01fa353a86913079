"""medial_axis(): the exact medial axis of a Domain, from CGAL's segment Delaunay graph."""

from __future__ import annotations

import numpy as np

from .. import _core, constants
from ..errors import MedialAxisError
from ..geometry import Domain
from .assemble import finalize
from .graph import MedialGraph, Pruned, contract, merge_vertices
from .prune import Boundary, PruneOptions, prune_pieces

__all__ = ["medial_axis", "flatten", "graph_from_raw"]


def flatten(domain: Domain) -> tuple[np.ndarray, np.ndarray]:
    """All loop points of ``domain`` (outer first) and the loop offsets, as CGAL takes them.

    Examples
    --------
    >>> from mbtopo.geometry import Domain, Loop
    >>> xy, off = flatten(Domain(Loop("box", [[0, 0], [1, 0], [1, 1], [0, 1]], kind="outer")))
    >>> xy.shape, off.tolist()
    ((4, 2), [0, 4])
    """
    pts = [np.ascontiguousarray(lp.points, dtype=np.float64) for lp in domain.loops]
    off = np.concatenate([[0], np.cumsum([len(p) for p in pts])]).astype(np.int64)
    return np.vstack(pts), off


def medial_axis(domain: Domain, prune: bool | PruneOptions = True, *,
                samples_per_edge: int = constants.MEDIAL_SAMPLES_PER_EDGE,
                sample_tol: float | None = None, merge_tol: float | None = None) -> MedialGraph:
    """The medial axis of a polygonal domain, exact up to double-precision constructions.

    Parameters
    ----------
    domain : Domain
        Outer loop and element loops; loops must be simple and must not touch each other.
    prune : bool or PruneOptions
        ``True`` prunes with the default :class:`PruneOptions`, ``False`` keeps every medial
        edge (the exact medial axis of the polygon), or pass options.
    samples_per_edge : int
        Samples on every Voronoi piece (line or parabolic arc), ends included; at least 2.
    sample_tol : float, optional
        If given, parabolic arcs get as many more samples as needed for every chord between two
        samples to stay within ``sample_tol`` of the arc (for dense, accurate polylines).
    merge_tol : float, optional
        Voronoi vertices closer than this are merged; default
        :data:`mbtopo.constants.MEDIAL_MERGE_REL` times the domain's bounding-box diagonal.

    Returns
    -------
    MedialGraph
        Nodes, chains, normals at reflex vertices, loops round holes and what was pruned.

    Raises
    ------
    MedialAxisError
        Bad parameters, or CGAL failed on the input (for instance intersecting loops).
    InvalidGeometryError
        Two loops share a point.

    Notes
    -----
    The Voronoi edges kept are those of ALGORITHMS.md section 3.3 (see docs/medial-axis.md):
    bounded edges, not between a segment and its own endpoint, on the domain side of their
    segment site, and between two point sites only at reflex vertices. Parabolic arcs are
    sampled in closed form; the radius at every sample is its distance to the two sites.

    Examples
    --------
    >>> from mbtopo.geometry import Domain, Loop
    >>> rect = Domain(Loop("box", [[0, 0], [2, 0], [2, 1], [0, 1]], kind="outer"))
    >>> g = medial_axis(rect)
    >>> g.node_xy[g.branch_points].tolist(), g.node_radius[g.branch_points].tolist()
    ([[0.5, 0.5], [1.5, 0.5]], [0.5, 0.5])
    >>> len(g.leaves), g.n_chains
    (4, 5)
    """
    if not isinstance(domain, Domain):
        raise MedialAxisError(f"medial_axis needs a mbtopo.geometry.Domain, got {type(domain).__name__}")
    if isinstance(prune, bool):
        opts: PruneOptions | None = PruneOptions() if prune else None
    elif isinstance(prune, PruneOptions):
        opts = prune
    else:
        raise MedialAxisError(f"prune must be True, False or a PruneOptions, got {prune!r}")
    if isinstance(samples_per_edge, bool) or not isinstance(samples_per_edge, (int, np.integer)) \
            or samples_per_edge < 2:
        raise MedialAxisError(f"samples_per_edge must be an integer >= 2, got {samples_per_edge!r}")
    tol = constants.MEDIAL_MERGE_REL * domain.diagonal if merge_tol is None else float(merge_tol)
    if not tol >= 0.0:
        raise MedialAxisError(f"merge_tol must be >= 0, got {merge_tol!r}")

    stol = 0.0 if sample_tol is None else float(sample_tol)
    if not stol >= 0.0:
        raise MedialAxisError(f"sample_tol must be >= 0 or None, got {sample_tol!r}")
    xy, off = flatten(domain)
    raw = _core.medial_axis_raw(xy, off, int(samples_per_edge), stol)
    return graph_from_raw(domain, raw, opts, tol)


def graph_from_raw(domain: Domain, raw: dict[str, np.ndarray], opts: PruneOptions | None,
                   tol: float) -> MedialGraph:
    """The MedialGraph of ``domain`` from the raw output of ``_core.medial_axis_raw``.

    Merges vertices closer than ``tol``, prunes with ``opts`` (None: no pruning), contracts the
    chains and finds the loops round the holes. :func:`medial_axis` is this after CGAL; it is
    separate so that the benchmark can time the two apart.
    """
    if not raw["valid"]:
        raise MedialAxisError("CGAL built an invalid segment Delaunay graph (is_valid() is false); "
                              "check that the loops do not intersect")
    xy, off = flatten(domain)
    diag = domain.diagonal
    rp = merge_vertices(raw, tol)
    bd = Boundary.from_loops(xy, off)
    if opts is None:
        alive = np.ones(len(rp.piece_kind), bool)
        keep: set[int] = set()
        chains = contract(rp, alive)
        pruned = Pruned.empty()
    else:
        alive, keep, chains, pruned = prune_pieces(rp, bd, opts, tol, diag)
    nv = raw["normal_vertices"]
    vxy = raw["vertex_xy"]
    normal_xy = np.stack([vxy[nv[:, 0]], vxy[nv[:, 1]]], axis=1) if len(nv) else np.zeros((0, 2, 2))
    # Orient every normal from its reflex vertex into the domain.
    if len(nv):
        start = xy[raw["normal_point"]]
        flip = np.hypot(*(normal_xy[:, 1] - start).T) < np.hypot(*(normal_xy[:, 0] - start).T)
        normal_xy[flip] = normal_xy[flip][:, ::-1]
    holes = [np.asarray(e.points) for e in domain.elements]
    return finalize(rp, chains, normal_xy=normal_xy, normal_vertex=raw["normal_point"].astype(np.int64),
                    normal_segment=raw["normal_segment"].astype(np.int64), holes=holes, loop_offsets=off,
                    loop_names=tuple(lp.name for lp in domain.loops), keep_nodes=keep, tol=tol,
                    pruned=pruned)

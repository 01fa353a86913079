"""``generate``: the automatic initial block topology of a domain."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ... import constants
from ...errors import MedialAxisError, TopologyError
from ...geometry.domain import Domain
from ...medial import medial_axis
from ..build import from_blocks
from ..model import Topology
from .boundary import place_on_loop, size_at
from .cleanup import boundary_vertices, cleanup_layout
from .olayer import attach_layers, o_layer_rings, wakes_through_rings
from .dissolve import dissolve_lines
from .quads import chord_split, pair_triangles, split_faces
from .smooth import smooth_vertices
from .sizing import interior_size, loop_density, medial_tree
from .steiner import encroaching, quadtree_points
from .triangulate import Vertices, triangulate
from .wake import cast_wakes

__all__ = ["generate"]


def _wake_points(w_start: np.ndarray, w_end: np.ndarray, bpts: np.ndarray, bh: np.ndarray, hmax: float) -> np.ndarray:
    """Points along a wake line spaced by the interior size field."""
    L = float(np.hypot(*(w_end - w_start)))
    t = np.linspace(0.0, 1.0, 401)
    q = w_start + t[:, None] * (w_end - w_start)
    h = interior_size(q, bpts, bh, hmax)
    f = np.concatenate([[0.0], np.cumsum(0.5 * (1 / h[1:] + 1 / h[:-1]) * np.diff(t) * L)])
    n = max(1, int(round(f[-1])))
    tt = np.interp(np.linspace(0.0, f[-1], n + 1), f, t)
    return w_start + tt[:, None] * (w_end - w_start)


def generate(domain: Domain, *, p: int = 20, wake: bool = True, o_layer: bool = False,
             min_gap_blocks: int = 1, density: float = 1.0, dissolve: bool = True,
             cleanup: str = "none") -> Topology:
    """Automatic, valid, conforming all-quad block topology of ``domain``.

    The medial axis gives the local feature size and the gap widths; wall vertices are placed
    by it, a graded quadtree fills the interior, a Delaunay triangulation keeping every wall
    and wake edge is paired into quads where that gives good corners, and every face is then
    split by midpoint subdivision (docs/automatic-topology.md).

    Parameters
    ----------
    domain : Domain
        Outer loop and elements.
    p : int
        Points per curve of the topology.
    wake : bool
        Cut a wake line from every sharp element vertex (domain angle >= 315 deg) to the far
        field, or half-way to the first obstacle.
    o_layer : bool
        Put one body-fitted layer of blocks round every element first.
    min_gap_blocks : int
        At least about this many triangle layers, so about twice as many blocks, across every gap.
    density : float
        Multiplies the number of blocks along walls (1 = default sizing).
    dissolve : bool
        Merge rows of blocks across lines of edges through 4-valent vertices while the merged
        blocks keep good corners (ALGORITHMS.md §4.2 rule 7). Not done when
        ``min_gap_blocks > 1``: it would merge the layers asked for across the gaps.
    cleanup : {"none", "valence", "blocks"}
        ``"valence"``: remove doublets, collapse diamonds and swap edges while that lowers the
        number of singular vertices (``cleanup.cleanup_layout``), before smoothing;
        ``"blocks"``: also collapse diamonds that keep it (fewer blocks, worse corners:
        docs/automatic-topology.md); both are followed by corner-energy smoothing of the layout.
        ``"none"`` (default): neither, Laplacian smoothing only. Not the default because the
        1e-5 grids of the unprocessed 30P-30N (after either) and cylinder (after the clean-up)
        fold (docs/automatic-topology.md). Not done when ``min_gap_blocks > 1``
        or ``o_layer=True`` (its edge swaps would re-connect the layer blocks).

    Returns
    -------
    Topology
        Validated (``Topology.validate()`` passed).

    Raises
    ------
    TopologyError
        Bad parameters, or no valid topology could be built (says why and where).

    Examples
    --------
    >>> from mbtopo.geometry import Domain, naca
    >>> t = generate(Domain.with_farfield([naca("0012", n=60)], "box:5"), p=5)
    >>> t.validate() is t
    True
    """
    if not isinstance(domain, Domain):
        raise TopologyError(f"generate: domain must be a mbtopo.geometry.Domain, not {type(domain).__name__}")
    if isinstance(p, bool) or not isinstance(p, (int, np.integer)) or p < 2:
        raise TopologyError(f"generate: p must be an integer of at least 2, got {p!r}")
    if isinstance(min_gap_blocks, bool) or not isinstance(min_gap_blocks, (int, np.integer)) or not 1 <= min_gap_blocks <= 16:
        raise TopologyError(f"generate: min_gap_blocks must be an integer in 1..16, got {min_gap_blocks!r}")
    if cleanup not in ("valence", "blocks", "none"):
        raise TopologyError(f"generate: cleanup must be 'valence', 'blocks' or 'none', got {cleanup!r}")
    if not isinstance(density, (int, float)) or not (0.05 <= float(density) <= 20.0):
        raise TopologyError(f"generate: density must be a number in [0.05, 20], got {density!r}")
    try:
        graph = medial_axis(domain)
    except MedialAxisError as exc:
        raise TopologyError(f"generate: medial axis failed: {exc}") from exc
    tree, rad = medial_tree(graph)
    hmax = constants.AUTOTOPO_SPLIT_SIZE_FACTOR * constants.AUTOTOPO_MAX_SIZE_REL * domain.diagonal
    wakes = cast_wakes(domain) if wake else []

    loop_h = []
    for lp in domain.loops:
        h, s_nodes = loop_density(domain, lp, tree, rad, density=float(density),
                                  min_gap_blocks=int(min_gap_blocks), hmax=hmax)
        loop_h.append((h, s_nodes))
    fixed: list[list[float]] = [list(lp.arclength[lp.features]) for lp in domain.loops]
    ends = []
    for w in wakes:
        s0 = float(domain.loops[w.loop].arclength[w.vertex])
        e1 = None
        if w.end_loop == 0:
            s1, _ = domain.outer.project(w.end)
            fixed[0].append(float(s1))
            e1 = (0, float(s1))
        ends.append(((w.loop, s0), e1))
    loop_s = []
    for li, lp in enumerate(domain.loops):
        h, s_nodes = loop_h[li]
        loop_s.append(place_on_loop(lp, h, np.array(fixed[li]), min_count=4))
    # wake end arclengths must be exactly the placed values
    bpts = np.vstack([lp.point_at(ss) for lp, ss in zip(domain.loops, loop_s)])
    bh = np.concatenate([size_at(lp, loop_h[i][1], loop_h[i][0], ss) for i, (lp, ss) in enumerate(zip(domain.loops, loop_s))])
    chains = []
    for w, (e0, e1) in zip(wakes, ends):
        end = domain.outer.point_at(e1[1]) if e1 is not None else w.end
        chains.append(_wake_points(w.start, end, bpts, bh, hmax))

    errs: list = []
    # With an O-layer, a layout that no split or smoothing makes valid is tried again with thinner
    # rings: a ring as thick as a concave part of its own element (a flap cove) can leave too
    # little room there for the faces between it and the other elements.
    for scale in (constants.AUTOTOPO_OLAYER_RETRY_SCALES if o_layer else (1.0,)):
        topo, errs = _layouts(domain, p, loop_s, bpts, bh, hmax, wakes, ends, chains,
                              o_layer, scale, dissolve, min_gap_blocks, cleanup)
        if topo is not None:
            return topo
    first = errs[0] if errs else "no split of the paired faces succeeded"
    raise TopologyError(f"generate: the automatic topology is invalid ({len(errs)} problems; first: {first})")


def _layouts(domain: Domain, p: int, loop_s: list, bpts: np.ndarray, bh: np.ndarray, hmax: float, wakes: list,
             ends: list, chains: list, o_layer: bool, scale: float, dissolve: bool, min_gap_blocks: int,
             cleanup: str) -> tuple[Topology | None, list]:
    """The rest of ``generate`` from the wall vertices and wakes (rings, interior points,
    triangulation, pairing, splitting, smoothing, dissolving): the first valid topology of the
    layouts tried, or ``None`` and the last one's errors. ``scale`` multiplies the O-layer rings'
    offsets."""
    layers = o_layer_rings(domain, loop_s, [(w.loop, e0[1], c[0], c[-1]) for w, (e0, _), c in zip(wakes, ends, chains)],
                           scale=scale) if o_layer else []
    chains = wakes_through_rings(layers, chains, ends)
    rclosed = [(L.polygon.copy(), L.loop) for L in layers]
    holes = [L.polygon for L in layers] if layers else None
    steiner = quadtree_points(domain, bpts, bh, hmax, holes)
    if len(steiner):
        a, b = [], []
        for lp, ss in zip(domain.loops, loop_s):
            q = lp.point_at(ss)
            a.append(q)
            b.append(np.roll(q, -1, axis=0))
        for c in chains:
            a.append(c[:-1])
            b.append(c[1:])
        for ring, _ in rclosed:
            a.append(ring)
            b.append(np.roll(ring, -1, axis=0))
        steiner = steiner[~encroaching(steiner, np.vstack(a), np.vstack(b), 1.1)]
        if chains or layers:
            near = np.zeros(len(steiner), dtype=bool)
            cp = np.vstack(chains + [L.polygon for L in layers])
            hq = interior_size(steiner, bpts, bh, hmax)
            for k in range(len(steiner)):
                near[k] = np.hypot(*(cp - steiner[k]).T).min() < 0.5 * hq[k]
            steiner = steiner[~near]
    verts = Vertices([np.asarray(s, dtype=np.float64) for s in loop_s], chains, ends, steiner, rclosed)
    xy, vl, vs, tri, cset = triangulate(domain, verts, holes)
    if len(tri) == 0:
        raise TopologyError("generate: the triangulation has no triangle inside the domain")
    wall_edges, smooth = set(), set()
    for li, ss in enumerate(verts.loop_s):
        ids = [int(np.flatnonzero((vl == li) & (vs == s))[0]) for s in ss]
        wall_edges.update((min(u, v), max(u, v)) for u, v in zip(ids, ids[1:] + ids[:1]))
        feats = domain.loops[li].arclength[domain.loops[li].features]
        smooth.update(v for v, s in zip(ids, ss) if not np.any(np.abs(feats - s) <= 1e-12 * domain.loops[li].length))
    faces = pair_triangles(xy, tri, cset, wall_edges, smooth)
    if layers:
        xy, vl, vs, faces, cset = attach_layers(domain, layers, xy, vl, vs, verts.loop_s, faces, cset)
    walls = {}
    for li, ss in enumerate(verts.loop_s):
        ids = [int(np.flatnonzero((vl == li) & (vs == s))[0]) for s in ss]
        for k in range(len(ids)):
            walls[(ids[k], ids[(k + 1) % len(ids)])] = li
    merge = dissolve and min_gap_blocks == 1  # dissolving would merge the layers asked for across gaps
    errs: list = []
    for split in (chord_split, split_faces):
        made = split(domain, xy, vl, vs, faces, walls, cset) if split is chord_split else split(domain, xy, vl, vs, faces, walls)
        if made is None:
            continue
        vx, blocks = made
        layouts = [(vx, blocks, _protected(domain, xy, vl, vs, vx, cset, walls))]
        # the clean-up would also thin the layers asked for across gaps, and its edge swaps would
        # re-connect the O-layer's blocks (their wall and ring vertices are kept, their sides not)
        if cleanup != "none" and min_gap_blocks == 1 and not layers:
            vc, bc, renum = cleanup_layout(*layouts[0], neutral=cleanup == "blocks")
            layouts.insert(0, (vc, bc, {int(renum[v]) for v in layouts[0][2]}))
        for (vx, blocks, keep), smoothed in ((lay, sm) for lay in layouts for sm in (True, False)):
            vb = vx
            if smoothed:
                fixed = np.zeros(len(vx), dtype=bool)
                fixed[list(keep | boundary_vertices(blocks))] = True
                vb = smooth_vertices(vx, blocks, fixed)
                if cleanup != "none":  # see the docstring: the 30P-30N 1e-5 grid folds after it
                    vb = smooth_vertices(vb, blocks, fixed, method="corners")
            curves: dict[tuple[int, int], np.ndarray] = {}
            vd, bd = vb, blocks
            if merge:
                vd, bd, curves = dissolve_lines(vb, blocks, keep)
            topo = from_blocks(domain, vd, bd, p, interior_points=curves)
            errs = topo.errors()
            if not errs:
                return topo, []
    return None, errs


def _protected(domain: Domain, xy: np.ndarray, vl: np.ndarray, vs: np.ndarray, vx: np.ndarray,
               cset: set[tuple[int, int]], walls: dict[tuple[int, int], int]) -> set[int]:
    """Vertices of the split layout that dissolving must keep: loop features, wake and layer lines."""
    keep = set()
    for li, lp in enumerate(domain.loops):
        feats = lp.arclength[lp.features]
        for v in np.flatnonzero(vl == li):
            if np.any(np.abs(feats - vs[v]) <= 1e-12 * lp.length):
                keep.add(int(v))
    lines = [e for e in cset if e not in walls and (e[1], e[0]) not in walls]
    pts = []
    for a, b in lines:
        keep.update((a, b))
        pts.append(0.5 * (xy[a] + xy[b]))
    if pts:
        d, idx = cKDTree(vx).query(np.array(pts))
        keep.update(int(i) for i, dd in zip(idx, d) if dd <= 1e-12 * domain.diagonal)
    return keep


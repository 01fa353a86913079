"""Elliptic smoothing of a whole MultiBlockGrid as one unstructured quad mesh (ALGORITHMS.md 6.3).

Every node not on a boundary patch is free, interface nodes included, so the smoothing runs
across block interfaces. Block vertices whose valence is not 4 (and any other node without
exactly four incident cells closing round it) are kept where the topology put them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _core, constants
from ..errors import GridError
from .multiblock import MultiBlockGrid, side_slice
from .repair import repair_orthogonality

__all__ = ["SmoothReport", "smooth_nodes", "smooth_grid", "wall_layer_anchors"]


@dataclass(frozen=True)
class SmoothReport:
    """What a smoothing run did.

    ``floor_jacobian`` and ``floor_scaled`` are the minimum corner Jacobian and minimum scaled
    Jacobian (corner sine) over the cells that touch free nodes before smoothing; the guard
    keeps both minima from decreasing. ``held`` counts the free nodes :func:`smooth_grid` kept
    at their starting position so that no node's orthogonality ends worse than the starting
    grid's worst, and ``repaired`` the node moves of its repair where holding fell short.
    ``n_irregular`` counts non-fixed nodes left fixed because they do not have four incident
    cells closing round them.

    Examples
    --------
    >>> SmoothReport(1, True, 0.0, 0, 0, 1, 0, 1.0, 1.0).converged
    True
    """

    sweeps: int
    converged: bool
    last_change: float
    rejected: int
    halved: int
    n_free: int
    n_irregular: int
    floor_jacobian: float
    floor_scaled: float
    held: int = 0
    repaired: int = 0


def smooth_nodes(xy: np.ndarray, cells: np.ndarray, fixed: np.ndarray, *, control: bool = True,
                 sweeps: int = 200, omega: float = 1.0, tol: float = constants.SMOOTH_TOL,
                 guard: bool = True, anchor: np.ndarray | None = None,
                 relax_irregular: bool = True) -> tuple[np.ndarray, SmoothReport]:
    """Smooth a quad mesh given by node coordinates and counter-clockwise cells.

    Parameters
    ----------
    xy : ndarray, shape (n, 2)
    cells : ndarray of int, shape (m, 4)
    fixed : ndarray of bool, shape (n,)
        Dirichlet nodes.
    control : bool
        Control functions from the starting grid (keep its clustering) instead of Winslow.
    sweeps, omega, tol
        Gauss-Seidel sweep limit, relaxation factor in (0, 2), and stop tolerance on
        max |dx|/h.
    guard : bool
        Reject node moves that would lower the minimum corner Jacobian or scaled Jacobian.
    anchor : ndarray of int, shape (n,), optional
        Per node, a node id it must keep its starting distance from (it may only turn about
        it), or -1. :func:`smooth_grid` anchors every first-layer node to the wall node below
        it, which keeps the first-cell height exactly.
    relax_irregular : bool
        With the guard: move the free nodes that are not regular (block vertices of valence
        other than 4, not anchored) between ``IRREGULAR_ROUNDS`` rounds of the regular
        smoother, toward the mean of their cells' centroids, only where that raises the least
        corner sine of their cells (:class:`_IrregularRing`). ``False``: they stay fixed.

    Returns
    -------
    xy : ndarray, shape (n, 2)
    report : SmoothReport

    Raises
    ------
    GridError
        Bad shapes, node ids out of range, omega outside (0, 2) or non-finite coordinates.

    Examples
    --------
    >>> x, y = np.meshgrid(np.linspace(0, 1, 5), np.linspace(0, 1, 5), indexing="ij")
    >>> xy = np.column_stack([x.ravel(), y.ravel()]); xy[12] += 0.1    # disturb the centre
    >>> ids = np.arange(25).reshape(5, 5)
    >>> cells = np.stack([ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:]], -1).reshape(-1, 4)
    >>> fixed = np.ones(25, bool); fixed[ids[1:-1, 1:-1].ravel()] = False
    >>> out, rep = smooth_nodes(xy, cells, fixed, control=False)
    >>> rep.converged, np.round(out[12], 6).tolist()
    (True, [0.5, 0.5])
    """
    xy = np.ascontiguousarray(xy, dtype=np.float64)
    cells = np.ascontiguousarray(cells, dtype=np.int64)
    fixed = np.ascontiguousarray(fixed, dtype=bool)
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise GridError(f"smoothing needs (n, 2) node coordinates, got {xy.shape}")
    if cells.ndim != 2 or cells.shape[1] != 4:
        raise GridError(f"smoothing needs (m, 4) cells, got {cells.shape}")
    if fixed.shape != (len(xy),):
        raise GridError(f"fixed must have one flag per node ({len(xy)}), got {fixed.shape}")
    if cells.size and (cells.min() < 0 or cells.max() >= len(xy)):
        raise GridError(f"cell node ids must lie in 0..{len(xy) - 1}")
    if not np.isfinite(xy).all():
        raise GridError("smoothing input has non-finite node coordinates")
    if not 0.0 < omega < 2.0:
        raise GridError(f"omega must lie in (0, 2), got {omega!r}")
    st = _core.build_stencil(cells, len(xy), fixed.astype(np.uint8))
    phi = psi = None
    if control:
        phi, psi = _core.control_functions(xy, st, constants.CONTROL_CLIP)
    anc = None
    if anchor is not None:
        anchor = np.ascontiguousarray(anchor, dtype=np.int64)
        if anchor.shape != (len(xy),) or anchor.max(initial=-1) >= len(xy) or anchor.min(initial=-1) < -1:
            raise GridError(f"anchor must hold one node id (or -1) per node ({len(xy)})")
        anc = anchor[st.free_nodes]
    irregular = np.asarray(st.irregular, dtype=np.int64)
    if anchor is not None:
        irregular = irregular[anchor[irregular] < 0]
    if not (guard and relax_irregular and len(irregular)):
        out, r = _core.smooth(xy, st, phi, psi, anc, int(sweeps), float(omega), float(tol), bool(guard))
        return out, SmoothReport(r.sweeps, r.converged, r.last_change, r.rejected, r.halved,
                                 len(st.free_nodes), len(st.irregular), r.floor_jacobian, r.floor_scaled)
    # Irregular vertices (valence other than 4) between rounds of the regular smoother: without
    # this the smoother moves their neighbours while they stay put (the automatic 30P-30N
    # grid's worst cell, corner sine 0.075 and OpenFOAM skewness 6.96, sat at one).
    ring = _IrregularRing(cells, irregular)
    out, done, first = xy, 0, None
    total = [0, 0]
    chunk = max(1, -(-int(sweeps) // IRREGULAR_ROUNDS))
    while done < int(sweeps):
        n = min(chunk, int(sweeps) - done)
        out, r = _core.smooth(out, st, phi, psi, anc, n, float(omega), float(tol), True)
        first = first or r
        total[0] += r.rejected
        total[1] += r.halved
        done += r.sweeps
        moved = ring.relax(out, first.floor_jacobian)
        if r.converged and not moved:
            break
    assert first is not None
    return out, SmoothReport(done, r.converged, r.last_change, total[0], total[1], len(st.free_nodes),
                             len(st.irregular), first.floor_jacobian, first.floor_scaled)


#: Rounds of the regular smoother between which the irregular vertices move.
IRREGULAR_ROUNDS = 10


class _IrregularRing:
    """The cells around each irregular vertex, and a guarded move of the vertex.

    A vertex moves toward the mean of the centroids of its cells (1, 1/2, 1/4 of the step);
    the first step that raises the least corner sine of those cells is taken, if it also keeps
    every corner cross product of them at or above ``floor`` (> 0) or, on a tangled grid
    (``floor <= 0``), inverts none and deepens no fold of them. So neither the grid's least
    corner sine nor its least Jacobian can decrease.

    Examples
    --------
    >>> xy = np.array([[0., 0], [1, 0], [2, 0], [0, 1], [1.4, 1.2], [2, 1], [0, 2], [1, 2], [2, 2]])
    >>> cells = np.array([[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6], [4, 5, 8, 7]])
    >>> r = _IrregularRing(cells, np.array([4]))
    >>> r.relax(xy, 1e-3), bool(np.hypot(*(xy[4] - [1.0, 1.0])) < 0.45)
    (1, True)
    """

    def __init__(self, cells: np.ndarray, nodes: np.ndarray) -> None:
        self.cells = cells
        flat = cells.ravel()
        order = np.argsort(flat, kind="stable")
        start = np.searchsorted(flat[order], nodes)
        stop = np.searchsorted(flat[order], nodes, side="right")
        self.nodes = nodes
        self.rings = [order[a:b] // 4 for a, b in zip(start, stop)]
        # the rings as one array for the C++ core: vertex r's cells are ring_cells[ptr[r]:ptr[r + 1]]
        self._ptr = np.concatenate([[0], np.cumsum(stop - start)]).astype(np.int64)
        self._ring_cells = np.concatenate(self.rings).astype(np.int64) if self.rings else np.zeros(0, np.int64)

    @staticmethod
    def _corners(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        nxt = np.roll(p, -1, axis=1) - p
        prv = np.roll(p, 1, axis=1) - p
        j = nxt[..., 0] * prv[..., 1] - nxt[..., 1] * prv[..., 0]
        return j, j / (np.hypot(*nxt.transpose(2, 0, 1)) * np.hypot(*prv.transpose(2, 0, 1)))

    def relax(self, xy: np.ndarray, floor: float) -> int:
        """Move the vertices in ``xy`` (in place); the number moved (one call of the C++ core,
        the same moves as :meth:`relax_numpy` bit for bit)."""
        out, moved = _core.relax_irregular(xy, self.cells, self.nodes, self._ptr, self._ring_cells, float(floor))
        xy[...] = out
        return int(moved)

    def relax_numpy(self, xy: np.ndarray, floor: float) -> int:
        """The reference of :meth:`relax`: the same moves, vertex by vertex in numpy."""
        moved = 0
        for v, ring in zip(self.nodes, self.rings):
            cell = self.cells[ring]
            p = xy[cell]
            j0, s0 = self._corners(p)
            target = p.mean(axis=1).mean(axis=0)
            x0 = xy[v].copy()
            at = cell == v
            for f in (1.0, 0.5, 0.25):
                p[at] = x0 + f * (target - x0)
                j1, s1 = self._corners(p)
                if s1.min() <= s0.min():
                    continue
                if floor > 0 and j1.min() < floor:
                    continue
                if floor <= 0 and (np.any((j0 > 0) & (j1 <= 0)) or j1.min() < min(j0.min(), 0.0)):
                    continue
                xy[v] = p[at][0]
                moved += 1
                break
        return moved


def wall_layer_anchors(grid: MultiBlockGrid, layers: str = "line") -> np.ndarray:
    """Anchor of every node (-1 for none) for :func:`smooth_nodes`, from the wall patches.

    ``layers="first"`` anchors the first node off the wall to the wall node below it.
    ``"boundary-layer"`` continues up every line leaving a wall: node k is anchored to node
    k - 1 while the line's segment there is shorter than the spacing along the wall, that is in
    the high-aspect-ratio cells of the wall layer. ``"line"`` (the default) anchors every node
    of every line leaving a wall, up to and including the one on the block's far side (up to
    the middle of a line that ends on a wall too). Anchored
    segments keep their lengths exactly, and only their directions change; so the wall
    spacing and the stretching along wall-normal lines survive smoothing while the lines turn
    toward orthogonality (measured on o8_naca0012/c3_naca0012 with 20 000 cells, ``"line"``
    gave the smallest largest expansion ratio and non-orthogonality of the three; see
    docs/grid.md).

    Examples
    --------
    >>> from mbtopo.grid import generate
    >>> from mbtopo.topology.examples import o8_naca0012
    >>> g = generate(o8_naca0012(p=5), 1e-4, max_cells=2000, smooth=False)
    >>> a1 = wall_layer_anchors(g, "first"); a2 = wall_layer_anchors(g, "boundary-layer")
    >>> a3 = wall_layer_anchors(g)
    >>> 0 < int((a1 >= 0).sum()) < int((a2 >= 0).sum()) <= int((a3 >= 0).sum())
    True
    """
    if layers not in ("first", "boundary-layer", "line"):
        raise GridError(f"layers must be 'first', 'boundary-layer' or 'line', got {layers!r}")
    anchor = np.full(grid.n_nodes, -1, dtype=np.int64)
    wall_node = np.zeros(grid.n_nodes, dtype=bool)
    for p in grid.patches:
        if p.kind == "wall":
            wall_node[side_slice(grid.node_ids[p.block], p.side)] = True
    chains = []  # per wall patch: its lines' node ids [along side, away from the wall], depths
    for p in grid.patches:
        if p.kind != "wall":
            continue
        ids, x = grid.node_ids[p.block], grid.blocks[p.block]
        # lines leaving side p.side: index [along side, away from the wall]
        if p.side == 0:
            lid, lx = ids, x
        elif p.side == 1:
            lid, lx = ids[::-1, :].T, x[::-1, :].transpose(1, 0, 2)
        elif p.side == 2:
            lid, lx = ids[::-1, ::-1], x[::-1, ::-1]
        else:
            lid, lx = ids.T[::-1], x.transpose(1, 0, 2)[::-1]
        tang = np.hypot(*np.gradient(lx[:, 0], axis=0).T)
        seg = np.hypot(*np.diff(lx, axis=1).transpose(2, 0, 1))  # (n_along, n_away - 1)
        depth = np.ones(len(lid), dtype=np.int64)
        if layers == "line":
            # a line that ends on a wall too (a slot between two elements): each wall's chain
            # stops at its middle, or the second wall's first layer would keep the anchor of the
            # first wall's chain and lose its spacing (Williams slot-inlet block: 1800x)
            # Otherwise every node up to the block's far side is anchored, that side's node too
            # (smooth_grid drops anchors of fixed nodes): an interface node left free took up the
            # chain's whole change of length in one segment (o8 at 20 000 cells: expansion
            # ratio 3.49 below the middle ring's interface, 2.45 with it anchored).
            full = seg.shape[1]
            depth = np.where(wall_node[lid[:, -1]], max(1, (full - 1) // 2), full).astype(np.int64)
        if layers == "boundary-layer":
            ok = seg < tang[:, None]
            depth = np.where(ok.all(1), seg.shape[1] - 1, np.argmin(ok, axis=1))
            depth = np.clip(depth, 1, seg.shape[1] - 1)
        chains.append((lid, depth))
    # level by level over all walls, so that a node on lines from two walls (a block with two
    # wall sides) is anchored on the line where it is nearer a wall: a first-layer node always
    # to its wall node (patch by patch, the first wall's deeper chain nodes took the second
    # wall's first-layer nodes, and smoothing moved those off their wall: the 30P-30N cove
    # block's first cells went 1e-5 -> 3.1e-3)
    for k in range(1, max((int(d.max(initial=0)) for _, d in chains), default=0) + 1):
        for lid, depth in chains:
            rows = np.flatnonzero(depth >= k)
            if rows.size == 0:
                continue
            node, below = lid[rows, k], lid[rows, k - 1]
            free = anchor[node] < 0  # at the same level, the first wall's anchor is kept
            anchor[node[free]] = below[free]
    return anchor


def smooth_grid(grid: MultiBlockGrid, layers: str = "line",
                **kwargs: object) -> tuple[MultiBlockGrid, SmoothReport]:
    """Smooth a whole multiblock grid; boundary-patch nodes stay fixed.

    Nodes in the wall layer keep their distance from the node below them on their grid line
    (see :func:`wall_layer_anchors` and ``anchor`` in :func:`smooth_nodes`), so the
    first-cell height and the wall-layer stretching survive smoothing.

    Keyword arguments are those of :func:`smooth_nodes`; here ``sweeps`` defaults to 500 and
    ``omega`` to 1.5 (as in :func:`mbtopo.grid.generate`).

    If the grid is still folded afterwards (default anchors, guard on), it is smoothed again
    from the start, untangling in rounds of ``UNTANGLE_SWEEPS`` with only the first wall layer
    anchored, then the remaining sweeps with the chosen anchors; that result is returned if it
    is valid, the first one otherwise (docs/grid.md, "Untangling fallback").

    With the guard on and the smoothed grid valid, no node may end with a worse orthogonality
    (``abs(angle - 90)``, :func:`mbtopo.grid.quality.node_orthogonality_deviation`) than the
    starting grid's worst, and the worst over the free nodes must fall: where smoothing
    leaves nodes that break this, the free nodes within ``HOLD_RINGS`` grid edges of them are
    held at their starting positions and the grid is smoothed again from the start, for at
    most ``HOLD_ROUNDS`` rounds (``held`` in the report; docs/grid.md, "Holding the worst
    orthogonality"). If that does not clear them, the round with the least worst over the free
    nodes is repaired node by node (:func:`mbtopo.grid.repair.repair_orthogonality`, with the
    first-layer nodes turning about their wall nodes; ``repaired`` in the report counts the
    moves; docs/grid.md, "Repairing the worst orthogonality"), and that is returned.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> from mbtopo.grid import generate
    >>> g0 = generate(two_block_shape(p=5), max_cells=200, smooth=False)
    >>> g1, rep = smooth_grid(g0)
    >>> rep.n_free > 0 and g1.interface_mismatch() == 0.0
    True
    """
    out, rep = _smooth_grid(grid, layers, np.zeros(grid.n_nodes, dtype=bool), kwargs)
    if "anchor" in kwargs or not kwargs.get("guard", True) or _tangled(out):
        return out, rep
    return _hold_orthogonality(grid, layers, kwargs, out, rep)


#: Rounds and reach (grid edges) of the holding of :func:`smooth_grid`.
HOLD_ROUNDS = 8
HOLD_RINGS = 2


def _hold_orthogonality(grid: MultiBlockGrid, layers: str, kwargs: dict[str, object], out: MultiBlockGrid,
                        rep: SmoothReport) -> tuple[MultiBlockGrid, SmoothReport]:
    """Smooth again with the free nodes near the nodes whose orthogonality ``out`` made worse
    than the starting grid's worst held where they started (see :func:`smooth_grid`).

    Winslow smoothing does not bound the largest angle deviation: on the automatic nozzle it
    turned a wall line (first-layer nodes anchored, turning about their wall nodes) until its
    first segment lay almost along the wall, 15 -> 84.3 deg off orthogonal, and at a block
    vertex of valence 3, which it keeps fixed, it moved the first nodes of the block edges until
    a corner read 84.5 deg off (the starting grid's worst: 82.7). Next to cells the starting
    grid folds, nodes are never held, and there the repair takes over (the gallery 30P-30N
    after random search, 8000 cells: 88.88 -> 89.61 deg smoothed, 88.885 with 109 nodes held,
    87.71 after 5 repair moves)."""
    from scipy import sparse

    from .quality import cell_corner_jacobians, node_orthogonality_deviation
    from .untangle import _jacobians

    fixed = np.zeros(grid.n_nodes, dtype=bool)
    fixed[grid.boundary_nodes()] = True
    cells = grid.cells()
    st = _core.build_stencil(np.ascontiguousarray(cells, dtype=np.int64), grid.n_nodes, fixed.astype(np.uint8))
    free = np.zeros(grid.n_nodes, dtype=bool)
    free[np.asarray(st.free_nodes)] = True
    d0 = node_orthogonality_deviation(grid)
    worst_free, worst = float(d0[free].max(initial=0.0)), float(d0.max(initial=0.0))
    edges = np.vstack([cells[:, [k, (k + 1) % 4]] for k in range(4)])
    adj = sparse.coo_matrix((np.ones(len(edges), dtype=np.int8), (edges[:, 0], edges[:, 1])),
                            shape=(grid.n_nodes, grid.n_nodes)).tocsr()
    adj = adj + adj.T
    # never held: nodes of the starting grid's folded cells and their neighbours (held there,
    # the fold would stay: the gallery 30P-30N after random search, 8000 cells)
    folded = np.zeros(grid.n_nodes, dtype=bool)
    folded[cells[(_jacobians(grid.nodes()[cells]) <= 0).any(axis=1)].ravel()] = True
    movable = ~(folded | (adj @ folded.astype(np.int8) > 0))
    held = np.zeros(grid.n_nodes, dtype=bool)
    now, now_rep = out, rep
    tried = []  # (worst deviation over the free nodes, round, grid, report, nodes held)
    for k in range(HOLD_ROUNDS + 1):
        d1 = node_orthogonality_deviation(now)
        bad = (free & (d1 >= worst_free)) | (d1 > worst)
        if not bad.any():
            return now, _with_held(now_rep, int(held.sum()))
        tried.append((float(d1[free].max(initial=0.0)), k, now, now_rep, int(held.sum())))
        if k == HOLD_ROUNDS:
            break
        near = bad
        for _ in range(HOLD_RINGS):
            near = near | (adj @ near.astype(np.int8) > 0)
        grow = near & ~fixed & ~held & movable
        if not grow.any():
            break
        held |= grow
        now, now_rep = _smooth_grid(grid, layers, held, kwargs)
        if _tangled(now):
            break
    # Holding has not cleared them: the round with the least worst over the free nodes, its
    # offenders repaired node by node (mbtopo.grid.repair)
    _, _, best, best_rep, n_held = min(tried, key=lambda t: t[:2])
    jac, sine = cell_corner_jacobians(best.nodes()[cells][free[cells].any(axis=1)])
    floor_j = float(jac.min(initial=np.inf))
    floor_s = max(float(sine.min(initial=np.inf)), math.sin(math.radians(max(0.0, 90.0 - worst_free))))
    pivot = wall_layer_anchors(best, layers="first")
    repaired, moves = repair_orthogonality(best, free, pivot, worst_free, worst,
                                           floor_jacobian=floor_j, floor_sine=floor_s)
    return repaired, _with_held(best_rep, n_held, moves)


def _with_held(rep: SmoothReport, held: int, repaired: int = 0) -> SmoothReport:
    return SmoothReport(rep.sweeps, rep.converged, rep.last_change, rep.rejected, rep.halved, rep.n_free,
                        rep.n_irregular, rep.floor_jacobian, rep.floor_scaled, held, repaired)


def _smooth_grid(grid: MultiBlockGrid, layers: str, held: np.ndarray,
                 kwargs: dict[str, object]) -> tuple[MultiBlockGrid, SmoothReport]:
    """:func:`smooth_grid` without the holding: ``held`` nodes are fixed as well."""
    kwargs = dict(kwargs)
    fixed = held.copy()
    fixed[grid.boundary_nodes()] = True
    kwargs.setdefault("sweeps", 500)
    kwargs.setdefault("omega", 1.5)
    xy0, cells = grid.nodes(), grid.cells()
    anchor = wall_layer_anchors(grid, layers=layers)
    anchor[fixed] = -1
    xy, rep = smooth_nodes(xy0, cells, fixed, **{"anchor": anchor, **kwargs})  # type: ignore[arg-type]
    out = grid.with_nodes(xy)
    if "anchor" in kwargs or not kwargs.get("guard", True) or layers == "first" or not _tangled(out):
        return out, rep
    # Still tangled: again from the start, untangling with only the first layer anchored. The
    # whole-line anchors keep every segment of a wall line at its TFI length, and a folded TFI
    # line cannot unfold by turning alone (annealed Williams A and B, the automatic 30P-30N at
    # 8000 cells stayed folded). Then the rest of the sweeps with the chosen anchors, their
    # lengths taken from the untangled grid.
    first_layer = wall_layer_anchors(grid, layers="first")
    first_layer[fixed] = -1
    total = int(kwargs["sweeps"])  # type: ignore[call-overload]
    xy2, done, runs = xy0, 0, []
    while done < total:
        step = min(UNTANGLE_SWEEPS, total - done)
        xy2, r = smooth_nodes(xy2, cells, fixed, **{**kwargs, "anchor": first_layer, "sweeps": step})  # type: ignore[arg-type]
        runs.append(r)
        done += step
        if not _tangled(grid.with_nodes(xy2)):
            break
    if done < total:
        xy2, r = smooth_nodes(xy2, cells, fixed, **{**kwargs, "anchor": anchor, "sweeps": total - done})  # type: ignore[arg-type]
        runs.append(r)
    out2 = grid.with_nodes(xy2)
    if _tangled(out2):
        return _untangled(grid, out, rep, fixed, first_layer, anchor, kwargs, xy2)
    last = runs[-1]
    return out2, SmoothReport(sum(r.sweeps for r in runs), last.converged, last.last_change,
                              sum(r.rejected for r in runs), sum(r.halved for r in runs), last.n_free,
                              last.n_irregular, runs[0].floor_jacobian, runs[0].floor_scaled)


#: Sweeps per round of the untangling phase of :func:`smooth_grid` (first layer anchored only).
UNTANGLE_SWEEPS = 50


def _untangled(grid: MultiBlockGrid, out: MultiBlockGrid, rep: SmoothReport, fixed: np.ndarray,
               first_layer: np.ndarray, anchor: np.ndarray, kwargs: dict[str, object],
               fallback: np.ndarray) -> tuple[MultiBlockGrid, SmoothReport]:
    """The last resort for a grid both smoothing runs left folded: move the nodes near its
    folded cells together (:func:`mbtopo.grid.untangle.untangle_nodes`, first layer turning
    about the wall nodes), from the first run's result ``out`` and else from the fallback run's
    nodes ``fallback``, then ``UNTANGLE_SWEEPS`` guarded sweeps with the chosen anchors. ``out``
    and its report are returned unchanged if folds remain in both."""
    from .untangle import untangle_nodes

    cells = grid.cells()
    for start in (out.nodes(), fallback):
        xy, left = untangle_nodes(start, cells, fixed, first_layer)
        if not left:
            break
    if left:
        return out, rep
    xy, r = smooth_nodes(xy, cells, fixed, **{**kwargs, "anchor": anchor, "sweeps": UNTANGLE_SWEEPS})  # type: ignore[arg-type]
    return grid.with_nodes(xy), SmoothReport(rep.sweeps + r.sweeps, r.converged, r.last_change,
                                             rep.rejected + r.rejected, rep.halved + r.halved,
                                             r.n_free, r.n_irregular, rep.floor_jacobian,
                                             rep.floor_scaled)


def _tangled(grid: MultiBlockGrid) -> bool:
    """Has any cell a corner Jacobian <= 0?"""
    from .quality import corner_jacobians

    return any(float(corner_jacobians(x)[0].min()) <= 0 for x in grid.blocks)

"""From a Topology to a MultiBlockGrid: intervals, edge nodes, TFI, elliptic smoothing."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from .. import constants
from ..errors import GridError, MbtopoError
from .edges import curve_nodes
from .intervals import assign_intervals, total_cells
from .multiblock import Interface, MultiBlockGrid, Patch, side_slice
from .spacing import curve_distributions
from .tfi import tfi
from .walllayer import enforce_wall_spacing

if TYPE_CHECKING:
    from ..topology import Topology

__all__ = ["generate", "algebraic_grid"]


def algebraic_grid(topo: Topology, counts: np.ndarray, wall_spacing: float | None) -> MultiBlockGrid:
    """The TFI grid of a topology with per-curve cell ``counts`` (no smoothing).

    Each curve's nodes are computed once and copied into every block that uses it, so the
    nodes of an interface coincide bit for bit.

    Raises
    ------
    GridError
        Counts that differ on opposite block sides (naming the block), or a curve that cannot
        carry its spacings.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> t = two_block_shape(p=5)
    >>> g = algebraic_grid(t, assign_intervals(t, spacing=0.25), None)
    >>> [b.shape for b in g.blocks]
    [(5, 7, 2), (5, 7, 2)]
    """
    counts = np.asarray(counts, dtype=np.int64)
    if counts.shape != (topo.n_curves,):
        raise GridError(f"need one cell count per curve ({topo.n_curves}), got shape {counts.shape}")
    dists = curve_distributions(topo, counts, wall_spacing)
    nodes = [curve_nodes(topo, c, dists[c]) for c in range(topo.n_curves)]
    nv = topo.n_vertices
    curve_ids = []
    nxt = nv
    for c in range(topo.n_curves):
        v0, v1 = topo.curve_ends(c)
        m = int(counts[c]) - 1
        curve_ids.append(np.concatenate([[v0], np.arange(nxt, nxt + m), [v1]]).astype(np.int64))
        nxt += m
    blocks, ids = [], []
    for b in range(topo.n_blocks):
        sides = topo.block_sides(b)
        ni = int(counts[sides[0][0]]) + 1
        nj = int(counts[sides[1][0]]) + 1
        if counts[sides[2][0]] + 1 != ni or counts[sides[3][0]] + 1 != nj:
            raise GridError(f"block {b}: opposite sides have different cell counts "
                            f"({[int(counts[c]) for c, _ in sides]} on curves "
                            f"{[c for c, _ in sides]}); assign counts per chord class")
        xyz = [nodes[c][::-1] if rev else nodes[c] for c, rev in sides]
        nid = np.empty((ni, nj), dtype=np.int64)
        nid[1:-1, 1:-1] = np.arange(nxt, nxt + (ni - 2) * (nj - 2)).reshape(ni - 2, nj - 2)
        nxt += (ni - 2) * (nj - 2)
        for s, (c, rev) in enumerate(sides):
            side_slice(nid, s)[...] = curve_ids[c][::-1] if rev else curve_ids[c]
        x = tfi(xyz[0], xyz[1], xyz[2][::-1], xyz[3][::-1])
        blocks.append(x)
        ids.append(nid)
    interfaces, patches = [], []
    for c in range(topo.n_curves):
        uses = topo.curve_blocks(c)
        lp = topo.curve_loop(c)
        if lp is not None:
            loop = topo.domain.loops[lp[0]]
            kind = "wall" if loop.kind == "element" else "farfield"
            patches += [Patch(loop.name, kind, b, s, c) for b, s in uses]
        if len(uses) == 2:
            (b1, s1), (b2, s2) = uses
            r1 = topo.block_sides(b1)[s1][1]
            r2 = topo.block_sides(b2)[s2][1]
            interfaces.append(Interface(b1, s1, b2, s2, r1 != r2, c))
    return MultiBlockGrid(blocks, ids, interfaces, patches)


def generate(topology: Topology, wall_spacing: float | None = 1e-5, max_cells: int | None = None,
             spacing: float | None = None, smooth: bool = True, *,
             counts: Mapping[int, int] | None = None, n_min: int = 2, sweeps: int = 500,
             omega: float = 1.5) -> MultiBlockGrid:
    """Generate the multiblock grid of a topology.

    Parameters
    ----------
    topology : Topology
    wall_spacing : float or None
        First-cell height on every wall-normal grid line (absolute length, e.g. 1e-5 for
        1e-5 chord on a unit-chord aerofoil). ``None``: no wall clustering.
    max_cells : int, optional
        Total cell budget (default 20 000 when ``spacing`` is not given).
    spacing : float, optional
        Target cell size instead of a budget.
    smooth : bool
        Elliptic smoothing after TFI (:func:`mbtopo.grid.smooth.smooth_grid`).
    counts : mapping of curve id to int, optional
        Hard cell counts for chosen curves.
    n_min : int
        Least cells per chord class.
    sweeps, omega
        Smoothing sweep limit and SOR factor (500 and 1.5: on the examples at 20 000 cells
        these beat 200 and 1.0 on the worst orthogonality and non-orthogonality; see
        docs/grid.md).

    Returns
    -------
    MultiBlockGrid

    Raises
    ------
    TopologyError
        Interval assignment conflicts (naming the curves).
    GridError
        A curve cannot carry the spacings asked for, or a block still has an inverted or
        degenerate cell after smoothing (the block and cell are named).

    Examples
    --------
    >>> from mbtopo.topology.examples import o8_naca0012
    >>> g = generate(o8_naca0012(p=10), wall_spacing=1e-4, max_cells=3000)
    >>> g.n_blocks, g.n_cells <= 3000
    (8, True)
    """
    if wall_spacing is not None and not (np.isfinite(wall_spacing) and wall_spacing > 0):
        raise GridError(f"wall_spacing must be a positive length, got {wall_spacing!r}")
    if spacing is None and max_cells is None:
        max_cells = 20_000
    n = assign_intervals(topology, spacing=spacing, max_cells=max_cells, counts=counts, n_min=n_min,
                         wall_spacing=wall_spacing)
    cells = total_cells(topology, n)
    if cells > constants.GRID_MAX_CELLS:
        raise GridError(f"the requested grid has {cells} cells, above the limit of "
                        f"{constants.GRID_MAX_CELLS} (mbtopo.constants.GRID_MAX_CELLS); use a larger "
                        "spacing= or a smaller max_cells=")
    grid = algebraic_grid(topology, n, wall_spacing)
    if wall_spacing is not None:
        grid = enforce_wall_spacing(grid, wall_spacing)
    if smooth:
        from .smooth import smooth_grid

        grid, _ = smooth_grid(grid, sweeps=sweeps, omega=omega)
    _check_valid(grid, topology, n, wall_spacing)
    return grid


def _short_wall_normal_sides(topo: Topology, counts: np.ndarray, block: int,
                             wall_spacing: float | None) -> list[tuple[int, int, int]]:
    """``(curve, cells, cells needed)`` for the wall-normal sides of ``block`` with fewer cells
    than growing from the wall spacing at ``GRID_MAX_GROWTH`` takes to reach their length."""
    if wall_spacing is None:
        return []
    from .intervals import curve_lengths, growth_count
    from .spacing import wall_locked_ends

    locked = wall_locked_ends(topo)
    lengths = curve_lengths(topo)
    out = []
    for c, _ in topo.block_sides(block):
        if topo.curve_kind(c) != "interior" or not locked[c].any():
            continue
        if locked[c].all():
            need = 2 * growth_count(0.5 * lengths[c], wall_spacing, constants.GRID_MAX_GROWTH)
        else:
            need = growth_count(lengths[c], wall_spacing, constants.GRID_MAX_GROWTH)
        if counts[c] < need:
            out.append((c, int(counts[c]), need))
    return out


def _reflex_corners(topo: Topology, block: int) -> str:
    """A note on the block's corners above 180 deg (a Coons patch folds next to them), or ''."""
    from ..process import cost
    from ..topology.report import corner_angles

    # C_v's angle (the curve tangent, the exact wall tangent) where the cost has the corner:
    # what the grid's edges leave the corner along; the first segments of a wall curve that
    # wraps round a trailing edge can be 100 deg off it
    # (first segments where the cost cannot be evaluated: this note must not replace the error)
    ang = corner_angles(topo)[block]
    try:
        cb = cost(topo)
    except MbtopoError:
        cb = None
    if cb is not None:
        on = np.asarray(cb.corner_block) == block
        ang[np.asarray(cb.corner_index)[on]] = np.degrees(np.asarray(cb.corner_theta)[on])
    bad = [(int(topo.blocks[block, k]), float(ang[k])) for k in range(4) if ang[k] > 180.0]
    if not bad:
        return ""
    at = ", ".join(f"{a:.1f} deg at vertex {v} {np.round(topo.vertices[v], 6).tolist()}" for v, a in bad)
    return (f"; the block has a corner above 180 deg ({at}), which TFI cannot map without "
            "folding and smoothing may not open: move the vertex or its curves (process the "
            "topology again, or by another method)")


def _check_valid(grid: MultiBlockGrid, topo: Topology | None = None, counts: np.ndarray | None = None,
                 wall_spacing: float | None = None) -> None:
    """Raise GridError naming the first block with an inverted or degenerate cell (and, given
    the topology and counts, the block's wall-normal sides too short of cells for the wall
    spacing)."""
    from .quality import corner_jacobians

    for b, x in enumerate(grid.blocks):
        jac, _ = corner_jacobians(x)
        worst = jac.min(-1)
        if worst.min() <= 0:
            i, j = np.unravel_index(int(np.argmin(worst)), worst.shape)
            why = "the block's curves cross or fold (check the topology with `mbtopo check`)"
            short = [] if topo is None or counts is None else _short_wall_normal_sides(topo, counts, b, wall_spacing)
            if short:
                sides = ", ".join(f"curve {c} has {n} cells, {need} needed" for c, n, need in short)
                why = (f"its wall-normal sides have too few cells to grow from the wall spacing "
                       f"{wall_spacing:g} at ratio {constants.GRID_MAX_GROWTH} ({sides}), so the "
                       "cell budget may not carry this wall spacing on this topology; try a larger "
                       "max_cells (or spacing=) or a larger wall_spacing, else check the topology "
                       "with `mbtopo check`")
            if topo is not None:
                why += _reflex_corners(topo, b)
            raise GridError(
                f"block {b}: {int((worst <= 0).sum())} of {worst.size} cells are inverted or "
                f"degenerate (smallest corner Jacobian {worst.min():.3g} at cell ({i}, {j}), near "
                f"{x[i, j].tolist()}); {why}")

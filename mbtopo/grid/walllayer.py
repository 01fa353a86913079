"""Exact first-cell height on every grid line that leaves a wall, after TFI.

TFI blends NORMALISED arclengths, so inside a block the first cell off a wall is the wall
spacing only on the two block sides (the wall-normal curves), not on the lines between them
(up to 48 % off on c3_naca0012). Each such line keeps its TFI shape and is re-parametrised by
a smooth monotone map of its own normalised arclength t,

    F(t) = t + c0 t (1 - t)^2 - c1 t^2 (1 - t),

with c0, c1 chosen so the first interval (and, for a wall at both ends, the last) is exactly
the wall spacing. Near a wall every interval is scaled by about 1 + c0, so the TFI growth
ratios are kept; F'(1) = 1 + c1 (F'(0) = 1 + c0) so the far end of a one-wall line keeps its
spacing. F is monotone for -1 < c < 3; |c| <= 0.5 for a 1.5x correction.
"""

from __future__ import annotations

import numpy as np

from ..errors import GridError
from .distribution import cluster, end_remap
from .multiblock import MultiBlockGrid

__all__ = ["enforce_wall_spacing"]


def _redistribute(line: np.ndarray, h0: float, h1: float | None) -> np.ndarray:
    """Nodes along the polyline ``line`` with first interval ``h0`` (and last ``h1``)."""
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(line, axis=0).T))])
    length = s[-1]
    n = len(line) - 1
    if n < 2 or length <= 0:
        return line
    t = s / length
    cap = 1.0 / n  # as in spacing.py: never coarser than the uniform cell
    d0 = min(h0 / length, cap)
    d1 = None if h1 is None else min(h1 / length, cap)
    r = end_remap(t, d0, d1)
    f = None if r is None else r[0]
    if f is None or not np.all(np.diff(f) > 0):
        # the TFI spacing is too far from the wall spacing for a gentle correction (it folds
        # for c outside (-1, 3)), or one interior node is asked for both ends: a fresh Vinokur
        # distribution instead, with the wall spacing at the wall and the line's own last
        # interval (or the other wall's) at the far end, both exact (cluster corrects
        # Vinokur's end slopes until the intervals match)
        why = ("one interior node cannot give both end cells" if r is None
               else f"correction factors {r[1]:.3g}, {r[2]:.3g} fold it")
        try:
            f = cluster(n, d0, d1 if d1 is not None else 1.0 - t[-2])
        except GridError as exc:
            raise GridError(f"cannot re-distribute a grid line of {n} cells to a first cell of {h0:.6g} "
                            f"({why}, and {exc}); add cells to this line") from None
    f[0], f[-1] = 0.0, 1.0
    q = f * length
    out = np.column_stack([np.interp(q, s, line[:, 0]), np.interp(q, s, line[:, 1])])
    out[0], out[-1] = line[0], line[-1]
    # The first cell is measured as the distance from the wall node, the distribution as
    # arclength: where the line turns before the first node (its first TFI segment shorter
    # than the spacing; a block of 2-3 cells a side on a short budget: the cleanup="blocks"
    # 30P-30N at 8000 cells, 0.947 of the spacing) the node goes where the line is at that
    # distance instead, if that point still comes before the next node along the line.
    if q[1] > s[1]:
        p, at = _at_distance(line, s, h0)
        if at < q[2]:
            out[1] = p
    if h1 is not None and q[-2] < s[-2]:
        p, at = _at_distance(line[::-1], length - s[::-1], h1)
        if length - at > q[-3]:
            out[-2] = p
    return out


def _at_distance(line: np.ndarray, s: np.ndarray, h: float) -> tuple[np.ndarray, float]:
    """The first point of the polyline ``line`` (arclengths ``s``) at distance ``h`` from its
    first point, and its arclength (the last point if none is that far).

    Examples
    --------
    >>> line = np.array([[0.0, 0.0], [0.6, 0.0], [0.6, 1.0]])
    >>> p, at = _at_distance(line, np.array([0.0, 0.6, 1.6]), 1.0)
    >>> p.round(12).tolist(), round(at, 12)
    ([0.6, 0.8], 1.4)
    """
    o = line[0]
    for k in range(len(line) - 1):
        a, b = line[k], line[k + 1]
        if np.hypot(*(b - o)) < h:
            continue
        d, e = b - a, a - o  # |e + u d| = h for u in [0, 1]: the larger root of the quadratic
        qa, qb, qc = d @ d, 2.0 * (d @ e), e @ e - h * h
        u = (-qb + np.sqrt(max(qb * qb - 4.0 * qa * qc, 0.0))) / (2.0 * qa) if qa > 0 else 0.0
        u = min(max(u, 0.0), 1.0)
        return a + u * d, float(s[k] + u * (s[k + 1] - s[k]))
    return line[-1].copy(), float(s[-1])


def enforce_wall_spacing(grid: MultiBlockGrid, wall_spacing: float) -> MultiBlockGrid:
    """Re-distribute the lines leaving wall patches so their first cell is ``wall_spacing``.

    Only block-interior nodes move (the lines at the block's own sides are topology curves,
    already distributed with the wall spacing), so interfaces stay matched.

    Examples
    --------
    >>> from mbtopo.grid import algebraic_grid, assign_intervals
    >>> from mbtopo.grid.quality import first_layer_heights
    >>> from mbtopo.topology.examples import c3_naca0012
    >>> t = c3_naca0012(p=10)
    >>> g = enforce_wall_spacing(algebraic_grid(t, assign_intervals(t, max_cells=3000), 1e-5), 1e-5)
    >>> h = first_layer_heights(g)
    >>> bool(np.allclose(h, 1e-5, rtol=1e-6))
    True
    """
    blocks = [b.copy() for b in grid.blocks]
    walls: dict[int, set[int]] = {}
    for p in grid.patches:
        if p.kind == "wall":
            walls.setdefault(p.block, set()).add(p.side)
    for b, sides in walls.items():
        x = blocks[b]
        # grid lines along j (between sides 0 and 2), then along i (sides 3 and 1) as the rows
        # of the transposed view, which writes through to x
        for lo, hi, rows in ((0, 2, x), (3, 1, x.transpose(1, 0, 2))):
            if not sides & {lo, hi} or rows.shape[1] <= 2:
                continue
            h0 = wall_spacing if lo in sides else None
            h1 = wall_spacing if hi in sides else None
            for i in range(1, rows.shape[0] - 1):
                try:
                    if h0 is None:
                        assert h1 is not None
                        rows[i, ::-1] = _redistribute(rows[i, ::-1], h1, None)
                    else:
                        rows[i, :] = _redistribute(rows[i, :], h0, h1)
                except GridError as exc:
                    raise GridError(f"block {b}, grid line {i} of those leaving wall side "
                                    f"{lo if h0 is not None else hi}: {exc}") from None
    return MultiBlockGrid(blocks, grid.node_ids, grid.interfaces, grid.patches)

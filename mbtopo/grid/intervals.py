"""Interval assignment: one cell count per chord class (ALGORITHMS.md 4.7)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from .. import constants
from ..errors import TopologyError

if TYPE_CHECKING:
    from ..topology import Topology

__all__ = ["curve_lengths", "assign_intervals", "total_cells", "growth_count", "graded_count"]


def curve_lengths(topo: Topology) -> np.ndarray:
    """Length of every curve: the ORIGINAL loop arc for exterior curves, the polyline otherwise.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> L = curve_lengths(two_block_shape(p=5))
    >>> L.shape, bool((L > 0).all())
    ((7,), True)
    """
    out = np.empty(topo.n_curves)
    loops = topo.domain.loops
    for c in range(topo.n_curves):
        lp = topo.curve_loop(c)
        if lp is None:
            pts = topo.points_of(c)
            out[c] = float(np.hypot(*np.diff(pts, axis=0).T).sum())
        else:
            li, s0, s1 = lp
            out[c] = loops[li].arc_length(s0, s1)
    return out


def _classes(topo: Topology) -> np.ndarray:
    return np.array([topo.curve_chord(c) for c in range(topo.n_curves)], dtype=np.int64)


def total_cells(topo: Topology, counts: np.ndarray) -> int:
    """Number of cells of a grid with per-curve ``counts``.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> t = two_block_shape(p=5)
    >>> total_cells(t, assign_intervals(t, spacing=0.1)) > 0
    True
    """
    n = 0
    for b in range(topo.n_blocks):
        sides = topo.block_sides(b)
        n += int(counts[sides[0][0]]) * int(counts[sides[1][0]])
    return n


def _hard(topo: Topology, classes: np.ndarray, counts: Mapping[int, int] | None) -> dict[int, tuple[int, int]]:
    """Chord class -> (count, curve that set it), checking conflicts."""
    hard: dict[int, tuple[int, int]] = {}
    for c, n in (counts or {}).items():
        c = int(c)
        if not 0 <= c < topo.n_curves:
            raise TopologyError(f"hard cell count given for curve {c}, but the topology has "
                                f"curves 0..{topo.n_curves - 1}")
        if int(n) != n or n < 1:
            raise TopologyError(f"hard cell count for curve {c} must be a whole number >= 1, got {n!r}")
        k = int(classes[c])
        if k in hard and hard[k][0] != int(n):
            other = hard[k][1]
            raise TopologyError(
                f"conflicting hard cell counts: curve {other} was given {hard[k][0]} and curve {c} "
                f"{int(n)}, but they are in one chord class (opposite sides of blocks must match); "
                "give only one of them")
        hard[k] = (int(n), c)
    return hard


def growth_count(length: float, first: float, growth: float) -> int:
    """Cells a line of ``length`` needs from a first cell ``first`` at geometric ``growth``.

    Examples
    --------
    >>> growth_count(1.0, 1e-5, 1.2)
    55
    """
    if first >= length:
        return 1
    return int(math.ceil(math.log1p(length * (growth - 1.0) / first) / math.log(growth)))


def graded_count(length: float, first: float, growth: float, h: float) -> int:
    """Cells a line of ``length`` needs from a first cell ``first`` growing at ``growth`` until
    the cells are ``h`` long, then at ``h``: :func:`growth_count` if it reaches ``length``
    before that.

    Examples
    --------
    >>> graded_count(1.0, 1e-5, 1.2, 0.1), growth_count(1.0, 1e-5, 1.2)
    (56, 55)
    """
    if not h > first:
        return max(1, int(math.ceil(length / first - 1e-9)))
    k = int(math.ceil(math.log(h / first) / math.log(growth)))  # cells below h
    grown = first * (growth ** k - 1.0) / (growth - 1.0)
    if grown >= length:
        return growth_count(length, first, growth)
    return k + int(math.ceil((length - grown) / h - 1e-9))


def assign_intervals(topo: Topology, *, spacing: float | None = None,
                     max_cells: int | None = None, counts: Mapping[int, int] | None = None,
                     n_min: int = 2, wall_spacing: float | None = None,
                     max_growth: float = constants.GRID_MAX_GROWTH) -> np.ndarray:
    """Cell count of every curve, equal across each chord class.

    Parameters
    ----------
    topo : Topology
    spacing : float, optional
        Target cell size: a class gets ``ceil(max length / spacing)`` cells.
    max_cells : int, optional
        Total cell budget instead: the largest uniform ``spacing`` is searched for whose grid
        has at most ``max_cells`` cells (and is as close to it as the integer counts allow).
        Exactly one of ``spacing`` and ``max_cells`` must be given.
    counts : mapping of curve id to int, optional
        Hard counts; each fixes its curve's class.
    n_min : int
        Smallest count of a class without a hard count.
    wall_spacing : float, optional
        First-cell height on wall-normal lines. A class holding a curve with a wall-spaced end
        on a wall-normal line) then gets at least the :func:`growth_count` that reaches the
        curve's length from this first cell at ``max_growth`` (from both walls to the middle
        when it joins two), and a wall curve that is a side of a block with another wall side
        at a corner (:func:`mbtopo.grid.spacing.two_wall_corner_ends`, rule 1c) the
        :func:`graded_count` that grows from this first cell at ``max_growth`` to the spacing
        ``h`` of the uniform counts, then keeps it. If the budget cannot afford these minima
        they are dropped: the wall-normal ones first; then the two-wall ones become the
        :func:`growth_count` at ``GRID_TWO_WALL_GROWTH`` (the least that rule 1c takes; growing
        at ratio 2 to the end, the last cells along the 30P-30N gallery cove are 0.039 long
        on a 1e-5 wall layer), and are dropped last (the plain length-based counts are used),
        except that a curve wall-spaced at both ends
        (:func:`mbtopo.grid.spacing.wall_locked_ends`, which also counts wall curves at flat
        block corners) always gets at least 3 cells: with 2, its two end cells would have to
        make up the whole length.
    max_growth : float
        Largest cell-to-cell growth ratio on wall-normal lines for the minimum above.

    Returns
    -------
    ndarray of int64, shape (n_curves,)

    Raises
    ------
    TopologyError
        Two hard counts conflict in one class (both curves are named), a hard count is for a
        curve that does not exist, or ``max_cells`` is below what the hard counts and ``n_min``
        already need.

    Examples
    --------
    >>> from mbtopo.topology.examples import o8_naca0012
    >>> t = o8_naca0012(p=5)
    >>> n = assign_intervals(t, max_cells=2000)
    >>> all(n[t.block_sides(b)[0][0]] == n[t.block_sides(b)[2][0]] for b in range(t.n_blocks))
    True
    """
    if (spacing is None) == (max_cells is None):
        raise TopologyError("give exactly one of spacing= and max_cells= for interval assignment")
    if int(n_min) != n_min or n_min < 1:
        raise TopologyError(f"n_min must be a whole number >= 1, got {n_min!r}")
    classes = _classes(topo)
    nk = int(classes.max()) + 1 if len(classes) else 0
    hard = _hard(topo, classes, counts)
    lengths = curve_lengths(topo)
    lmax = np.zeros(nk)
    np.maximum.at(lmax, classes, lengths)

    gmin = np.zeros(nk, dtype=np.int64)  # growth minima of wall-normal lines
    two_wall: list[tuple[int, float]] = []  # (class, length) of wall curves at two-wall corners
    fmin = np.full(nk, int(n_min), dtype=np.int64)
    if wall_spacing is not None:
        if not (math.isfinite(wall_spacing) and wall_spacing > 0):
            raise TopologyError(f"wall_spacing must be a positive length, got {wall_spacing!r}")
        if not max_growth > 1.0:
            raise TopologyError(f"max_growth must be above 1, got {max_growth!r}")
        from .spacing import two_wall_corner_ends, wall_locked_ends

        two_wall = [(int(classes[c]), float(lengths[c])) for c in np.flatnonzero(two_wall_corner_ends(topo).any(axis=1))]
        for c, ends in enumerate(wall_locked_ends(topo)):
            k, length = int(classes[c]), float(lengths[c])
            if ends.all():  # 3 cells at the very least: 2 end cells cannot make up the length
                fmin[k] = max(fmin[k], 3)
            if topo.curve_kind(c) != "interior" or not ends.any():
                continue  # growth minima on wall-normal lines only (wall curves follow the wall)
            if ends.all():  # grows from both walls to the middle
                g = 2 * growth_count(0.5 * length, wall_spacing, max_growth)
            else:
                g = growth_count(length, wall_spacing, max_growth)
            gmin[k] = max(gmin[k], g)
    # gmin (1: kept, 0: dropped) and two_wall (2: graded, 1: at GRID_TWO_WALL_GROWTH, 0: dropped),
    # lowered in this order while the budget is short
    use_growth = [1, 2]

    def at(h: float) -> np.ndarray:
        with np.errstate(over="ignore"):
            kc = np.maximum(fmin, np.ceil(lmax / h - 1e-9)).astype(np.int64)
        if use_growth[0]:
            kc = np.maximum(kc, gmin)
        for k, length in two_wall if use_growth[1] else ():
            ws = float(wall_spacing)  # type: ignore[arg-type]
            kc[k] = max(kc[k], graded_count(length, ws, max_growth, h) if use_growth[1] == 2
                        else growth_count(length, ws, constants.GRID_TWO_WALL_GROWTH))
        for k, (n, _) in hard.items():
            kc[k] = n
        return kc[classes]

    if spacing is not None:
        if not (math.isfinite(spacing) and spacing > 0):
            raise TopologyError(f"spacing must be a positive length, got {spacing!r}")
        return at(float(spacing))
    assert max_cells is not None
    if int(max_cells) != max_cells or max_cells < 1:
        raise TopologyError(f"max_cells must be a whole number >= 1, got {max_cells!r}")
    hi = float(lmax.max()) * 2.0 + 1.0  # every free class at n_min
    least = total_cells(topo, at(hi))
    for tier, minima in ((0, gmin.any()), (1, bool(two_wall)), (1, bool(two_wall))):
        if least > max_cells and minima:
            use_growth[tier] -= 1
            least = total_cells(topo, at(hi))
    if least > max_cells:
        raise TopologyError(f"max_cells={max_cells} is below the {least} cells that the hard "
                            f"counts and n_min={n_min} already need")
    lo = hi * 1e-9
    if total_cells(topo, at(lo)) <= max_cells:
        return at(lo)
    for _ in range(200):  # bisection in log h; total_cells(at(h)) decreases with h
        mid = math.sqrt(lo * hi)
        if total_cells(topo, at(mid)) <= max_cells:
            hi = mid
        else:
            lo = mid
        if hi / lo < 1 + 1e-12:
            break
    return at(hi)

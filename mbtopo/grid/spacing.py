"""End spacings of every curve: wall spacing on wall-normal lines, matching across vertices.

A curve has ONE distribution, shared by the blocks on both sides of it, so interfaces match
point to point. The end spacing at each end of a curve is chosen by these rules (in order):

1. Wall-normal line: an interior curve whose end is on a wall (an ``"element"`` loop) gets
   ``wall_spacing`` (an absolute length: the first-cell height) there, and keeps it, unless
   it continues a wall curve through that vertex (rule 2; the wake cut of a C-grid continues
   the aerofoil surface's grid line at the trailing edge and is not wall-normal).
   A wall curve at a flat block corner (at least ``constants.GRID_FLAT_CORNER_DEG``, e.g. the
   172 deg corners of an O-grid's inner blocks at a sharp trailing edge) whose other side is
   such a wall-normal line gets ``wall_spacing`` there too, so the corner cell is not a sliver.
   Two wall curves that are adjacent sides of one block at a (not flat) corner both get
   ``wall_spacing`` there (rule 1c, :func:`two_wall_corner_ends`): each is the other's
   wall-normal line at that corner; only a curve with the cells to grow from it at
   ``constants.GRID_TWO_WALL_GROWTH`` (else the cells along the other wall are slivers).
2. Continuation: at a vertex, the curve that shares no block with this one continues the same
   grid line through the vertex (unique at a regular vertex). A free end starts from the
   continuation's spacing; then, for ``passes`` rounds, every end that is not a wall-normal end
   moves to the geometric mean of its own and its continuation's actual end interval, so the
   spacing on the two sides of a vertex approach each other. An end that several curve ends
   continue into (the wake cut at a C-grid trailing edge, continued by both ends of the
   aerofoil) takes the geometric mean of theirs.
3. Exterior curves with no continuation start from the geometric mean of ``length/cells`` of
   the curves of the same loop that meet at the vertex.
4. Any other end is free (one-sided stretching from the other end, or uniform), except:
5. Opposite sides: a curve with BOTH ends free (no continuation, not on a loop: a far-field
   ray leaving a vertex of more than four blocks, say), away from walls (no side of its blocks
   has a wall-normal end: near walls the growth there decides), takes, for ``passes`` rounds, at each
   end the geometric mean of the normalised end intervals (interval / curve length) of the
   opposite sides of its blocks at the same TFI node (side ``s`` starts where side ``s + 2``
   ends), times its own length. TFI (and blockMesh, which interpolates each block from its
   edges the same way) joins node ``i`` of a side to node ``i`` of the opposite side; such a
   curve left uniform against a clustered opposite side makes a fan of oblique cells (30P-30N
   gallery start: skewness 11.4 along the west C-cut ray, docs/export.md).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .. import constants
from ..errors import GridError
from .distribution import cluster
from .intervals import curve_lengths, growth_count

if TYPE_CHECKING:
    from ..topology import Topology

__all__ = ["continuations", "curve_distributions", "two_wall_corner_ends", "wall_locked_ends"]

#: Largest end interval, as a multiple of the uniform interval 1/n, an end may be given (a
#: wall spacing coarser than the uniform cell of its curve is reduced to that cell).
_MAX_END_FACTOR = 1.0


def continuations(topo: Topology) -> dict[tuple[int, int], tuple[int, int]]:
    """For each curve end ``(curve, end)`` (end 0 = v0, 1 = v1), the end continuing its line.

    Examples
    --------
    >>> from mbtopo.topology.examples import o8_naca0012
    >>> cont = continuations(o8_naca0012(p=5))
    >>> all(cont[cont[k]] == k for k in cont)
    True
    """
    at: dict[int, list[tuple[int, int]]] = {}
    blocks_of = [set(b for b, _ in topo.curve_blocks(c)) for c in range(topo.n_curves)]
    for c in range(topo.n_curves):
        for e, v in enumerate(topo.curve_ends(c)):
            at.setdefault(v, []).append((c, e))
    out: dict[tuple[int, int], tuple[int, int]] = {}
    for ends in at.values():
        for c, e in ends:
            cand = [(c2, e2) for c2, e2 in ends if c2 != c and not (blocks_of[c] & blocks_of[c2])]
            if len(cand) == 1:
                out[(c, e)] = cand[0]
    return out


def _is_wall_vertex(topo: Topology, v: int) -> bool:
    li = int(topo.vertex_loop[v])
    return li >= 0 and topo.domain.loops[li].kind == "element"


def _into(cont: dict[tuple[int, int], tuple[int, int]]) -> dict[tuple[int, int], list[tuple[int, int]]]:
    """The curve ends that continue into each curve end."""
    into: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for src, dst in cont.items():
        into.setdefault(dst, []).append(src)
    return into


def _opposites(topo: Topology) -> dict[tuple[int, int], list[tuple[int, int]]]:
    """For each curve end, the ends of the opposite sides (in each of its blocks) at the same node.

    Side ``s`` of a block runs from corner ``s`` to ``s + 1`` and side ``s + 2`` from ``s + 2``
    to ``s + 3``: TFI joins the start of side ``s`` to the end of side ``s + 2``.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> opp = _opposites(two_block_shape(p=5))
    >>> all(k in opp[o] for k in opp for o in opp[k])
    True
    """
    out: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for b in range(topo.n_blocks):
        sides = topo.block_sides(b)
        for s in range(4):
            (c, rev), (c2, rev2) = sides[s], sides[(s + 2) % 4]
            for at_start in (True, False):  # this side's start meets the opposite side's end
                e = int(rev) if at_start else 1 - int(rev)
                e2 = 1 - int(rev2) if at_start else int(rev2)
                out.setdefault((c, e), []).append((c2, e2))
    return out


def wall_locked_ends(topo: Topology, cont: dict[tuple[int, int], tuple[int, int]] | None = None) -> np.ndarray:
    """``(n_curves, 2)`` mask of the curve ends that take the wall spacing (rules 1 and 1b).

    Interval assignment uses it too: a curve with such ends needs enough cells to grow away
    from them (:func:`mbtopo.grid.intervals.assign_intervals`).

    Examples
    --------
    >>> from mbtopo.topology.examples import o8_naca0012
    >>> t = o8_naca0012(p=5)
    >>> m = wall_locked_ends(t)
    >>> m.shape == (t.n_curves, 2), bool(m.any())
    (True, True)
    """
    cont = continuations(topo) if cont is None else cont
    into = _into(cont)
    nc = topo.n_curves
    locked = np.zeros((nc, 2), dtype=bool)
    for c in range(nc):
        interior = topo.curve_kind(c) == "interior"
        for e, v in enumerate(topo.curve_ends(c)):
            continues_wall = any(topo.curve_kind(c2) == "exterior" for c2, _ in into.get((c, e), []))
            if interior and _is_wall_vertex(topo, v) and not continues_wall:
                locked[c, e] = True
    # Rule 1b: a wall curve at a flat block corner (>= GRID_FLAT_CORNER_DEG) whose other side is
    # a wall-normal line also takes the wall spacing (matched sides of the corner cell).
    from ..topology.report import corner_angles

    ang = corner_angles(topo)
    for b in range(topo.n_blocks):
        sides = topo.block_sides(b)
        for s in range(4):
            if ang[b, s] < constants.GRID_FLAT_CORNER_DEG:
                continue
            v = int(topo.blocks[b][s])
            if not _is_wall_vertex(topo, v):
                continue
            pair = [sides[s][0], sides[s - 1][0]]
            for c, c2 in (pair, pair[::-1]):
                if topo.curve_kind(c) != "exterior" or topo.curve_kind(c2) != "interior":
                    continue
                if not locked[c2, topo.curve_ends(c2).index(v)]:
                    continue
                for e, ve in enumerate(topo.curve_ends(c)):
                    if ve == v:
                        locked[c, e] = True
    return locked


def two_wall_corner_ends(topo: Topology) -> np.ndarray:
    """``(n_curves, 2)`` mask of rule 1c: the ends of wall curves that are adjacent sides of one
    block at a corner below ``GRID_FLAT_CORNER_DEG`` (a cove corner), where each is the other's
    wall-normal line (the grid lines leaving one wall start along the other).

    :func:`curve_distributions` gives such an end the wall spacing when the curve has the cells
    to grow from it (``GRID_TWO_WALL_GROWTH``). Block 659 of the automatic 30P-30N topology (a
    90 deg corner, 3-4 cells a side) had first cells of 0.007-0.009 there at a wall spacing of
    1e-5; an L-shaped body's corner 0.031 against 1e-4. At a flat two-wall corner locking both
    walls made the corner cell degenerate (a zero corner Jacobian), so flat corners are left out.

    Examples
    --------
    >>> from mbtopo.topology.examples import o8_naca0012
    >>> bool(two_wall_corner_ends(o8_naca0012(p=5)).any())  # no block has two wall sides
    False
    """
    from ..topology.report import corner_angles

    ang = corner_angles(topo)
    out = np.zeros((topo.n_curves, 2), dtype=bool)
    for b in range(topo.n_blocks):
        sides = topo.block_sides(b)
        for s in range(4):
            v = int(topo.blocks[b][s])
            c, c2 = sides[s][0], sides[s - 1][0]
            if (ang[b, s] >= constants.GRID_FLAT_CORNER_DEG or c == c2 or not _is_wall_vertex(topo, v)
                    or topo.curve_kind(c) != "exterior" or topo.curve_kind(c2) != "exterior"
                    or not (_on_wall(topo, c) and _on_wall(topo, c2))):
                continue
            for cc in (c, c2):
                for e, ve in enumerate(topo.curve_ends(cc)):
                    if ve == v:
                        out[cc, e] = True
    return out


def _on_wall(topo: Topology, c: int) -> bool:
    """Whether exterior curve ``c`` lies on an element loop (a wall, not the far field)."""
    lp = topo.curve_loop(c)
    return lp is not None and topo.domain.loops[lp[0]].kind == "element"


def curve_distributions(topo: Topology, counts: np.ndarray, wall_spacing: float | None, *,
                        passes: int = 4) -> list[np.ndarray]:
    """Normalised distribution of every curve (in its own v0 -> v1 direction).

    Parameters
    ----------
    topo : Topology
    counts : ndarray of int, shape (n_curves,)
        Cells per curve (from :func:`mbtopo.grid.intervals.assign_intervals`).
    wall_spacing : float or None
        First-cell height on wall-normal lines (absolute length); ``None`` for no wall rule.
    passes : int
        Rounds of spacing matching across vertices (rule 2 of the module docstring).

    Returns
    -------
    list of ndarray
        ``counts[c] + 1`` values from 0 to 1 per curve.

    Raises
    ------
    GridError
        A wall spacing that is not a positive length, or spacings that a curve cannot carry
        (the message names the curve).

    Examples
    --------
    >>> from mbtopo.topology.examples import o8_naca0012
    >>> from mbtopo.grid.intervals import assign_intervals
    >>> t = o8_naca0012(p=5)
    >>> d = curve_distributions(t, assign_intervals(t, max_cells=2000), 1e-5)
    >>> len(d) == t.n_curves
    True
    """
    if wall_spacing is not None and not (math.isfinite(wall_spacing) and wall_spacing > 0):
        raise GridError(f"wall_spacing must be a positive length, got {wall_spacing!r}")
    lengths = curve_lengths(topo)
    nc = topo.n_curves
    cont = continuations(topo)
    into = _into(cont)
    partners = {k: [cont[k]] if k in cont else into[k] for k in set(cont) | set(into)}
    locked = wall_locked_ends(topo, cont) if wall_spacing is not None else np.zeros((nc, 2), dtype=bool)
    if wall_spacing is not None:  # rule 1c, where the wall curve can grow from the spacing
        two = two_wall_corner_ends(topo)
        for c in np.flatnonzero(two.any(axis=1)):
            if counts[c] >= growth_count(lengths[c], wall_spacing, constants.GRID_TWO_WALL_GROWTH):
                locked[c] |= two[c]
    target = np.where(locked, wall_spacing if wall_spacing is not None else np.nan, np.nan)
    # Rule 3: exterior ends without a continuation.
    ends_at: dict[int, list[int]] = {}  # vertex -> the curves ending there (in curve order, once per end)
    for c2 in range(nc):
        for v2 in topo.curve_ends(c2):
            ends_at.setdefault(int(v2), []).append(c2)
    for c in range(nc):
        lp = topo.curve_loop(c)
        if lp is None:
            continue
        for e, v in enumerate(topo.curve_ends(c)):
            if (c, e) in cont or locked[c, e]:  # locked: rule 1c at a two-wall block corner
                continue
            hs = [lengths[c2] / counts[c2] for c2 in ends_at[int(v)]
                  if (topo.curve_loop(c2) or (-1,))[0] == lp[0]]
            target[c, e] = float(np.exp(np.mean(np.log(hs))))

    # cluster() of each (cells, end spacings) once: the passes below rebuild every curve, and
    # most curves' ends do not change from one pass to the next
    made: dict[tuple[int, float | None, float | None], np.ndarray] = {}

    def cluster_once(n: int, d0: float | None, d1: float | None) -> np.ndarray:
        key = (n, d0, d1)
        if key not in made:
            made[key] = cluster(n, d0, d1)
        return made[key].copy()

    def build(c: int) -> np.ndarray:
        n = int(counts[c])
        cap = min(0.45, _MAX_END_FACTOR / n)  # an end spacing above uniform is not clustering
        d = [None if np.isnan(target[c, e]) else min(target[c, e] / lengths[c], cap) for e in (0, 1)]
        try:
            return cluster_once(n, d[0], d[1])
        except GridError as exc:
            # Too few cells for both ends (two intervals must add up to the length): keep the
            # wall-normal end and free the matched one, then give up naming the curve.
            # With no wall-normal end (two matched ends, e.g. a 2-cell curve asked for 0.45 at
            # both ends), keep the finer end: it is the one that limits its neighbour's growth.
            if d[0] is not None and d[1] is not None and not locked[c].all():
                if locked[c].any():
                    keep = [d[e] if locked[c, e] else None for e in (0, 1)]
                else:
                    keep = [d[0], None] if d[0] <= d[1] else [None, d[1]]
                try:
                    return cluster(n, keep[0], keep[1])
                except GridError:
                    pass
            raise GridError(f"curve {c} (length {lengths[c]:.6g}, {n} cells): {exc}") from exc

    # Rule 5: a curve whose two ends rules 1-3 leave free follows the ends of the opposite sides
    # of its blocks, so the two sides TFI blends in a block have like normalised distributions.
    opposite = _opposites(topo)

    # Only away from walls: no side of the curve's blocks has a wall-normal end.
    near_wall = [any(locked[c2].any() for b, _ in topo.curve_blocks(c) for c2, _ in topo.block_sides(b))
                 for c in range(nc)]

    def unset(k: tuple[int, int]) -> bool:
        return bool(np.isnan(target[k])) and k not in partners and not near_wall[k[0]]

    free = [k for k in opposite if unset(k) and unset((k[0], 1 - k[1]))]
    dist = [build(c) for c in range(nc)]

    def actual(c: int, e: int) -> float:
        t = dist[c]
        return float((t[1] - t[0]) if e == 0 else (t[-1] - t[-2])) * lengths[c]

    for _ in range(max(0, passes)):
        new = target.copy()
        for (c, e), ends in partners.items():
            if locked[c, e]:
                continue
            other = float(np.exp(np.mean([math.log(actual(c2, e2)) for c2, e2 in ends])))
            own = target[c, e] if not np.isnan(target[c, e]) else other
            new[c, e] = math.sqrt(own * other)
        for c, e in free:
            rel = float(np.exp(np.mean([math.log(actual(c2, e2) / lengths[c2]) for c2, e2 in opposite[(c, e)]])))
            new[c, e] = rel * lengths[c]
        target = new
        dist = [build(c) for c in range(nc)]
    return dist

"""Local repair of the worst node orthogonality left by elliptic smoothing.

:func:`mbtopo.grid.smooth.smooth_grid` calls :func:`repair_orthogonality` as its last resort,
when holding nodes at their starting positions has not brought every node back within the
starting grid's worst orthogonality (docs/grid.md, "Repairing the worst orthogonality"). It
moves one node at a time, by a compass search, to lower the largest orthogonality deviation
among the nodes whose central differences use it; a move never lowers any cell's least corner
Jacobian or corner sine below its value before the move or the floors given, whichever is
less, and a first-layer node only turns about the wall node below it, so the first-cell height
is kept exactly.
"""

from __future__ import annotations

import numpy as np

from .. import _core
from ..errors import GridError
from .multiblock import MultiBlockGrid

__all__ = ["node_stencils", "stencil_deviation", "repair_orthogonality"]

#: Rounds over the nodes next to the offending nodes, iterations of one node's compass search.
REPAIR_ROUNDS = 20
REPAIR_ITERATIONS = 40
#: The compass search stops once its step is below this fraction of its first step.
REPAIR_MIN_STEP = 1e-6


def node_stencils(grid: MultiBlockGrid) -> tuple[np.ndarray, np.ndarray]:
    """The node and the four difference nodes of every node of every block.

    Row ``k`` of the second array holds the global ids at (i+1, j), (i-1, j), (i, j+1), (i, j-1)
    of the node whose global id is the first array's ``k``, clipped at the block's edges (the
    one-sided differences of :func:`mbtopo.grid.quality.node_orthogonality`). A node shared by
    several blocks has a row for each.

    Examples
    --------
    >>> b = np.stack(np.meshgrid([0.0, 1, 2], [0.0, 1], indexing="ij"), axis=-1)
    >>> node, four = node_stencils(MultiBlockGrid([b], [np.arange(6).reshape(3, 2)], [], []))
    >>> node.tolist(), four[2].tolist()
    ([0, 1, 2, 3, 4, 5], [4, 0, 3, 2])
    """
    node, four = [], []
    for ids in grid.node_ids:
        ni, nj = ids.shape
        i, j = np.meshgrid(np.arange(ni), np.arange(nj), indexing="ij")
        node.append(ids.ravel())
        four.append(np.stack([ids[np.minimum(i + 1, ni - 1), j], ids[np.maximum(i - 1, 0), j],
                              ids[i, np.minimum(j + 1, nj - 1)], ids[i, np.maximum(j - 1, 0)]], -1).reshape(-1, 4))
    return np.concatenate(node), np.concatenate(four)


def stencil_deviation(rx: np.ndarray, re: np.ndarray) -> np.ndarray:
    """``abs(angle - 90)`` in degrees, the angle signed from ``rx`` to ``re`` (``(..., 2)``
    differences), as in :func:`mbtopo.grid.quality.node_orthogonality`.

    Examples
    --------
    >>> stencil_deviation(np.array([[1.0, 0.0]]), np.array([[1.0, 1.0]])).round(9).tolist()
    [45.0]
    """
    cross = rx[..., 0] * re[..., 1] - rx[..., 1] * re[..., 0]
    return np.abs(np.degrees(np.arctan2(cross, (rx * re).sum(-1))) - 90.0)


def repair_orthogonality(grid: MultiBlockGrid, movable: np.ndarray, pivot: np.ndarray,
                         limit_free: float, limit_all: float, *, floor_jacobian: float,
                         floor_sine: float, rounds: int = REPAIR_ROUNDS) -> tuple[MultiBlockGrid, int]:
    """Move nodes next to those whose orthogonality deviation breaks the limits, to lower it.

    A node breaks the limits if it is ``movable`` and its deviation (largest over its blocks,
    :func:`mbtopo.grid.quality.node_orthogonality_deviation`) is at least ``limit_free``, or any
    node's deviation is above ``limit_all``. Each round visits the movable nodes in the
    difference stencils of the breaking nodes (and those nodes), in id order; each takes the
    position, found by a compass search of at most ``REPAIR_ITERATIONS`` steps, that lowers the
    largest deviation among the nodes whose stencils use it (and, at an equal largest, their sum
    of squares). A position is refused if it lowers some cell's least corner cross product below
    the lesser of its value before and ``floor_jacobian``, or its least corner sine below the
    lesser of its value before and ``floor_sine``. A node with ``pivot >= 0`` keeps its distance
    from that node and only turns about it. Rounds stop once no node breaks the limits, a round
    moves nothing, or after ``rounds``. So the largest deviation over any set of nodes touched
    by a move never grows, and neither does any cell's corner minimum below the floors.

    Returns the repaired grid and the number of node moves.

    Raises
    ------
    GridError
        ``movable`` or ``pivot`` not one value per node, or a pivot id out of range.

    Examples
    --------
    >>> x, y = np.meshgrid(np.linspace(0, 2, 3), np.linspace(0, 2, 3), indexing="ij")
    >>> b = np.stack([x, y], -1); b[1, 1] = [1.6, 1.5]                  # a skewed centre
    >>> g = MultiBlockGrid([b], [np.arange(9).reshape(3, 3)], [], [])
    >>> mov = np.zeros(9, bool); mov[4] = True
    >>> g2, moves = repair_orthogonality(g, mov, np.full(9, -1), 0.0, 90.0,
    ...                                  floor_jacobian=0.0, floor_sine=0.0)
    >>> moves, np.round(g2.blocks[0][1, 1], 4).tolist()
    (1, [1.0, 1.0])
    """
    movable, pivot = np.asarray(movable), np.asarray(pivot)
    if movable.shape != (grid.n_nodes,) or pivot.shape != (grid.n_nodes,):
        raise GridError(f"repair_orthogonality: movable and pivot need one value per node ({grid.n_nodes}), "
                        f"got shapes {movable.shape} and {pivot.shape}")
    if pivot.size and (pivot.min() < -1 or pivot.max() >= grid.n_nodes):
        raise GridError(f"repair_orthogonality: pivot ids must be -1 or lie in 0..{grid.n_nodes - 1}")
    onode, four = node_stencils(grid)
    xy, res = _core.repair_orthogonality(
        grid.nodes(), onode, four, np.ascontiguousarray(grid.cells(), dtype=np.int64),
        np.ascontiguousarray(movable, dtype=np.uint8), np.ascontiguousarray(pivot, dtype=np.int64),
        float(limit_free), float(limit_all), float(floor_jacobian), float(floor_sine), int(rounds),
        REPAIR_ITERATIONS, REPAIR_MIN_STEP)
    return grid.with_nodes(xy), int(res.moves)

"""The local repair of the worst node orthogonality (mbtopo.grid.repair), the last resort of
smooth_grid when holding nodes has not kept every node within the starting grid's worst."""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo.grid import algebraic_grid, assign_intervals, smooth_grid
from mbtopo.grid.multiblock import MultiBlockGrid
from mbtopo.grid.quality import corner_jacobians, first_layer_heights, node_orthogonality_deviation, quality
from mbtopo.grid.repair import node_stencils, repair_orthogonality
from mbtopo.grid.walllayer import enforce_wall_spacing

from test_grid_smooth_gallery import _movable


def _jittered(seed: int, n: int = 12, amp: float = 0.3) -> MultiBlockGrid:
    """One n x n block on the unit square, its interior nodes moved by up to ``amp`` cells
    (no cell folded)."""
    rng = np.random.default_rng(seed)
    x, y = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n), indexing="ij")
    b = np.stack([x, y], -1)
    b[1:-1, 1:-1] += rng.uniform(-amp, amp, (n - 2, n - 2, 2)) / (n - 1)
    assert corner_jacobians(b)[0].min() > 0
    return MultiBlockGrid([b], [np.arange(n * n).reshape(n, n)], [], [])


def _cell_minima(g: MultiBlockGrid) -> tuple[np.ndarray, np.ndarray]:
    j, s = corner_jacobians(g.blocks[0])
    return j.min(-1).ravel(), s.min(-1).ravel()


def test_stencils_give_the_node_orthogonality() -> None:
    g = _jittered(3)
    node, four = node_stencils(g)
    xy = g.nodes()
    from mbtopo.grid.repair import stencil_deviation

    d = np.zeros(g.n_nodes)
    np.maximum.at(d, node, stencil_deviation(xy[four[:, 0]] - xy[four[:, 1]], xy[four[:, 2]] - xy[four[:, 3]]))
    np.testing.assert_allclose(d, node_orthogonality_deviation(g), rtol=0, atol=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_repair_never_raises_the_worst_nor_lowers_a_cell_below_its_floor(seed: int) -> None:
    """Every interior node movable and every one an offender (limit 0): the largest deviation
    cannot grow, each cell's least corner cross product and sine stay at or above the lesser of
    their starting values and the floors, boundary nodes stay exactly, and the result is the
    same on a second run."""
    g = _jittered(seed)
    n = g.n_nodes
    mov = np.zeros(n, dtype=bool)
    mov[g.node_ids[0][1:-1, 1:-1].ravel()] = True
    j0, s0 = _cell_minima(g)
    fj, fs = float(np.quantile(j0, 0.5)), 0.9
    d0 = node_orthogonality_deviation(g)
    kw = {"floor_jacobian": fj, "floor_sine": fs}
    g1, moves = repair_orthogonality(g, mov, np.full(n, -1), 0.0, 90.0, **kw)
    g2, _ = repair_orthogonality(g, mov, np.full(n, -1), 0.0, 90.0, **kw)
    d1 = node_orthogonality_deviation(g1)
    j1, s1 = _cell_minima(g1)
    assert moves > 0
    assert d1.max() < d0.max()
    assert (j1 >= np.minimum(j0, fj)).all() and (s1 >= np.minimum(s0, fs)).all()
    assert np.array_equal(g1.nodes()[~mov], g.nodes()[~mov])
    assert np.array_equal(g1.nodes(), g2.nodes())


def test_a_pivoted_node_only_turns_about_its_pivot() -> None:
    """A first-layer-like node (pivot: the boundary node below it) keeps its distance from the
    pivot exactly while it turns toward orthogonal."""
    x, y = np.meshgrid(np.linspace(0, 2, 3), np.linspace(0, 2, 3), indexing="ij")
    b = np.stack([x, y], -1)
    b[1, 1] = [1.5, 0.9]  # leaning: 0.5 sideways above the node (1, 0) below it
    g = MultiBlockGrid([b], [np.arange(9).reshape(3, 3)], [], [])
    mov = np.zeros(9, dtype=bool)
    mov[4] = True
    pivot = np.full(9, -1)
    pivot[4] = 3  # the node at (1, 0)
    r0 = float(np.hypot(*(b[1, 1] - b[1, 0])))
    d0 = node_orthogonality_deviation(g)
    g1, moves = repair_orthogonality(g, mov, pivot, 0.0, 90.0, floor_jacobian=0.0, floor_sine=0.0)
    d1 = node_orthogonality_deviation(g1)
    p = g1.blocks[0][1, 1]
    assert moves == 1
    assert float(np.hypot(*(p - b[1, 0]))) == pytest.approx(r0, rel=1e-14)
    assert d1.max() < d0.max()
    assert abs(p[0] - 1.0) < 0.01  # upright over its pivot: the symmetric position


def test_gallery_30p30n_random_8000_cells_is_repaired() -> None:
    """The gallery's 30P-30N start after the quick random search (2000 trials per curve, seed
    0), 8000 cells at a 1e-5 wall spacing: its TFI grid folds (a two-cell block), smoothing
    alone left nodes next to the fold 89.6 deg off orthogonal against the TFI grid's worst free
    node, 88.88, and the holding cannot reach them. With the repair no node ends worse than the
    TFI grid's worst, the worst over the free nodes falls, the Jacobian minima do not, and the
    first-cell heights stay within 5 % of the spacing."""
    from mbtopo.gallery.shapes import high_lift_30p30n
    from mbtopo.grid.smooth import _smooth_grid
    from mbtopo.process import Weights, optimise

    topo = optimise(high_lift_30p30n(p=30), Weights(), "random", seed=0, trials_per_curve=2000).topology
    n = assign_intervals(topo, max_cells=8000, wall_spacing=1e-5)
    g0 = enforce_wall_spacing(algebraic_grid(topo, n, 1e-5), 1e-5)
    free = _movable(g0)
    d0 = node_orthogonality_deviation(g0)
    plain = node_orthogonality_deviation(_smooth_grid(g0, "line", np.zeros(g0.n_nodes, dtype=bool), {})[0])
    assert plain[free].max() > d0[free].max()  # what the repair is for
    g1, rep = smooth_grid(g0)
    d1 = node_orthogonality_deviation(g1)
    assert rep.repaired > 0
    assert d1[free].max() < d0[free].max() and d1.max() <= d0.max()
    q0, q1 = quality(g0), quality(g1)
    assert q1["min_jacobian"] >= q0["min_jacobian"] and q1["min_scaled_jacobian"] >= q0["min_scaled_jacobian"]
    assert q1["min_jacobian"] > 0
    h = first_layer_heights(g1) / 1e-5
    assert h.min() >= 0.95 and h.max() <= 1.05


def test_bad_repair_arguments_are_named() -> None:
    from mbtopo.errors import GridError

    g = _jittered(0)
    n = g.n_nodes
    with pytest.raises(GridError, match="movable and pivot need one value per node"):
        repair_orthogonality(g, np.ones(n - 1, bool), np.full(n, -1), 0.0, 90.0, floor_jacobian=0.0, floor_sine=0.0)
    with pytest.raises(GridError, match="pivot ids must be -1 or lie in 0"):
        repair_orthogonality(g, np.ones(n, bool), np.full(n, n), 0.0, 90.0, floor_jacobian=0.0, floor_sine=0.0)

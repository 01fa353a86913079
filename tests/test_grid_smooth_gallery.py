"""Issue 6 on the gallery's hand-made topologies: elliptic smoothing never lowers the minimum
corner Jacobian, keeps the wall spacing within 5 %, improves the worst orthogonality over the
nodes it moves, and where the overall worst does not improve, it sits at a node it cannot move.
Measured figures: docs/grid.md, "Smoothing and the worst orthogonality"."""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo import _core
from mbtopo.gallery import shapes
from mbtopo.grid import algebraic_grid, assign_intervals, smooth_grid
from mbtopo.grid.multiblock import MultiBlockGrid
from mbtopo.grid.quality import corner_jacobians, first_layer_heights, node_orthogonality, quality
from mbtopo.grid.walllayer import enforce_wall_spacing
from mbtopo.topology.examples import c3_naca0012, o8_naca0012, two_block_shape

WALL = 1e-5

CASES = {
    "o8_naca0012": lambda: o8_naca0012(p=20),
    "c3_naca0012": lambda: c3_naca0012(p=20),
    "c3_naca0012_lean17": lambda: c3_naca0012(p=20, lean_deg=17.0),
    "two_block_shape": lambda: two_block_shape(p=10),
    "nozzle_plume": shapes.nozzle_plume,
    "cavity": shapes.cavity,
    "marine_hull": shapes.marine_hull,
    "williams_A": lambda: shapes.williams("A"),
    "williams_B": lambda: shapes.williams("B"),
}


def _tfi(name: str, cells: int = 8000) -> MultiBlockGrid:
    """The grid before smoothing (without generate's validity check: the Williams TFI folds)."""
    t = CASES[name]()
    n = assign_intervals(t, max_cells=cells, wall_spacing=WALL)
    return enforce_wall_spacing(algebraic_grid(t, n, WALL), WALL)


def _movable(g: MultiBlockGrid) -> np.ndarray:
    """Per node: does the smoother move it (not on a patch, four cells closing round it)."""
    fixed = np.zeros(g.n_nodes, dtype=bool)
    fixed[g.boundary_nodes()] = True
    st = _core.build_stencil(np.ascontiguousarray(g.cells(), dtype=np.int64), g.n_nodes, fixed.astype(np.uint8))
    out = np.zeros(g.n_nodes, dtype=bool)
    out[np.asarray(st.free_nodes)] = True
    return out


def _worst(g: MultiBlockGrid, mask: np.ndarray | None = None) -> tuple[float, int]:
    """Largest |angle - 90| (degrees) over the nodes in ``mask`` (all nodes if None), and its node."""
    best, node = -1.0, -1
    for x, ids in zip(g.blocks, g.node_ids):
        d = np.abs(node_orthogonality(x) - 90.0)
        if mask is not None:
            d = np.where(mask[ids], d, -1.0)
        k = np.unravel_index(int(np.argmax(d)), d.shape)
        if d[k] > best:
            best, node = float(d[k]), int(ids[k])
    return best, node


@pytest.fixture(scope="module")
def grids():  # type: ignore[no-untyped-def]
    cache: dict[str, tuple[MultiBlockGrid, MultiBlockGrid]] = {}

    def get(name: str) -> tuple[MultiBlockGrid, MultiBlockGrid]:
        if name not in cache:
            g0 = _tfi(name)
            cache[name] = (g0, smooth_grid(g0)[0])
        return cache[name]
    return get


@pytest.mark.parametrize("name", sorted(CASES))
def test_minimum_jacobians_never_decrease_and_wall_spacing_kept(grids, name: str) -> None:  # type: ignore[no-untyped-def]
    g0, g1 = grids(name)
    q0, q1 = quality(g0), quality(g1)
    assert q1["min_jacobian"] >= q0["min_jacobian"]
    assert q1["min_scaled_jacobian"] >= q0["min_scaled_jacobian"]
    h = first_layer_heights(g1)
    assert np.all(np.abs(h / WALL - 1.0) < 0.05), float(np.abs(h / WALL - 1.0).max())


# The cases with wall patches (the others have only a far-field loop).
WALLED = ["c3_naca0012", "c3_naca0012_lean17", "o8_naca0012", "williams_A", "williams_B"]


def _next_to_vertices_within_5_percent(g0: MultiBlockGrid, g1: MultiBlockGrid) -> None:
    """The first-cell heights at the wall nodes next to block vertices, before and after
    smoothing, are within 5 % of the wall spacing (measured: within 1.5e-5 relative)."""
    for g in (g0, g1):
        h = first_layer_heights(g, next_to_vertices=True)
        assert len(h) > 0
        assert np.all(np.abs(h / WALL - 1.0) < 0.05), float(np.abs(h / WALL - 1.0).max())


@pytest.mark.parametrize("name", WALLED)
def test_wall_spacing_kept_next_to_block_vertices(grids, name: str) -> None:  # type: ignore[no-untyped-def]
    _next_to_vertices_within_5_percent(*grids(name))


@pytest.mark.slow  # 9-20 s; the 8000-cell test above is the fast sample
def test_wall_spacing_kept_next_to_block_vertices_at_20000_cells() -> None:
    for name in WALLED:
        g0 = _tfi(name, 20_000)
        _next_to_vertices_within_5_percent(g0, smooth_grid(g0)[0])


# Williams B (straight-sided start): its slot-inlet block (block 6: corners 14.3, 20.0, 196.8 and
# 89.8 deg, the reflex one at F_l; its wall sides get 3 cells, 1e-5 / 0.21 / 2e-5 on the flap)
# folds in TFI, and smoothing used to collapse a cell next to its 20 deg corner on the flap:
# worst orthogonality 89.991 -> 89.994 deg over the moved nodes and over all. The valid-grid
# guard now keeps each corner at a quarter of the least corner sine its cell had when the guard
# took over (cell floors, cpp/src/elliptic.cpp): 89.991 -> 88.88 (measured at 8000 cells).


@pytest.mark.parametrize("name", sorted(CASES))
def test_worst_orthogonality_improves_over_the_nodes_smoothing_moves(grids, name: str) -> None:  # type: ignore[no-untyped-def]
    g0, g1 = grids(name)
    m = _movable(g0)
    assert _worst(g1, m)[0] < _worst(g0, m)[0]


@pytest.mark.parametrize("name", sorted(CASES))
def test_where_the_overall_worst_does_not_improve_smoothing_cannot_move_it(grids, name: str) -> None:  # type: ignore[no-untyped-def]
    g0, g1 = grids(name)
    (w0, _), (w1, node) = _worst(g0), _worst(g1)
    if w1 >= w0:
        assert not _movable(g0)[node], (w0, w1, node)


# marine_hull: the overall worst grew, 80.03 -> 81.05 deg, at the valence-3 free vertex
# (-1.6, -1.76) while the smoother kept it fixed and moved the nodes next to it; now that
# irregular vertices move too (mbtopo.grid.smooth._IrregularRing) it goes 80.03 -> 75.58
# (measured at 8000 cells; docs/grid.md).


@pytest.mark.parametrize("name", sorted(CASES))
def test_overall_worst_orthogonality_does_not_grow(grids, name: str) -> None:  # type: ignore[no-untyped-def]
    g0, g1 = grids(name)
    assert _worst(g1)[0] <= _worst(g0)[0]


@pytest.mark.parametrize("name", ["williams_A", "williams_B"])
def test_untangling_never_inverts_a_valid_corner(grids, name: str) -> None:  # type: ignore[no-untyped-def]
    """The Williams TFI grids fold; smoothing untangles them, and every cell corner that was
    positive before smoothing is still positive after it (the tangled-grid guard checks corner
    by corner, then the valid-grid guard takes over)."""
    g0, g1 = grids(name)
    before = np.concatenate([corner_jacobians(x)[0].ravel() for x in g0.blocks])
    after = np.concatenate([corner_jacobians(x)[0].ravel() for x in g1.blocks])
    assert before.min() < 0  # the TFI grid is tangled
    assert after.min() > 0
    assert np.all(after[before > 0] > 0)


def test_irregular_vertices_move_and_stay_fixed_without_relaxation(grids) -> None:  # type: ignore[no-untyped-def]
    """marine_hull's two free valence-3 vertices: smoothing moves them (and the least corner
    sine does not drop); with ``relax_irregular=False`` they keep their TFI position exactly."""
    g0, g1 = grids("marine_hull")
    fixed = np.zeros(g0.n_nodes, dtype=bool)
    fixed[g0.boundary_nodes()] = True
    st = _core.build_stencil(np.ascontiguousarray(g0.cells(), dtype=np.int64), g0.n_nodes, fixed.astype(np.uint8))
    irr = np.asarray(st.irregular)
    assert len(irr) == 2
    assert np.all(np.hypot(*(g1.nodes()[irr] - g0.nodes()[irr]).T) > 0)
    assert quality(g1)["min_scaled_jacobian"] >= quality(g0)["min_scaled_jacobian"]
    g2 = smooth_grid(g0, relax_irregular=False)[0]
    assert np.array_equal(g2.nodes()[irr], g0.nodes()[irr])


@pytest.mark.slow  # the annealing takes a few seconds; williams_A_anneal in test_grid_jacobian is the fast sample
def test_untangling_fallback_keeps_the_first_layer_and_positive_corners() -> None:
    """The annealed Williams A of the quick gallery (1500 trials per curve) folds where whole
    wall lines are anchored; smooth_grid then untangles again from the TFI grid with only the
    first layer anchored: the result is valid, no corner positive before smoothing is negative
    after, and the first-cell heights are those of the TFI grid (to 1e-9 relative). (Measured,
    8000 cells: TFI -1.1e-2, first attempt -4.5e-4, result 2.9e-14. The input was the annealed
    Williams A at 300 trials per curve until the optimisers refused kinks and reflex corners,
    then the annealed B at 1500 until they refused u-turns; the first attempt is valid on both
    now.)"""
    from mbtopo.process import Weights, optimise

    t = optimise(shapes.williams("A"), Weights(), "anneal", seed=0, trials_per_curve=1500).topology
    n = assign_intervals(t, max_cells=8000, wall_spacing=WALL)
    g0 = enforce_wall_spacing(algebraic_grid(t, n, WALL), WALL)
    g1, rep = smooth_grid(g0)
    before = np.concatenate([corner_jacobians(x)[0].ravel() for x in g0.blocks])
    after = np.concatenate([corner_jacobians(x)[0].ravel() for x in g1.blocks])
    assert before.min() < 0 < after.min()
    assert np.all(after[before > 0] > 0)
    np.testing.assert_allclose(first_layer_heights(g1), first_layer_heights(g0), rtol=1e-9)
    # the first attempt alone (whole wall lines anchored from the TFI grid) stays folded
    from mbtopo.grid.smooth import smooth_nodes, wall_layer_anchors

    fixed = np.zeros(g0.n_nodes, dtype=bool)
    fixed[g0.boundary_nodes()] = True
    anchor = wall_layer_anchors(g0)
    anchor[fixed] = -1
    xy, _ = smooth_nodes(g0.nodes(), g0.cells(), fixed, anchor=anchor, sweeps=500, omega=1.5)
    assert min(float(corner_jacobians(x)[0].min()) for x in g0.with_nodes(xy).blocks) < 0
    assert rep.sweeps == 500

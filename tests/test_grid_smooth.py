"""Elliptic smoothing: improves orthogonality, keeps minima of the Jacobians and the wall spacing."""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo import _core
from mbtopo.constants import CONTROL_CLIP
from mbtopo.errors import GridError
from mbtopo.grid import generate, smooth_grid, smooth_nodes
from mbtopo.grid.quality import first_layer_heights, node_orthogonality, quality
from mbtopo.topology.examples import c3_naca0012, o8_naca0012, two_block_shape


def _block_mesh(ni: int, nj: int, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    ids = np.arange(ni * nj).reshape(ni, nj)
    cells = np.stack([ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:]], -1).reshape(-1, 4)
    fixed = np.ones(ni * nj, bool)
    fixed[ids[1:-1, 1:-1].ravel()] = False
    return xy.reshape(-1, 2), cells, fixed


def _free_orthogonality(g) -> float:  # type: ignore[no-untyped-def]
    """Worst |angle - 90| over nodes off the boundary patches (the nodes smoothing may move)."""
    bnd = set(g.boundary_nodes().tolist())
    worst = 0.0
    for b, n in zip(g.blocks, g.node_ids):
        d = np.abs(node_orthogonality(b) - 90.0)
        mask = ~np.isin(n, list(bnd))
        worst = max(worst, float(d[mask].max()))
    return worst


@pytest.mark.parametrize("topo", [lambda: o8_naca0012(p=20), lambda: c3_naca0012(p=20),
                                  lambda: c3_naca0012(p=20, lean_deg=17.0),
                                  lambda: two_block_shape(p=10)], ids=["o8", "c3", "c3_lean", "two"])
def test_smoothing_improves_orthogonality_keeps_jacobian_minima(topo) -> None:  # type: ignore[no-untyped-def]
    g0 = generate(topo(), wall_spacing=1e-5, max_cells=8000, smooth=False)
    g1, rep = smooth_grid(g0)
    q0, q1 = quality(g0), quality(g1)
    # minimum corner Jacobian (cross product of the two edges at a cell corner) and minimum
    # scaled Jacobian (corner sine) never decrease
    assert q1["min_jacobian"] >= q0["min_jacobian"] > 0
    assert q1["min_scaled_jacobian"] >= q0["min_scaled_jacobian"]
    assert q1["max_orthogonality_deg"] <= q0["max_orthogonality_deg"]
    assert _free_orthogonality(g1) < _free_orthogonality(g0)
    assert q1["mean_non_orthogonality_deg"] < q0["mean_non_orthogonality_deg"]
    h0, h1 = first_layer_heights(g0), first_layer_heights(g1)
    assert np.all(np.abs(h1 / 1e-5 - 1) < 0.05) and h1.size == h0.size
    assert rep.n_free > 0 and rep.n_irregular == 0


def test_disturbed_uniform_block_returns_to_uniform() -> None:
    x, y = np.meshgrid(np.linspace(0, 1, 11), np.linspace(0, 2, 11), indexing="ij")
    exact = np.stack([x, y], -1)
    rng = np.random.default_rng(1)
    xy, cells, fixed = _block_mesh(11, 11, exact.copy())
    xy = xy.copy()
    xy[~fixed] += rng.uniform(-0.02, 0.02, (int((~fixed).sum()), 2))
    out, rep = smooth_nodes(xy, cells, fixed, control=False, sweeps=2000, tol=1e-12)
    assert rep.converged
    np.testing.assert_allclose(out, exact.reshape(-1, 2), atol=1e-9)


def test_stretched_product_grid_is_a_fixed_point_with_control_functions() -> None:
    sx = np.linspace(0, 1, 15) ** 2
    sy = np.cumsum(1.2 ** np.arange(12)); sy = np.concatenate([[0], sy]) / sy[-1]
    x, y = np.meshgrid(sx, sy, indexing="ij")
    xy, cells, fixed = _block_mesh(15, 13, np.stack([x, y], -1))
    out, rep = smooth_nodes(xy, cells, fixed, control=True, sweeps=50)
    np.testing.assert_allclose(out, xy, atol=1e-13)
    out_w, _ = smooth_nodes(xy, cells, fixed, control=False, sweeps=50, guard=False)
    assert np.abs(out_w - xy).max() > 1e-3  # Winslow alone would destroy the clustering
    # with the guard on, an orthogonal grid (every corner sine 1) cannot move at all
    out_g, rep_g = smooth_nodes(xy, cells, fixed, control=False, sweeps=5)
    assert np.array_equal(out_g, xy) and rep_g.rejected > 0


def test_guard_never_inverts_a_tangle_free_grid() -> None:
    # a skewed, clustered grid where three unguarded Winslow sweeps with omega 1.9 invert cells
    x, y = np.meshgrid(np.linspace(0, 1, 9), np.linspace(0, 1, 9), indexing="ij")
    xy = np.stack([x + 0.2 * np.sin(np.pi * y) * x * (1 - x) * 4, y ** 3], -1)
    xy, cells, fixed = _block_mesh(9, 9, xy)
    free = ~fixed
    unguarded, _ = smooth_nodes(xy, cells, fixed, control=False, sweeps=3, omega=1.9, guard=False)
    p = unguarded[cells]
    e1 = np.roll(p, -1, 1) - p
    e0 = np.roll(p, 1, 1) - p
    assert (e1[..., 0] * e0[..., 1] - e1[..., 1] * e0[..., 0]).min() < 0  # would invert
    assert free.any()
    out, rep = smooth_nodes(xy, cells, fixed, control=False, sweeps=30, omega=1.9)
    p = out[cells]
    e1 = np.roll(p, -1, 1) - p
    e0 = np.roll(p, 1, 1) - p
    assert (e1[..., 0] * e0[..., 1] - e1[..., 1] * e0[..., 0]).min() >= rep.floor_jacobian > 0


def test_numpy_reference_jacobi_matches_core() -> None:
    # the C++ Jacobi sweep of the same equations agrees with a direct evaluation in numpy
    rng = np.random.default_rng(3)
    x, y = np.meshgrid(np.linspace(0, 1, 7), np.linspace(0, 1, 6), indexing="ij")
    xy, cells, fixed = _block_mesh(7, 6, np.stack([x, y ** 1.5], -1))
    xy = xy + 0.01 * rng.standard_normal(xy.shape) * (~fixed)[:, None]
    st = _core.build_stencil(cells, len(xy), fixed.astype(np.uint8))
    phi, psi = _core.control_functions(xy, st, CONTROL_CLIP)
    out, _ = _core.jacobi_sweep(xy, st, phi, psi, 1.0)
    from mbtopo.grid._reference import numpy_jacobi_sweep
    ref = numpy_jacobi_sweep(xy, st.free_nodes, st.nbr, phi, psi, 1.0)
    np.testing.assert_allclose(out, ref, atol=1e-14)


def test_bad_input_is_named() -> None:
    xy, cells, fixed = _block_mesh(3, 3, np.zeros((3, 3, 2)))
    with pytest.raises(GridError, match="omega must lie in"):
        smooth_nodes(xy, cells, fixed, omega=2.5)
    with pytest.raises(GridError, match="cell node ids must lie in 0..8"):
        smooth_nodes(xy, cells + 5, fixed)
    with pytest.raises(GridError, match="non-finite"):
        smooth_nodes(np.full_like(xy, np.nan), cells, fixed)


def test_guard_keeps_a_quarter_of_every_cells_least_corner_sine() -> None:
    """The cell floors of the valid-grid guard: on a valid start, no cell's least corner sine
    ends below a quarter of its starting value (or the grid's least one, if that is larger).
    Case: a 21 x 21 unit square, jittered, one node pushed 0.47 h toward its NE neighbour (least
    corner sine 0.046), smoothed hard (phi = 1.9, psi = -1.9, 300 sweeps, omega 1.5). Without the
    cell floors 388 of the 400 cells went below a quarter of their starting value (one to 0.18 of
    it) while the grid's least sine rose."""
    from mbtopo.grid.quality import corner_jacobians

    n = 21
    x, y = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n), indexing="ij")
    xy = np.stack([x, y], -1)
    xy[1:-1, 1:-1] += 0.02 / (n - 1) * np.random.default_rng(3).standard_normal((n - 2, n - 2, 2))
    xy[n // 2, n // 2] += [0.47 / (n - 1), 0.47 / (n - 1)]
    flat, cells, fixed = _block_mesh(n, n, xy)
    st = _core.build_stencil(cells, n * n, fixed.astype(np.uint8))
    m = len(st.free_nodes)
    out, _ = _core.smooth(flat.copy(), st, np.full(m, 1.9), np.full(m, -1.9), None, 300, 1.5, 0.0, True)
    s0 = corner_jacobians(xy)[1].reshape(-1, 4).min(axis=1)
    s1 = corner_jacobians(out.reshape(n, n, 2))[1].reshape(-1, 4).min(axis=1)
    assert s0.min() > 0
    assert np.abs(out - flat).max() > 0.1 / (n - 1)  # it does smooth
    floor = np.maximum(0.25 * s0, s0.min())
    assert np.all(s1 >= floor * (1 - 1e-9)), float((s1 / floor).min())


def test_holding_keeps_every_node_within_the_starting_worst_orthogonality() -> None:
    """The automatic nozzle at 8000 cells: smoothing alone turned a wall line until its first
    segment lay nearly along the wall (a free node 15 -> 84.3 deg off orthogonal, the starting
    grid's worst over free nodes 82.2) and left a corner of a valence-3 block vertex at 84.5
    against the start's overall worst 82.7. smooth_grid holds the free nodes near such nodes
    at their starting positions and smooths again: afterwards no node is worse than the
    start's worst, the worst over the free nodes has fallen, the Jacobian minima have not, and
    the first-cell heights are kept."""
    from autotopo_cases import nozzle
    from test_grid_smooth_gallery import _movable

    from mbtopo.grid.quality import node_orthogonality_deviation
    from mbtopo.grid.smooth import _smooth_grid
    from mbtopo.topology import generate as auto

    g0 = generate(auto(nozzle()), wall_spacing=1e-5, max_cells=8000, smooth=False)
    free = _movable(g0)
    d0 = node_orthogonality_deviation(g0)
    plain = node_orthogonality_deviation(_smooth_grid(g0, "line", np.zeros(g0.n_nodes, dtype=bool), {})[0])
    assert plain[free].max() > d0[free].max() and plain.max() > d0.max()  # what the holding is for
    g1, rep = smooth_grid(g0)
    d1 = node_orthogonality_deviation(g1)
    assert rep.held > 0
    assert d1[free].max() < d0[free].max() and d1.max() <= d0.max()
    q0, q1 = quality(g0), quality(g1)
    assert q1["min_jacobian"] >= q0["min_jacobian"] and q1["min_scaled_jacobian"] >= q0["min_scaled_jacobian"]
    np.testing.assert_allclose(first_layer_heights(g1), first_layer_heights(g0), rtol=1e-9)


def _irregular_ring_case(seed: int, jitter: float):  # type: ignore[no-untyped-def]
    """The unsmoothed grid of an automatic NACA 0012 topology (3- and 5-valent block vertices),
    its free nodes jittered, and the ring of its irregular nodes (as smooth_nodes builds it)."""
    from mbtopo.geometry import Domain, naca
    from mbtopo.grid.smooth import _IrregularRing
    from mbtopo.topology import generate as topology

    topo = topology(Domain.with_farfield([naca("0012", n=60)], "box:5"), p=5)
    g = generate(topo, wall_spacing=1e-2, max_cells=6000, smooth=False)
    xy, cells = g.nodes().copy(), np.ascontiguousarray(g.cells(), dtype=np.int64)
    fixed = np.zeros(g.n_nodes, bool)
    fixed[g.boundary_nodes()] = True
    st = _core.build_stencil(cells, g.n_nodes, fixed.astype(np.uint8))
    irregular = np.asarray(st.irregular, dtype=np.int64)
    edge = np.hypot(*(xy[cells[:, 1]] - xy[cells[:, 0]]).T).min()
    rng = np.random.default_rng(seed)
    xy[~fixed] += rng.uniform(-jitter, jitter, (int((~fixed).sum()), 2)) * edge
    return xy, _IrregularRing(cells, irregular), irregular


@pytest.mark.parametrize("floor", [1e-12, 0.0, -1.0])
def test_irregular_relaxation_in_cpp_moves_as_the_numpy_reference(floor: float) -> None:
    """_IrregularRing.relax (C++) against relax_numpy, bit for bit, over rounds of moves, on a
    grid and on a tangled one (floor <= 0: the fold rules)."""
    for jitter in (0.2, 3.0):  # 3 edge lengths: folded cells round the vertices
        xy, ring, irregular = _irregular_ring_case(7, jitter)
        assert len(irregular) >= 8
        a, b = xy.copy(), xy.copy()
        moved = 0
        for _ in range(5):
            m1, m2 = ring.relax(a, floor), ring.relax_numpy(b, floor)
            assert m1 == m2 and np.array_equal(a, b)
            moved += m1
        assert moved > 0


def test_irregular_relaxation_never_lowers_the_least_corner_sine_of_a_ring() -> None:
    xy, ring, _ = _irregular_ring_case(3, 0.2)
    before = [ring._corners(xy[ring.cells[r]])[1].min() for r in ring.rings]
    out = xy.copy()
    assert ring.relax(out, 1e-12) > 0
    after = [ring._corners(out[ring.cells[r]])[1].min() for r in ring.rings]
    # each move raises the least sine of its own ring's cells and changes no other cell, so the
    # least sine over all the rings' cells cannot fall
    assert min(after) >= min(before)


def test_irregular_relaxation_rejects_bad_rings() -> None:
    from mbtopo.errors import InternalError

    xy = np.zeros((4, 2))
    cells = np.array([[0, 1, 2, 3]], dtype=np.int64)
    with pytest.raises(InternalError, match="relax_irregular: ring cell out of range"):
        _core.relax_irregular(xy, cells, np.array([0]), np.array([0, 1]), np.array([5]), 0.1)
    with pytest.raises(InternalError, match="ring_ptr must run from 0 to len"):
        _core.relax_irregular(xy, cells, np.array([0]), np.array([0, 2]), np.array([0]), 0.1)

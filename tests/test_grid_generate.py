"""Grids of the hand-made topologies: positive Jacobians, matched interfaces, wall spacing, I/O."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mbtopo.errors import ExportError, GridError
from mbtopo.grid import MultiBlockGrid, generate, quality
from mbtopo.grid.multiblock import side_slice
from mbtopo.grid.quality import corner_jacobians, first_layer_heights
from mbtopo.topology.examples import c3_naca0012, o8_naca0012, two_block_shape

WALL = 1e-5
EXAMPLES = {"two_block": lambda: two_block_shape(p=10), "o8": lambda: o8_naca0012(p=20),
            "c3": lambda: c3_naca0012(p=20), "c3_lean": lambda: c3_naca0012(p=20, lean_deg=17.0)}


@pytest.fixture(scope="module", params=list(EXAMPLES))
def grids(request: pytest.FixtureRequest) -> tuple[str, MultiBlockGrid, MultiBlockGrid]:
    t = EXAMPLES[request.param]()
    g0 = generate(t, wall_spacing=WALL, max_cells=8000, smooth=False)
    g1 = generate(t, wall_spacing=WALL, max_cells=8000, smooth=True)
    return request.param, g0, g1


def test_no_inverted_or_degenerate_cell(grids: tuple[str, MultiBlockGrid, MultiBlockGrid]) -> None:
    _, g0, g1 = grids
    for g in (g0, g1):
        for b in g.blocks:
            jac, _ = corner_jacobians(b)
            assert jac.min() > 0.0


def test_interfaces_coincide(grids: tuple[str, MultiBlockGrid, MultiBlockGrid]) -> None:
    _, g0, g1 = grids
    for g in (g0, g1):
        diag = float(np.ptp(g.nodes(), axis=0).max())
        assert g.interface_mismatch() <= 1e-12 * diag
        # every global node id has one coordinate in every block that holds it
        xy = g.nodes()
        for b, n in zip(g.blocks, g.node_ids):
            assert np.abs(b - xy[n]).max() <= 1e-12 * diag


def test_wall_spacing_is_first_cell_height(grids: tuple[str, MultiBlockGrid, MultiBlockGrid]) -> None:
    name, g0, g1 = grids
    if name == "two_block":
        assert first_layer_heights(g0).size == 0  # all walls of that case are one outer loop
        return
    for g in (g0, g1):
        h = first_layer_heights(g)
        assert h.size > 0
        assert np.all(np.abs(h / WALL - 1) < 0.05)


def test_patches_name_the_loops(grids: tuple[str, MultiBlockGrid, MultiBlockGrid]) -> None:
    name, g0, _ = grids
    kinds = {(p.name, p.kind) for p in g0.patches}
    if name == "two_block":
        assert kinds == {("walls", "farfield")}
    else:
        assert kinds == {("naca0012", "wall"), ("farfield", "farfield")}


def test_save_load_is_lossless(tmp_path: Path, grids: tuple[str, MultiBlockGrid, MultiBlockGrid]) -> None:
    _, _, g = grids
    h = MultiBlockGrid.load(g.save(tmp_path / "g.npz"))
    assert h.n_blocks == g.n_blocks and h.interfaces == g.interfaces and h.patches == g.patches
    for a, b, na, nb in zip(g.blocks, h.blocks, g.node_ids, h.node_ids):
        assert np.array_equal(a, b) and np.array_equal(na, nb)
    assert not list(tmp_path.glob(".*.tmp"))  # written atomically, no temporary left


def test_side_order_is_counter_clockwise() -> None:
    g = generate(two_block_shape(p=5, amp=0.0), wall_spacing=None, spacing=0.25, smooth=False)
    f = g.interfaces[0]
    a = side_slice(g.blocks[f.block_a], f.side_a)
    b = side_slice(g.blocks[f.block_b], f.side_b)
    assert f.reversed and np.array_equal(a, b[::-1])
    assert quality(g)["min_jacobian"] == pytest.approx(0.0625)


def test_load_errors(tmp_path: Path) -> None:
    with pytest.raises(ExportError, match="no such grid file"):
        MultiBlockGrid.load(tmp_path / "missing.npz")
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(ExportError, match="not an mbtopo grid file"):
        MultiBlockGrid.load(tmp_path / "other.npz")
    good = generate(two_block_shape(p=5), None, max_cells=50).save(tmp_path / "g.npz").read_bytes()
    (tmp_path / "cut.npz").write_bytes(good[: len(good) // 2])
    with pytest.raises(ExportError, match="cut.npz: cannot read grid file"):
        MultiBlockGrid.load(tmp_path / "cut.npz")


def test_bad_wall_spacing_named() -> None:
    with pytest.raises(GridError, match="wall_spacing must be a positive length"):
        generate(o8_naca0012(p=5), wall_spacing=-1.0, max_cells=500)


@pytest.mark.parametrize("topo", [lambda: o8_naca0012(p=10), lambda: c3_naca0012(p=10)], ids=["o8", "c3"])
@pytest.mark.parametrize("wall,budget", [(1e-12, 200), (1e-9, 3000), (0.5, 200)])
def test_extreme_wall_spacings(topo, wall: float, budget: int) -> None:  # type: ignore[no-untyped-def]
    g = generate(topo(), wall_spacing=wall, max_cells=budget)
    assert quality(g)["min_jacobian"] > 0
    h = first_layer_heights(g)
    if wall < 1e-3:
        assert np.all(np.abs(h / wall - 1) < 0.05)
    else:  # coarser than a curve's uniform cell: reduced to it, never above the request
        assert np.all(h <= wall * (1 + 1e-9))


def test_counts_that_break_chord_classes_are_named() -> None:
    from mbtopo.grid import algebraic_grid, assign_intervals

    t = two_block_shape(p=5)
    n = assign_intervals(t, spacing=0.25)
    c0 = t.block_sides(0)[0][0]
    n[c0] += 1
    with pytest.raises(GridError, match="block 0: opposite sides have different cell counts"):
        algebraic_grid(t, n, None)
    with pytest.raises(GridError, match="need one cell count per curve"):
        algebraic_grid(t, n[:-1], None)


def _rigid(topo, angle_deg: float, offset: tuple[float, float], scale: float):  # type: ignore[no-untyped-def]
    """The same topology rotated, scaled and moved (curve points kept as interior points)."""
    from mbtopo.geometry.domain import Domain
    from mbtopo.topology import from_blocks

    a = np.radians(angle_deg)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])

    def f(p: np.ndarray) -> np.ndarray:
        return scale * np.asarray(p) @ rot.T + offset

    d = topo.domain
    dom = Domain(d.outer.transformed(scale=scale, angle_deg=angle_deg, offset=offset),
                 [e.transformed(scale=scale, angle_deg=angle_deg, offset=offset) for e in d.elements])
    inner = {topo.curve_ends(c): f(topo.points_of(c)) for c in range(topo.n_curves)
             if topo.curve_kind(c) == "interior"}
    return from_blocks(dom, f(topo.vertices), topo.blocks, topo.p, interior_points=inner), f


@pytest.mark.parametrize("topo", [lambda: c3_naca0012(p=10), lambda: two_block_shape(p=8)],
                         ids=["c3", "two_block"])
@pytest.mark.parametrize("smooth", [False, True])
def test_grid_moves_with_a_rigid_motion_and_scale(topo, smooth: bool) -> None:  # type: ignore[no-untyped-def]
    t = topo()
    t2, f = _rigid(t, 30.0, (3.0, -2.0), 2.0)
    kw = dict(wall_spacing=1e-5, max_cells=1500, smooth=smooth)
    g1 = generate(t, **kw)
    g2 = generate(t2, **{**kw, "wall_spacing": 2e-5})
    assert [b.shape for b in g1.blocks] == [b.shape for b in g2.blocks]
    # the conditioning bound of test_far_from_the_origin_tfi_grid_and_quality, at |x| <= 16;
    # without a wall (two_block) a few hundred ulp
    ulp = float(np.spacing(16.0))
    bound = 2 * ulp * 10.0 / 2e-5 if t.domain.elements else 200 * ulp
    for a, b in zip(g1.blocks, g2.blocks):
        np.testing.assert_allclose(f(a), b, rtol=0, atol=bound)


def test_far_from_the_origin_tfi_grid_and_quality() -> None:
    # Conditioning: the wall-layer map (walllayer.py) rescales each wall line by its measured
    # first interval, which at |x| ~ 3e3 is known only to ulp(3e3)/h0 relative; nodes along a
    # line of length L therefore agree to about ulp(3e3) * L / h0 (L = 10, h0 = 2e-5 here).
    # (Smoothed grids are not compared here: the guard's accept/reject decisions are
    # discontinuous, and rounding at 3e3 can flip one.)
    t = c3_naca0012(p=10)
    t2, f = _rigid(t, 30.0, (3e3, -2e3), 2.0)
    g1 = generate(t, wall_spacing=1e-5, max_cells=1500, smooth=False)
    g2 = generate(t2, wall_spacing=2e-5, max_cells=1500, smooth=False)
    bound = 2 * float(np.spacing(3e3)) * 10.0 / 2e-5
    for a, b in zip(g1.blocks, g2.blocks):
        np.testing.assert_allclose(f(a), b, rtol=0, atol=bound)
    q1, q2 = quality(g1), quality(g2)
    for k in ("max_orthogonality_deg", "max_non_orthogonality_deg", "mean_non_orthogonality_deg",
              "min_scaled_jacobian", "max_skewness", "max_expansion_ratio"):
        assert q2[k] == pytest.approx(q1[k], rel=1e-4), k


@pytest.mark.slow
@pytest.mark.parametrize("name", list(EXAMPLES))
def test_fine_grids_are_valid(name: str) -> None:
    g = generate(EXAMPLES[name](), wall_spacing=WALL, max_cells=200_000)
    q = quality(g)
    assert q["min_jacobian"] > 0 and g.n_cells <= 200_000
    assert g.interface_mismatch() <= 1e-12 * float(np.ptp(g.nodes(), axis=0).max())


@pytest.mark.parametrize("kw", [dict(spacing=1e-6), dict(max_cells=10**12)])
def test_huge_requests_are_refused_before_allocating(kw: dict) -> None:
    with pytest.raises(GridError, match="above the limit of 20000000"):
        generate(two_block_shape(p=5), wall_spacing=None, **kw)


def _folded_two_block():  # type: ignore[no-untyped-def]
    """Two blocks whose shared curve bulges through the right wall: TFI folds block 1."""
    from mbtopo.geometry.domain import Domain
    from mbtopo.geometry.loop import Loop
    from mbtopo.topology import from_blocks

    outer = Loop("walls", [[0, 0], [2, 0], [2, 1], [0, 1]], kind="outer")
    y = np.linspace(0, 1, 9)
    bulge = np.column_stack([1 + 1.6 * np.sin(np.pi * y), y])
    return from_blocks(Domain(outer), [[0, 0], [1, 0], [2, 0], [2, 1], [1, 1], [0, 1]],
                       [[0, 1, 4, 5], [1, 2, 3, 4]], 9, interior_points={(1, 4): bulge})


def test_folded_block_is_named_and_smoothing_untangles_it() -> None:
    t = _folded_two_block()
    with pytest.raises(GridError, match=r"block 1: \d+ of \d+ cells are inverted or degenerate"):
        generate(t, None, max_cells=200, smooth=False)
    # the shared curve's nodes are free, so smoothing pulls it back inside the walls
    assert quality(generate(t, None, max_cells=200))["min_jacobian"] > 0


def test_short_wall_normal_sides_named_only_below_the_growth_count() -> None:
    """The refusal's hint lists a block's wall-normal sides with fewer cells than growing from
    the wall spacing at GRID_MAX_GROWTH needs, and none once the counts carry it."""
    from mbtopo import constants
    from mbtopo.grid.generate import _short_wall_normal_sides
    from mbtopo.grid.intervals import curve_lengths, growth_count

    t = o8_naca0012(p=10)
    few = np.full(t.n_curves, 2, dtype=np.int64)
    short = [s for b in range(t.n_blocks) for s in _short_wall_normal_sides(t, few, b, 1e-5)]
    assert short and all(n == 2 for _, n, _ in short)
    L = curve_lengths(t)
    for c, _, need in short:
        assert need == growth_count(L[c], 1e-5, constants.GRID_MAX_GROWTH)
    many = np.full(t.n_curves, max(need for _, _, need in short), dtype=np.int64)
    assert not any(_short_wall_normal_sides(t, many, b, 1e-5) for b in range(t.n_blocks))
    assert _short_wall_normal_sides(t, few, 0, None) == []


def test_fold_message_names_a_reflex_block_corner() -> None:
    """A folded block with a corner above 180 deg says so. A 3 x 3 lattice with its vertex
    (1, 1) pulled to (1.7, 1.7): the middle block becomes a dart, its corner there
    360 - acos(-0.42 / 0.58) = 223.6 deg (the sides to (2, 1) and (1, 2)), its neighbours convex. The angle is C_v's (for a wall curve that
    wraps round a trailing edge the first segment can be 100 deg off the wall's tangent: the
    Williams A start's block 6 reads 196.8 deg at its flap vertex by first segments, 93.9 by C_v,
    and names no corner)."""
    from mbtopo.gallery import shapes
    from mbtopo.grid.generate import _reflex_corners
    from mbtopo.topology import from_blocks
    from mbtopo.topology.examples import block_grid

    g = block_grid(3, 3, p=6)
    xy = g.vertices.copy()
    v = int(np.flatnonzero((xy == [1.0, 1.0]).all(axis=1))[0])
    xy[v] = (1.7, 1.7)
    t = from_blocks(g.domain, xy, g.blocks, 6).validate()
    expect = 360.0 - np.degrees(np.arccos(-0.42 / 0.58))
    mid = int(np.flatnonzero([v in blk and (xy[blk] >= 1.0).all() for blk in t.blocks])[0])
    note = _reflex_corners(t, mid)
    assert f"corner above 180 deg ({expect:.1f} deg at vertex {v} [1.7, 1.7])" in note, note
    assert all(_reflex_corners(t, b) == "" for b in range(t.n_blocks) if b != mid)
    assert _reflex_corners(shapes.williams("A"), 6) == ""


def test_wall_layer_falls_back_to_vinokur_where_the_gentle_correction_folds() -> None:
    """A 22-cell line whose TFI first cell is 7 times too small for the wall spacing (what the
    annealed Williams A at 8000 cells had): the cubic correction folds it (c0 about 6), so the
    line gets a Vinokur distribution instead: first cell exactly the wall spacing, monotone, the
    ends and the far end's interval kept."""
    from mbtopo.grid.distribution import vinokur
    from mbtopo.grid.walllayer import _redistribute

    h = 1e-5
    t = vinokur(22, 1.4e-6 / 0.05, 0.1)
    line = np.column_stack([0.3 + 0.05 * t, 0.2 + 0.0 * t])  # 0.05 long, first cell 1.4e-6
    a = t[1]
    assert (h / 0.05 / a - 1.0) / (1.0 - a) ** 2 > 3.0  # the cubic map's c0: out of its range
    out = _redistribute(line, h, None)
    d = np.hypot(*np.diff(out, axis=0).T)
    assert np.all(d > 0) and abs(d[0] - h) <= 1e-9 * h
    assert np.array_equal(out[0], line[0]) and np.array_equal(out[-1], line[-1])
    assert np.allclose(out[:, 1], 0.2)
    assert d[-1] == pytest.approx(np.hypot(*(line[-1] - line[-2])), rel=1e-8)
    # both ends on walls: each end cell is the spacing
    out2 = _redistribute(line, h, h)
    d2 = np.hypot(*np.diff(out2, axis=0).T)
    assert np.all(d2 > 0) and abs(d2[0] - h) <= 1e-9 * h and abs(d2[-1] - h) <= 1e-9 * h


def test_wall_layer_first_node_is_at_the_spacing_where_the_line_turns_before_it() -> None:
    """A wall line whose first TFI segment (0.6) is shorter than the spacing (1.0) and which
    then turns 90 deg (a block 2-3 cells a side: the cleanup="blocks" 30P-30N at 8000 cells,
    first cell 0.947 of the spacing; Williams at 20 000, 0.943): by arclength the first node
    would be 0.72 from the wall node; it is put where the line is 1.0 from it, (0.6, 0.8),
    before the second node, and so at both ends of a line between two walls."""
    from mbtopo.grid.walllayer import _redistribute

    line = np.array([[0.0, 0.0], [0.6, 0.0], [0.6, 1.0], [0.6, 3.0], [0.6, 6.0]])
    out = _redistribute(line, 1.0, None)
    assert np.hypot(*(out[1] - out[0])) == pytest.approx(1.0, rel=1e-12)
    np.testing.assert_allclose(out[1], [0.6, 0.8], atol=1e-12)
    assert out[2, 0] == 0.6 and out[1, 1] < out[2, 1] < out[3, 1] < out[4, 1]
    u = np.array([[0.0, 0.0], [0.6, 0.0], [0.6, 1.0], [0.6, 3.0], [0.6, 5.0], [0.6, 6.0], [1.2, 6.0]])
    both = _redistribute(u, 1.0, 1.0)
    np.testing.assert_allclose(both[[1, -2]], [[0.6, 0.8], [0.6, 5.2]], atol=1e-12)
    assert np.all(np.diff(both[1:-1, 1]) > 0)


def test_interior_curve_nodes_keep_the_end_intervals_of_their_distribution() -> None:
    """Interval assignment measures an interior curve by its polyline; the grid's edge is the
    spline through it, longer where it bends. Given the polyline's length, spline_nodes keeps
    the first and last intervals at t[1] L and (1 - t[-2]) L (the wall spacing, on a wall
    line); without it they stretch with the spline (0.7 % on this quarter circle of 5 points,
    5.3 % on the annealed Williams A slot curve)."""
    from mbtopo.grid.distribution import cluster
    from mbtopo.grid.edges import spline_nodes

    th = np.linspace(0.0, np.pi / 2, 5)
    pts = np.column_stack([np.cos(th), np.sin(th)])
    length = float(np.hypot(*np.diff(pts, axis=0).T).sum())
    t = cluster(20, 1e-3, 2e-3)

    def ends(q: np.ndarray) -> np.ndarray:
        d = np.hypot(*np.diff(q, axis=0).T)
        return np.array([d[0] / (1e-3 * length), d[-1] / (2e-3 * length)])

    kept = ends(spline_nodes(pts, t, length=length))
    assert np.all(np.abs(kept - 1.0) < 1e-3), kept
    assert np.all(ends(spline_nodes(pts, t)) > 1.005)
    q = spline_nodes(pts, t, length=length)
    assert np.all(np.diff(np.unwrap(np.arctan2(q[:, 1], q[:, 0]))) > 0)  # still in order
    assert np.array_equal(q[0], pts[0]) and np.array_equal(q[-1], pts[-1])


def _l_shaped_body():  # type: ignore[no-untyped-def]
    """An L-shaped body in a box: its inner corner (0.5, 0.5) is a 90 deg corner of the flow
    domain, one block with two wall sides (automatic topology, p = 10)."""
    from mbtopo.geometry import Domain, Loop
    from mbtopo.topology import generate as autotopo

    corners = np.array([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)], dtype=float) * 0.5
    s = np.linspace(0.0, 1.0, 8, endpoint=False)[:, None]
    pts = np.vstack([a + (b - a) * s for a, b in zip(corners, np.roll(corners, -1, axis=0))])
    return autotopo(Domain.with_farfield([Loop("ell", pts, kind="element")], "box:4"), p=10)


def test_two_wall_block_corner_takes_the_wall_spacing_on_both_walls() -> None:
    """Rule 1c: the two wall curves that are adjacent sides of the block in the L's inner
    corner are each the other's wall-normal line, so both take the wall spacing there. Without
    the rule (measured) their first interval at the corner is 0.031, uniform, against 1e-4 (and
    at these settings the grid folds elsewhere, block 4 near (1.87, 1.90), with the cell counts
    the rule changes)."""
    from mbtopo.grid.spacing import two_wall_corner_ends

    t = _l_shaped_body()
    v = int(np.argmin(np.hypot(*(t.vertices - [0.5, 0.5]).T)))
    at_v = [c for c in range(t.n_curves) if v in t.curve_ends(c) and t.curve_kind(c) == "exterior"]
    assert len(at_v) == 2
    two = two_wall_corner_ends(t)
    assert all(two[c, t.curve_ends(c).index(v)] for c in at_v) and int(two.sum()) == 2
    g = generate(t, wall_spacing=1e-4, max_cells=4000)
    assert min(float(corner_jacobians(x)[0].min()) for x in g.blocks) > 0.0
    for c in at_v:  # each wall's first interval at the corner is the wall spacing
        assert _first_interval_at(t, g, c, v) == pytest.approx(1e-4, rel=1e-6)


def _first_interval_at(t, g, c: int, v: int) -> float:  # type: ignore[no-untyped-def]
    """Length of the first grid interval of wall curve ``c`` from its end vertex ``v``."""
    b = next(b for b, _ in t.curve_blocks(c))
    side = next(k for k, (cc, _) in enumerate(t.block_sides(b)) if cc == c)
    w = side_slice(g.blocks[b], side)
    end = w[[0, 1]] if np.allclose(w[0], t.vertices[v]) else w[[-1, -2]]
    assert np.allclose(end[0], t.vertices[v])
    return float(np.hypot(*(end[1] - end[0])))


def test_two_wall_corner_curves_keep_their_growth_minimum_on_a_short_budget() -> None:
    """At 1e-5 and 1000 cells the budget cannot afford the wall-normal lines' growth minima,
    which are dropped; the two wall curves at the L's inner corner keep theirs (the cells to
    grow from the wall spacing at ratio GRID_TWO_WALL_GROWTH), so rule 1c gives both the wall
    spacing at the corner. Dropped with the others (before), they had 8 cells each and a first
    cell at the corner of 0.088, 8837 times the spacing."""
    from mbtopo import constants
    from mbtopo.grid import assign_intervals
    from mbtopo.grid.intervals import curve_lengths, growth_count
    from mbtopo.grid.spacing import two_wall_corner_ends, wall_locked_ends

    t = _l_shaped_body()
    n = assign_intervals(t, max_cells=1000, wall_spacing=1e-5)
    L = curve_lengths(t)
    normal = [c for c, ends in enumerate(wall_locked_ends(t)) if t.curve_kind(c) == "interior" and ends.any()]
    assert any(n[c] < growth_count(L[c], 1e-5, constants.GRID_MAX_GROWTH) for c in normal)  # dropped
    two = two_wall_corner_ends(t)
    at_v = np.flatnonzero(two.any(axis=1))
    assert len(at_v) == 2
    assert all(n[c] >= growth_count(L[c], 1e-5, constants.GRID_TWO_WALL_GROWTH) for c in at_v)
    g = generate(t, wall_spacing=1e-5, max_cells=1000)
    for c in at_v:
        v = t.curve_ends(c)[int(np.flatnonzero(two[c])[0])]
        assert _first_interval_at(t, g, c, v) == pytest.approx(1e-5, rel=1e-6)


def test_every_first_layer_node_is_anchored_to_its_wall_node() -> None:
    """wall_layer_anchors goes level by level over all walls: in the L's corner block, whose
    two sides are walls, the lines from the first wall used to anchor the second wall's
    first-layer nodes to their own deeper nodes (14 of 86 first-layer nodes), and smoothing then
    moved those off their wall (the 30P-30N gallery cove block: first cells 1e-5 -> 3.1e-3)."""
    from mbtopo.grid import algebraic_grid, assign_intervals
    from mbtopo.grid.quality import _inner
    from mbtopo.grid.smooth import wall_layer_anchors

    t = _l_shaped_body()
    g = algebraic_grid(t, assign_intervals(t, max_cells=4000, wall_spacing=1e-4), 1e-4)
    anchor = wall_layer_anchors(g)
    wall = np.zeros(g.n_nodes, dtype=bool)
    for p in g.patches:
        if p.kind == "wall":
            wall[side_slice(g.node_ids[p.block], p.side)] = True
    first = np.unique(np.concatenate([_inner(g.node_ids[p.block], p.side)[1:-1] for p in g.patches
                                      if p.kind == "wall"]))
    first = first[~wall[first]]
    assert first.size > 50 and np.all(anchor[first] >= 0) and np.all(wall[anchor[first]])


def test_wall_layer_says_so_when_one_node_cannot_give_both_wall_cells() -> None:
    """A 2-cell line between two walls: one interior node cannot make both end cells the wall
    spacing. That was numpy's LinAlgError (a singular 2 x 2 system); it is a GridError saying
    why, and enforce_wall_spacing adds the block and the line."""
    from mbtopo.grid.walllayer import _redistribute

    line = np.column_stack([np.linspace(0.0, 1.0, 3), np.zeros(3)])
    with pytest.raises(GridError, match="2 cells.*one interior node cannot give both end cells"):
        _redistribute(line, 1e-3, 1e-3)

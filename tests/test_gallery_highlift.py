"""The hand-made 30P-30N start of the gallery's high-lift case (issue 8, case 7; Figs. 17-18).

Checks: a valid topology of 70-90 blocks that the optimiser accepts; built from loop features
only (a scaled, shifted copy of the section gives the same layout scaled and shifted; files
listing the points reversed or from another start give the same layout); the same topology
whatever the vertex, block and corner labels; refused when its blocks are reversed; the
sharp trailing edges get the four-block treatment; processing keeps it valid and lowers C_t.
Measured figures: docs/gallery.md, "30P-30N start".
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mbtopo.demo import bundled_30p30n
from mbtopo.errors import TopologyError
from mbtopo.gallery.shapes import high_lift_30p30n
from mbtopo.grid import generate
from mbtopo.grid.quality import quality
from mbtopo.process import Weights, cost, optimise
from mbtopo.process.optimise import diagnostics
from mbtopo.topology import from_blocks
from mbtopo.topology.report import corner_angle_stats, corner_angles


@pytest.fixture(scope="module")
def start():
    return high_lift_30p30n(p=30)


def test_valid_about_80_blocks_and_accepted_by_the_optimiser(start):
    assert start.errors() == []
    assert 70 <= start.n_blocks <= 90
    d = diagnostics(start)
    assert d["crossings"] == 0 and d["hairpins"] == 0
    assert d["min_block_area"] > 0 and d["min_subquad_area"] > 0
    a = corner_angles(start)
    assert a.min() > 20.0 and a.max() < 160.0  # no corner near 0 or 180 degrees


def test_sharp_trailing_edges_get_four_blocks_and_the_blunt_flap_edge_three_each(start):
    count = np.bincount(start.blocks.ravel(), minlength=start.n_vertices)
    slat, main, flap = start.domain.elements

    def vertex_at(q):
        return int(np.argmin(np.hypot(*(start.vertices - q).T)))

    for lp in (slat, main):
        te = lp.points[int(np.argmax(lp.points[:, 0]))]
        assert count[vertex_at(te)] == 4
    base = [i for i in range(start.n_vertices) if start.vertex_loop[i] == start.domain.loop_index("flap")
            and np.hypot(*(start.vertices[i] - flap.points[int(np.argmax(flap.points[:, 0]))])) < 0.01]
    assert len(base) == 2 and all(count[i] == 3 for i in base)


def _write_moved(src: Path, dst: Path, scale: float, shift: np.ndarray) -> Path:
    np.savetxt(dst, np.loadtxt(src) * scale + shift, fmt="%.17g")
    return dst


def test_built_from_features_a_scaled_shifted_section_gives_the_scaled_shifted_layout(start, tmp_path):
    scale, shift = 2.5, np.array([3.0, -1.25])
    files = [_write_moved(f, tmp_path / f.name, scale, shift) for f in bundled_30p30n()]
    moved = high_lift_30p30n(p=30, files=files)
    assert moved.errors() == [] and moved.n_blocks == start.n_blocks
    np.testing.assert_array_equal(moved.blocks, start.blocks)
    np.testing.assert_allclose(moved.vertices, start.vertices * scale + shift, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(corner_angles(moved), corner_angles(start), atol=1e-7)


@pytest.mark.parametrize("how", ["reversed", "start shifted"])
def test_same_layout_from_files_listing_the_points_reversed_or_from_another_start(start, tmp_path, how):
    files = []
    for f in bundled_30p30n():
        xy = np.loadtxt(f)
        xy = xy[::-1] if how == "reversed" else np.roll(xy, 37, axis=0)
        np.savetxt(tmp_path / f.name, xy, fmt="%.17g")
        files.append(tmp_path / f.name)
    t = high_lift_30p30n(p=30, files=files)
    assert t.errors() == []
    np.testing.assert_array_equal(t.blocks, start.blocks)
    np.testing.assert_allclose(t.vertices, start.vertices, rtol=0, atol=1e-12)
    np.testing.assert_allclose(t.curve_points, start.curve_points, rtol=0, atol=1e-12)


def test_same_topology_whatever_the_labels(start):
    rng = np.random.default_rng(7)
    perm = rng.permutation(start.n_vertices)  # new id of each old vertex
    xy = np.empty_like(start.vertices)
    xy[perm] = start.vertices
    order = rng.permutation(start.n_blocks)
    shifts = rng.integers(0, 4, start.n_blocks)
    blocks = [np.roll(perm[start.blocks[b]], -int(s)) for b, s in zip(order, shifts)]
    t = from_blocks(start.domain, xy, blocks, start.p)
    assert t.errors() == []
    assert (t.n_blocks, t.n_curves, t.n_vertices) == (start.n_blocks, start.n_curves, start.n_vertices)
    assert cost(t, Weights()).total == pytest.approx(cost(start, Weights()).total, rel=1e-12)
    np.testing.assert_allclose(np.sort(corner_angles(t).ravel()), np.sort(corner_angles(start).ravel()), atol=1e-9)


def test_missing_features_are_named(tmp_path):
    slat, main, flap = bundled_30p30n()
    with pytest.raises(TopologyError, match="need three element files"):
        high_lift_30p30n(files=[slat, main])
    # a flap copy moved forward in place of the main element: no flap cove
    moved = _write_moved(flap, tmp_path / "flap_as_main.dat", 1.0, np.array([-0.6, 0.0]))
    with pytest.raises(TopologyError, match="main: fewer than two flap-cove corners"):
        high_lift_30p30n(files=[slat, moved, flap])


def test_reversed_blocks_are_refused(start):
    t = from_blocks(start.domain, start.vertices, start.blocks[:, ::-1], start.p)
    assert any("counter-clockwise" in e for e in t.errors())
    with pytest.raises(TopologyError):
        optimise(t, Weights(), "random", trials_per_curve=10)


def _check_processed(start, res):
    assert res.topology.errors() == []
    d = diagnostics(res.topology)
    assert d["crossings"] == 0 and d["hairpins"] == 0
    assert res.final.total < res.initial.total
    assert corner_angle_stats(res.topology)["mean_abs_dev_from_90"] < corner_angle_stats(start)["mean_abs_dev_from_90"]


def test_random_processing_at_reduced_n_stays_valid_and_improves(start):
    _check_processed(start, optimise(start, Weights(), "random", seed=0, trials_per_curve=300))


@pytest.mark.slow
@pytest.mark.parametrize("method", ["random", "lbfgs"])
def test_processing_with_the_papers_n_stays_valid_and_the_grid_is_unfolded(start, method):
    n = 20_000 if method == "random" else None
    res = optimise(start, Weights(), method, seed=0, trials_per_curve=n)
    _check_processed(start, res)
    g = generate(res.topology, wall_spacing=1e-5, max_cells=20_000)  # raises GridError on a folded cell
    assert quality(g)["min_jacobian"] > 0

"""Issue 6: no negative or zero cell Jacobian at a 1e-5 wall spacing on every topology the
gallery and the automatic generator produce (the Jacobian is measured here, at every corner of
every cell, independently of the check inside mbtopo.grid.generate)."""

from __future__ import annotations

import numpy as np
import pytest

import mbtopo as mt
from mbtopo.geometry import Domain, naca
from mbtopo.gallery import shapes
from mbtopo.grid.quality import corner_jacobians
from mbtopo.process import Weights, optimise
from mbtopo.topology import generate as autotopo
from mbtopo.topology.examples import block_grid, c3_naca0012, o8_naca0012, two_block_shape

import autotopo_cases as ac

WALL = 1e-5

HAND_MADE = {
    "two_block_shape": lambda: two_block_shape(p=10),
    "o8_naca0012": lambda: o8_naca0012(p=20),
    "c3_naca0012": lambda: c3_naca0012(p=20),
    "c3_naca0012_lean17": lambda: c3_naca0012(p=20, lean_deg=17.0),
    "block_grid_jitter": lambda: block_grid(4, 3, p=8, jitter=0.2, seed=1),
    "two_block_at": lambda: shapes.two_block_at(0.3),
    "nozzle_plume": lambda: shapes.nozzle_plume(),
    "cavity": lambda: shapes.cavity(),
    "marine_hull": lambda: shapes.marine_hull(),
}

# The Williams starts (12 blocks; docs/gallery.md) and what the gallery's optimisers make of them
# (300 trials per curve, seed 0). The annealed ones folded: 1 cell of block 2 at the main TE
# (A, least corner Jacobian -1.1e-11) and 5 cells of block 4 above the flap TE (B, -5.6e-6);
# their TFI grids fold over many cells, and with every wall line anchored the smoother could not
# unfold them. smooth_grid now untangles with only the first layer anchored (docs/grid.md).
WILLIAMS = {"williams_A": lambda: shapes.williams("A"), "williams_B": lambda: shapes.williams("B")}
PROCESSED = {f"williams_{v}_{m}": (v, m) for v in "AB" for m in ("random", "lbfgs", "anneal")}


def _processed(variant: str, method: str) -> mt.topology.Topology:
    return optimise(shapes.williams(variant), Weights(), method, seed=0, trials_per_curve=300).topology


AUTOMATIC = {
    "auto_naca0012": lambda: autotopo(Domain.with_farfield([naca("0012", n=60)], "box:5"), p=5),
    "auto_cylinder": lambda: autotopo(ac.circle_in_channel(), p=5),
    "auto_cavity": lambda: autotopo(ac.cavity(), p=5),
    "auto_nozzle": lambda: autotopo(ac.nozzle(), p=5),
}


def min_jacobian(g: mt.grid.MultiBlockGrid) -> tuple[float, float]:
    """Smallest corner Jacobian and smallest corner sine over every cell of every block."""
    jac = [corner_jacobians(x) for x in g.blocks]
    return min(float(j.min()) for j, _ in jac), min(float(s.min()) for _, s in jac)


SLOW = {"auto_cylinder", "auto_cavity", "auto_nozzle"}  # 8-14 s each; auto_naca0012 is the fast sample
CASES = [pytest.param(n, marks=pytest.mark.slow) if n in SLOW else n for n in list(HAND_MADE) + list(AUTOMATIC)]
CASES += list(WILLIAMS)
CASES += list(PROCESSED)


@pytest.mark.parametrize("name", CASES)
def test_positive_jacobian_at_wall_spacing_1e5(name: str) -> None:
    topo = _processed(*PROCESSED[name]) if name in PROCESSED else {**HAND_MADE, **AUTOMATIC, **WILLIAMS}[name]()
    g = mt.grid.generate(topo, wall_spacing=WALL, max_cells=8000)
    jmin, smin = min_jacobian(g)
    assert jmin > 0.0 and smin > 0.0, f"{name}: min corner Jacobian {jmin:.3g}, min sine {smin:.3g}"


def _auto_30p30n() -> mt.topology.Topology:
    from mbtopo.demo import bundled_30p30n
    from mbtopo.geometry import box

    dom = Domain.from_files(bundled_30p30n(), farfield=box(chords=20), names=["slat", "main", "flap"])
    return autotopo(dom, p=10)


@pytest.mark.slow
def test_30p30n_automatic_positive_jacobian_at_20000_cells() -> None:
    """The automatic 30P-30N topology (716 blocks; 697 until session 7) at 20 000 cells: its TFI
    grid folds in 11 blocks (5 of the 697); smoothing untangles them and inverts no corner that
    was valid (before the corner-by-corner tangled-grid guard, block 211 of the 697 came out
    folded, corner Jacobian -2.9e-12)."""
    from mbtopo.grid import algebraic_grid, assign_intervals, smooth_grid
    from mbtopo.grid.walllayer import enforce_wall_spacing

    topo = _auto_30p30n()
    g = mt.grid.generate(topo, wall_spacing=WALL, max_cells=20_000)
    jmin, smin = min_jacobian(g)
    assert jmin > 0.0 and smin > 0.0, (jmin, smin)
    n = assign_intervals(topo, max_cells=20_000, wall_spacing=WALL)
    g0 = enforce_wall_spacing(algebraic_grid(topo, n, WALL), WALL)
    g1 = smooth_grid(g0)[0]
    before = np.concatenate([corner_jacobians(x)[0].ravel() for x in g0.blocks])
    after = np.concatenate([corner_jacobians(x)[0].ravel() for x in g1.blocks])
    assert before.min() < 0 < after.min()
    assert np.all(after[before > 0] > 0)
    assert np.array_equal(g1.nodes(), g.nodes())  # generate smooths the same way


@pytest.mark.slow
def test_30p30n_automatic_positive_jacobian_at_8000_cells() -> None:
    """At 8000 cells the growth minima do not fit and 2-cell wall-normal lines remain; block 576
    of the 697-block topology (2 x 5 cells, a corner on the main element's lower surface) folded
    in TFI (-7e-5) and stayed folded until the smoother untangled with only the first layer
    anchored (the 716-block one folds in 8 blocks in TFI)."""
    g = mt.grid.generate(_auto_30p30n(), wall_spacing=WALL, max_cells=8000)
    jmin, smin = min_jacobian(g)
    assert jmin > 0.0 and smin > 0.0, (jmin, smin)


@pytest.mark.parametrize("variant", ["A", "B"])
def test_williams_positive_jacobian_at_20000_cells(variant: str) -> None:
    """At 20 000 cells Williams A's slot-inlet block stayed folded after both smoothing runs (6
    cells at the flap nose, least corner Jacobian -6.2e-9: the line leaving the nose ran at
    about 180 deg to the next wall segment for six cells); the local untangler opens it."""
    g = mt.grid.generate(shapes.williams(variant), wall_spacing=WALL, max_cells=20_000)
    jmin, smin = min_jacobian(g)
    assert jmin > 0.0 and smin > 0.0, f"Williams {variant}: min corner Jacobian {jmin:.3g}, min sine {smin:.3g}"
    from mbtopo.grid.quality import first_layer_heights

    h = first_layer_heights(g)
    assert np.allclose(h, WALL, rtol=0.05), (h.min(), h.max())


@pytest.fixture(scope="module")
def annealed_a() -> mt.topology.Topology:
    """Williams A annealed as the quick gallery does (1500 trials per curve, seed 0)."""
    return optimise(shapes.williams("A"), Weights(), "anneal", seed=0, trials_per_curve=1500).topology


@pytest.mark.parametrize("cells", [8000, 20_000])
def test_annealed_williams_a_of_the_quick_gallery(annealed_a, cells) -> None:
    """Measured before the optimisers refused reflex block corners: annealing opened block 4's
    corner at the main trailing edge to 223 deg (C_v's angle), and 80 of its 490 cells stayed
    folded at 20 000 cells (-4.4e-5) whatever smoothing and the local untangler did. At 8000
    cells it was folded (30 of 198 cells) until the untangler also started from the fallback
    run's nodes. With the reflex guard the widest corner is 161 deg; at 8000 cells a wall line
    of 22 cells then needed the Vinokur fallback of the wall-layer correction."""
    jmin, smin = min_jacobian(mt.grid.generate(annealed_a, wall_spacing=WALL, max_cells=cells))
    assert jmin > 0.0 and smin > 0.0, (jmin, smin)

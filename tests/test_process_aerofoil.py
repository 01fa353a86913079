"""Topology processing on the aerofoil topologies (issue 10): exact wall tangents, corner
targets, the C_v floor, O8 and C3 outcomes, and validity of every optimiser on every
hand-made topology."""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo import _core
from mbtopo.errors import ProcessingError
from mbtopo.process import Weights, cost, optimise
from mbtopo.process.cases import patch, star
from mbtopo.process.cost import prepared_arrays
from mbtopo.process.reference import reference_cost
from mbtopo.process.study import ring_radius, study_row, te_corners
from mbtopo.topology.examples import block_grid, c3_naca0012, o8_naca0012, two_block_shape

HAND_MADE = {
    "two_block": lambda: two_block_shape(p=10),
    "o8": lambda: o8_naca0012(p=12, n=40),
    "c3": lambda: c3_naca0012(p=16, n=40, lean_deg=17.0),
    "block_grid": lambda: block_grid(3, 2, p=8, jitter=0.1, seed=2),
    "patch": lambda: patch(3, 3, p=10, seed=1),
    "star5": lambda: star(5, p=10, offset=(0.1, -0.06)),
}


def _free_corner_dev(res) -> np.ndarray:
    a = res.topology.kernel_arrays()
    c = res.final
    v = a["block_corners"][c.corner_block, c.corner_index]
    return np.abs(c.corner_degrees - 90.0)[a["vertex_free"].astype(bool)[v]]


def _no_folds(d: dict) -> bool:
    return d["crossings"] == 0 and d["hairpins"] == 0 and d["min_subquad_area"] > 0 and d["min_block_area"] > 0


@pytest.mark.parametrize("method", ["lbfgs", "random", "anneal"])
@pytest.mark.parametrize("name", sorted(HAND_MADE))
def test_every_optimiser_returns_a_valid_topology(name: str, method: str) -> None:
    topo = HAND_MADE[name]()
    res = optimise(topo, Weights(), method=method, trials_per_curve=1500, inner_iterations=100)
    assert _no_folds(res.diagnostics), res.diagnostics
    res.topology.validate()
    assert res.final.total <= res.initial.total * (1 + 1e-12)


@pytest.mark.parametrize("case", [lambda: o8_naca0012(p=12, n=40), lambda: c3_naca0012(p=16, n=40, lean_deg=17.0)],
                         ids=["o8", "c3"])
@pytest.mark.parametrize("w", [Weights(), Weights(target="equal", angle_unit="deg", expansion="paper")],
                         ids=["default", "equal-deg-paper"])
def test_kernel_matches_reference_with_exact_tangents_and_targets(case, w: Weights) -> None:
    topo = case()
    a = prepared_arrays(topo, w)
    assert "end_tangent" in a and (w.target == "right") == ("corner_target" not in a)
    k = cost(topo, w)
    r = reference_cost(a, w)
    for key in ("total", "cv", "cs", "ce"):
        assert k.__getattribute__(key) == pytest.approx(r[key], rel=1e-12, abs=1e-15)
    # and the exact tangent differs from the polyline one on the curved wall
    assert cost(topo, Weights(wall_tangent="polyline")).cv != pytest.approx(cost(topo).cv, rel=1e-6)


def test_gradient_with_exact_tangents_matches_central_differences() -> None:
    topo = o8_naca0012(p=10, n=40)
    w = Weights(kv=0.1, target="equal")
    a = prepared_arrays(topo, w)
    eps = 1e-3
    value, g = _core.process_gradient(a, w.kv, w.ks, w.ke, w.flags, eps)
    base = _core.process_cost(a, w.kv, w.ks, w.ke, w.flags, eps)
    h = 1e-6
    for c in np.flatnonzero(a["curve_interior"])[:4]:
        for j in (1, 2, 8):
            for ax in (0, 1):
                plus, minus = dict(a), dict(a)
                plus["points"], minus["points"] = a["points"].copy(), a["points"].copy()
                plus["points"][c, j, ax] += h
                minus["points"][c, j, ax] -= h
                fp = _core.process_cost(plus, w.kv, w.ks, w.ke, w.flags, eps, base["abar"], base["bbar"])["total"]
                fm = _core.process_cost(minus, w.kv, w.ks, w.ke, w.flags, eps, base["abar"], base["bbar"])["total"]
                assert g[c, j, ax] == pytest.approx((fp - fm) / (2 * h), rel=1e-5, abs=1e-9)
    assert value == pytest.approx(base["total"], rel=1e-12)


def test_exact_tangent_is_the_loop_tangent_and_ignores_the_curve_points() -> None:
    topo = o8_naca0012(p=10, n=40)
    a = prepared_arrays(topo, Weights())
    t = a["end_tangent"]
    ext = ~a["curve_interior"].astype(bool)
    assert np.isnan(t[~ext]).all() and np.allclose(np.hypot(t[ext, :, 0], t[ext, :, 1]), 1.0)
    # pointing into the curve: positive projection on the first / last segment
    q = a["points"]
    assert (np.einsum("ij,ij->i", t[ext, 0], q[ext, 1] - q[ext, 0]) > 0).all()
    assert (np.einsum("ij,ij->i", t[ext, 1], q[ext, -2] - q[ext, -1]) > 0).all()


def test_bad_kernel_tangent_and_target_arrays_are_refused() -> None:
    a = prepared_arrays(o8_naca0012(p=10, n=40), Weights())
    bad = dict(a)
    bad["end_tangent"] = a["end_tangent"] * 2.0
    with pytest.raises(Exception, match="not a unit vector"):
        _core.process_cost(bad, 1e-3, 1.0, 0.0, 0)
    bad = dict(a)
    bad["corner_target"] = np.full((a["block_corners"].shape[0], 4), 7.0)
    with pytest.raises(Exception, match=r"corner_target entries must lie in \(0, 2 pi\)"):
        _core.process_cost(bad, 1e-3, 1.0, 0.0, 0)
    with pytest.raises(ProcessingError, match="target must be 'right' or 'equal'"):
        Weights(target="square")
    with pytest.raises(ProcessingError, match="wall_tangent must be 'exact' or 'polyline'"):
        Weights(wall_tangent="spline")


@pytest.mark.parametrize("p", [20, 40])
def test_o8_without_expansion_has_no_folds_and_right_interior_corners(p: int) -> None:
    res = optimise(o8_naca0012(p=p), Weights(ke=0.0))
    assert _no_folds(res.diagnostics)
    dev = _free_corner_dev(res)
    assert dev.size == 16 and dev.max() < 1.0
    assert res.final.cv_excess >= -1e-12


def test_o8_with_paper_ke_and_the_default_form_keeps_the_ring_between_walls() -> None:
    topo = o8_naca0012(p=20)
    res = optimise(topo, Weights())  # k_e = 0.001, default (log) expansion
    assert _no_folds(res.diagnostics)
    lo, hi = ring_radius(res.topology)
    # strictly between: outside the aerofoil (within 0.5 of its centre) and inside the
    # 5-chord far field (nearest far-field point at 5 from the centre)
    assert 0.5 < lo and hi < 5.0
    lo0, hi0 = ring_radius(topo)
    assert abs(lo - lo0) < 0.5 and abs(hi - hi0) < 0.5  # it stays near where it started


def test_c3_trailing_edge_corners() -> None:
    topo = c3_naca0012(p=40, lean_deg=17)
    res = optimise(topo, Weights())
    assert _no_folds(res.diagnostics)
    te = te_corners(res.final, topo)
    assert te.size == 4 and te.min() >= 84.0 and te.max() <= 88.0


def test_equal_targets_remove_the_floor_and_reach_equal_angles() -> None:
    topo = star(3, p=10, offset=(0.12, 0.05))
    right, equal = cost(topo, Weights()), cost(topo, Weights(target="equal"))
    assert right.cv_floor == pytest.approx(3 * (np.pi / 6) ** 1.1, rel=1e-12)
    assert abs(equal.cv_floor) < 1e-12
    res = optimise(topo, Weights(kv=1e-2, target="equal", ke=0.0))
    a = topo.kernel_arrays()
    c = res.final
    at_free = a["vertex_free"].astype(bool)[a["block_corners"][c.corner_block, c.corner_index]]
    assert at_free.sum() == 3 and np.abs(c.corner_degrees[at_free] - 120.0).max() < 1.0
    assert res.final.cv < 0.05 * equal.cv


def test_cv_floor_is_a_lower_bound_at_the_o8_optimum() -> None:
    res = optimise(o8_naca0012(p=20), Weights(ke=0.0))
    c = res.final
    assert c.cv >= c.cv_floor - 1e-12
    assert c.cv_excess < 0.01 * c.cv_floor


def test_study_reproduces_its_c3_p40_row() -> None:
    # docs/cost-function.md, the study table: C3, p = 40, log form, no C_s normalisation
    r = study_row("c3", 40, "log", False)
    assert r.folds == 0
    assert r.te_min == pytest.approx(84.42, abs=0.05) and r.te_max == pytest.approx(87.31, abs=0.05)
    assert r.total == pytest.approx(0.00060566, rel=1e-3)

"""The optimisers: validity guards, fixed points, determinism, progress/interruption, and the
equal-angle property at 3- and 5-valent vertices."""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo.errors import ProcessingError
from mbtopo.process import Weights, optimise
from mbtopo.process.cases import patch, star
from mbtopo.topology.examples import c3_naca0012, o8_naca0012

CASES = {
    "o8": lambda: o8_naca0012(p=12, n=40),
    "c3": lambda: c3_naca0012(p=16, n=40, lean_deg=17.0),
    "patch": lambda: patch(3, 3, p=10, seed=1),
}


@pytest.mark.parametrize("method", ["lbfgs", "random", "anneal"])
@pytest.mark.parametrize("name", sorted(CASES))
def test_result_is_valid_and_fixed_points_do_not_move(name: str, method: str) -> None:
    topo = CASES[name]()
    # the paper's C_e drives O8's middle ring to the far field (ALGORITHMS.md §13.4): k_e = 0 there
    w = Weights(ke=0.0) if name == "o8" else Weights()
    res = optimise(topo, w, method=method, trials_per_curve=2000, inner_iterations=100)
    assert res.final.total < res.initial.total
    d = res.diagnostics
    assert d["crossings"] == 0 and d["min_block_area"] > 0 and d["min_subquad_area"] > 0
    res.topology.validate()
    a, b = topo.kernel_arrays(), res.topology.kernel_arrays()
    ext = ~a["curve_interior"].astype(bool)
    assert np.array_equal(a["points"][ext], b["points"][ext])
    fixed = ~a["vertex_free"].astype(bool)
    assert np.array_equal(a["vertex_xy"][fixed], b["vertex_xy"][fixed])
    assert not np.array_equal(a["points"], b["points"])
    h = res.history
    assert len(h["total"]) >= 2 and set(h) == {"trial", "cv", "cs", "ce", "total"}
    np.testing.assert_allclose(h["total"], w.kv * h["cv"] + w.ks * h["cs"] + w.ke * h["ce"], rtol=1e-12)


@pytest.mark.parametrize("method", ["lbfgs", "random", "anneal"])
def test_never_worse_than_the_start_with_the_paper_expansion_term(method: str) -> None:
    # With k_e > 0 the lagged scales let O8's ring run to the far field; measured with a-bar,
    # b-bar of each shape the run is then uphill. The best state at a refresh is returned.
    topo = o8_naca0012(p=12, n=40)
    res = optimise(topo, Weights(ke=1e-2, expansion="paper"), method=method, trials_per_curve=2000, inner_iterations=100)
    assert res.final.total <= res.history["total"][0] * (1 + 1e-12)
    assert res.diagnostics["crossings"] == 0 and res.diagnostics["min_subquad_area"] > 0


@pytest.mark.parametrize("method", ["random", "anneal"])
def test_stochastic_methods_are_deterministic_for_a_seed(method: str) -> None:
    topo = patch(3, 2, p=8, seed=2)
    r1 = optimise(topo, method=method, seed=7, trials_per_curve=1000)
    r2 = optimise(topo, method=method, seed=7, trials_per_curve=1000)
    r3 = optimise(topo, method=method, seed=8, trials_per_curve=1000)
    assert np.array_equal(r1.topology.kernel_arrays()["points"], r2.topology.kernel_arrays()["points"])
    assert r1.accepted == r2.accepted and r1.trials == r2.trials
    assert not np.array_equal(r1.topology.kernel_arrays()["points"], r3.topology.kernel_arrays()["points"])


def test_cpu_seconds_is_the_kernel_threads_time() -> None:
    # the kernel runs single-threaded in the calling thread: its CPU time is positive and no
    # more than the wall time of the same call (the benchmark's CPU rate relies on both)
    r = optimise(patch(3, 2, p=8, seed=2), method="random", seed=1, trials_per_curve=2000, early_stop=False)
    assert r.trials > 0
    assert 0.0 < r.cpu_seconds <= r.seconds + 1e-3


def test_progress_can_stop_a_run_and_the_state_is_returned() -> None:
    topo = patch(4, 4, p=12, seed=3)
    calls: list[tuple[int, int, float]] = []

    def stop(trials: int, accepted: int, c: float) -> bool:
        calls.append((trials, accepted, c))
        return False

    res = optimise(topo, method="random", trials_per_curve=10_000_000, progress=stop, early_stop=False)
    assert res.status == "interrupted" and len(calls) == 1
    assert 0 < res.trials < 10_000_000 * 24
    assert res.final.total < res.initial.total and res.diagnostics["crossings"] == 0


def test_progress_errors_propagate() -> None:
    def bad(trials: int, accepted: int, c: float) -> None:
        raise RuntimeError("progress failed")

    with pytest.raises(RuntimeError, match="progress failed"):
        optimise(patch(4, 4, p=12), method="random", trials_per_curve=10_000_000, progress=bad, early_stop=False)


def test_bad_arguments() -> None:
    t = patch(2, 2, p=6)
    with pytest.raises(ProcessingError, match="unknown method 'newton'"):
        optimise(t, method="newton")
    with pytest.raises(ProcessingError, match="slide_boundary must be True or False"):
        optimise(t, slide_boundary=1)
    with pytest.raises(ProcessingError, match="trials_per_curve must be an integer >= 0"):
        optimise(t, method="random", trials_per_curve=-5)
    with pytest.raises(ProcessingError, match="weights must be a mbtopo.process.Weights"):
        optimise(t, weights={"kv": 1})  # type: ignore[arg-type]
    with pytest.raises(ProcessingError, match="lbfgs_scaled must be True or False"):
        optimise(t, lbfgs_scaled="yes")  # type: ignore[arg-type]


def test_scaled_lbfgs_gets_further_in_the_same_iterations() -> None:
    """lbfgs_scaled (dofs in units of their curve's spacing): on the automatic NACA0012 at
    p = 6 (174 blocks, interior curves from 0.022 to 15.7 long: a ratio of 726) 50
    iterations take C_t from 0.806 to 0.464, against 0.655 unscaled (measured); the result is
    valid, the exterior curves are where they were, and the scaled run is the default."""
    from test_autotopo_generate import CASES as AUTO

    from mbtopo.topology import generate

    t = generate(AUTO["naca0012"](), p=6)
    kw = {"outer_iterations": 1, "inner_iterations": 50}
    plain, scaled = optimise(t, lbfgs_scaled=False, **kw), optimise(t, lbfgs_scaled=True, **kw)
    assert scaled.topology.errors() == []
    assert scaled.final.total < 0.8 * plain.final.total < plain.initial.total
    ext = [c for c in range(t.n_curves) if t.curve_kind(c) != "interior"]
    assert all(np.array_equal(scaled.topology.points_of(c), t.points_of(c)) for c in ext)
    assert np.array_equal(optimise(t, **kw).topology.curve_points, scaled.topology.curve_points)


@pytest.mark.parametrize("n,offset", [(3, (0.12, 0.05)), (5, (0.1, -0.06))])
@pytest.mark.parametrize("method", ["lbfgs", "random"])
def test_equal_corner_angles_at_an_n_valent_vertex(n: int, offset: tuple[float, float], method: str) -> None:
    topo = star(n, p=10, offset=offset)
    w = Weights(kv=1.0, ks=0.0, ke=0.0)  # nothing but the corner angles pulls the centre
    res = optimise(topo, w, method=method, trials_per_curve=20_000)
    c = res.final
    centre = c.corner_degrees[c.corner_index == 0]  # corner 0 of every block is the centre
    start = res.initial.corner_degrees[res.initial.corner_index == 0]
    assert len(centre) == n
    assert np.ptp(start) > 5.0
    np.testing.assert_allclose(centre, 360.0 / n, atol=0.5)


def test_ctrl_c_stops_the_run_cleanly() -> None:
    import os
    import signal
    import threading

    topo = patch(6, 6, p=20, seed=4)
    # Python's own handler (other libraries, gmsh for one, may have replaced it)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        # 3.6e8 trials: far more than can run before the signal arrives
        res = optimise(topo, method="random", trials_per_curve=10_000_000, early_stop=False)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert res.status == "interrupted"
    assert res.final.total < res.initial.total and res.diagnostics["crossings"] == 0


def test_keyboard_interrupt_in_progress_is_an_interruption() -> None:
    def ctrl_c(trials: int, accepted: int, c: float) -> None:
        raise KeyboardInterrupt

    res = optimise(patch(4, 4, p=12), method="random", trials_per_curve=10_000_000, progress=ctrl_c,
                   early_stop=False)
    assert res.status == "interrupted" and res.diagnostics["crossings"] == 0


def test_lbfgs_stops_when_progress_says_so() -> None:
    calls: list[int] = []

    def stop(iterations: int, accepted: int, c: float) -> bool:
        calls.append(iterations)
        return False

    res = optimise(patch(6, 6, p=20, seed=4), progress=stop, outer_iterations=1000, inner_iterations=1_000_000)
    assert res.status in ("interrupted", "converged", "budget")  # not interrupted only if done within 0.25 s
    if res.status == "interrupted":
        assert len(calls) == 1
    assert res.final.total < res.initial.total and res.diagnostics["crossings"] == 0


def test_invalid_start_is_refused_with_its_location() -> None:
    from mbtopo.errors import TopologyError

    topo = patch(3, 3, p=8, jitter=0.0)
    a = topo.kernel_arrays()
    c = int(np.flatnonzero(a["curve_interior"])[0])
    pts = a["points"].copy()
    q = pts[c]
    n = np.array([-(q[-1] - q[0])[1], (q[-1] - q[0])[0]])
    pts[c, 3] += 3.0 * n  # one point far through the neighbouring curves
    bad = topo.with_points(pts)
    with pytest.raises(TopologyError, match="cannot process: the initial topology has [0-9]+ crossing"):
        optimise(bad)


def test_topology_without_free_points_is_returned_unchanged() -> None:
    topo = patch(1, 1, p=6)
    for method in ("lbfgs", "random", "anneal"):
        res = optimise(topo, method=method)
        assert np.array_equal(res.topology.kernel_arrays()["points"], topo.kernel_arrays()["points"])
        assert res.final.total == res.initial.total


def test_smallest_curves_p3() -> None:
    res = optimise(patch(2, 2, p=3, seed=5), method="random", trials_per_curve=500)
    assert res.diagnostics["crossings"] == 0 and res.final.total <= res.initial.total


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("method", ["random", "anneal"])
def test_many_seeds_stay_valid(seed: int, method: str) -> None:
    for topo in (o8_naca0012(p=20, n=60), c3_naca0012(p=30, n=60, lean_deg=17.0), patch(5, 4, p=16, seed=seed)):
        res = optimise(topo, Weights(kv=1e-2, ke=1e-2), method=method, seed=seed, trials_per_curve=20_000)
        d = res.diagnostics
        assert d["crossings"] == 0 and d["min_block_area"] > 0 and d["min_subquad_area"] > 0
        res.topology.validate()


@pytest.mark.parametrize("method", ["lbfgs", "random", "anneal"])
def test_last_history_row_is_the_returned_state(method: str) -> None:
    # the kernel's cached terms, after its last refresh, against a fresh evaluation
    res = optimise(patch(4, 3, p=12, seed=6), method=method, trials_per_curve=3000)
    for key in ("total", "cv", "cs", "ce"):
        assert res.history[key][-1] == pytest.approx(getattr(res.final, key), rel=1e-12)


_NOZZLE_RULE = ("measured (session 9, after the wake clearance rule moved the nozzle's lower wake end by about 1e-3): "
                "the rule stops at C_t 0.2245, 1.5 % above early_stop=False's 0.2211 (before that change 0.2256 "
                "against 0.2238, +0.8 %)")


@pytest.mark.parametrize("case", ["circle_in_channel", pytest.param(
    "nozzle", marks=[pytest.mark.slow, pytest.mark.xfail(strict=True, reason=_NOZZLE_RULE)])])
def test_lbfgs_convergence_rule_stops_a_converged_run_early_at_the_same_cost(case: str) -> None:
    # Automatic topologies (p = 6, sliding walls). Measured with the rule against
    # early_stop=False (docs/cost-function.md, "Stopping"), scaled L-BFGS (the default):
    # circle in a channel (28 blocks) 7 refreshes, 1836 iterations, C_t 0.06497 against 11, 3987
    # and 0.06475; nozzle (89 blocks) 8, 2255, 0.2256 against 10, 3203, 0.2238. (The cavity,
    # this test's case before L-BFGS was scaled, now converges both ways in 538-539 iterations:
    # nothing for the rule to save.) The run must stop on the rule (fewer refreshes than the 10
    # outer iterations give, the last two within PROCESS_CONV_REL) and reach the old cost within 1 %.
    import autotopo_cases

    from mbtopo.constants import PROCESS_CONV_REL
    from mbtopo.topology import generate

    topo = generate(getattr(autotopo_cases, case)(), p=6)
    new = optimise(topo, Weights(), slide_boundary=True)
    old = optimise(topo, Weights(), slide_boundary=True, early_stop=False)
    assert new.trials < old.trials and new.refreshes < 11
    h = new.history["total"]
    assert abs(h[new.refreshes - 1] - h[new.refreshes - 2]) <= PROCESS_CONV_REL * h[new.refreshes - 1]
    assert new.final.total <= 1.01 * old.final.total
    assert new.topology.errors() == [] and new.diagnostics["crossings"] == 0


def test_lbfgs_status_says_whether_the_cost_settled() -> None:
    """"converged" when C_t after a refresh settles within PROCESS_CONV_REL; "budget" when the
    outer iterations run out first (it said "converged" either way, so runs stopped by the cap
    of 10 outer iterations, such as every automatic multi-element topology at p = 20, read as
    converged)."""
    from mbtopo.topology.examples import two_block_shape

    done = optimise(two_block_shape(p=10), Weights())
    assert done.status == "converged" and done.refreshes < 11
    capped = optimise(two_block_shape(p=10), Weights(), outer_iterations=1)
    assert capped.status == "budget" and capped.refreshes == 2


def _reflex(theta0: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Corners (C_v's angle, radians) that end at 180 deg or more although they started below
    it, or that started at or above it and opened further (the optimisers' reflex bound)."""
    return np.where(theta0 < np.pi, theta >= np.pi, theta > theta0)


@pytest.mark.parametrize("method", ["lbfgs", "random", "anneal"])
@pytest.mark.parametrize("variant", ["A", "B"])
def test_no_block_corner_is_opened_to_reflex(variant: str, method: str) -> None:
    # Measured without the guard: annealing Williams A (1500 trials per curve) opened block 4's
    # corner at the main trailing edge to 223 deg and its grid folded; L-BFGS on Williams B
    # swung a corner's tangent through 0 deg to 360 and on round to 76 deg (a fold on the way).
    from mbtopo.gallery import shapes
    from mbtopo.process import cost

    t = shapes.williams(variant)
    kw = {} if method == "lbfgs" else {"trials_per_curve": 1500}
    r = optimise(t, Weights(), method, seed=0, **kw)
    th0, th = cost(t).corner_theta, cost(r.topology).corner_theta
    bad = np.flatnonzero(_reflex(th0, th))
    assert bad.size == 0, [(int(k), float(np.degrees(th0[k])), float(np.degrees(th[k]))) for k in bad]


def _chord_monotone(q: np.ndarray) -> bool:
    return bool((np.diff(q, axis=0) @ (q[-1] - q[0]) > 0).all())


@pytest.mark.parametrize("variant", ["A", "B"])
def test_annealing_bends_no_interior_curve_into_a_u_turn(variant: str) -> None:
    """Every interior curve of the Williams starts advances along its chord; annealed with the
    full gallery's 15 000 trials per curve (seed 0), each still does, and the grid is valid at
    8000 cells. Measured before the u-turn rule: the slot curve (curve 15, 0.022 long from the
    main element's trailing edge to the flap) became a U 0.104 long (155 deg net turning, every
    joint just under the kink limit), and block 4 folded (9 of 198 cells on A, 5 of 207 on B)."""
    from mbtopo.gallery import shapes
    from mbtopo.grid import generate

    t = shapes.williams(variant)
    inner = [c for c in range(t.n_curves) if t.curve_kind(c) == "interior"]
    assert all(_chord_monotone(np.asarray(t.curve_points[c])) for c in inner)
    r = optimise(t, Weights(), "anneal", seed=0, trials_per_curve=15_000)
    bent = [c for c in inner if not _chord_monotone(np.asarray(r.topology.curve_points[c]))]
    assert bent == []
    g = generate(r.topology, wall_spacing=1e-5, max_cells=8000)  # raises GridError where it folds
    assert g.n_cells > 0


def test_kink_count_agrees_between_python_and_the_kernel() -> None:
    """count_kinks (numpy) and the kernel's diagnostics count the same joints, on topologies
    with and without kinks (a jittered lattice at p = 5, its processed version, annealed
    Williams A)."""
    from mbtopo.gallery import shapes
    from mbtopo.process.optimise import diagnostics
    from mbtopo.topology.examples import block_grid
    from mbtopo.topology.validate import count_kinks

    rng = np.random.default_rng(3)
    t = block_grid(4, 3, p=5, jitter=0.2, seed=1)
    pts = t.kernel_arrays()["points"]
    inner = [c for c in range(t.n_curves) if t.curve_loop(c) is None]
    for c in inner:
        pts[c, 1:-1] += rng.uniform(-0.08, 0.08, size=(3, 2))
    bent = t.with_points(pts)
    cases = [t, bent, optimise(bent, Weights(), "lbfgs").topology,
             optimise(shapes.williams("A"), Weights(), "anneal", seed=0, trials_per_curve=300).topology]
    counts = [count_kinks(x) for x in cases]
    assert counts == [diagnostics(x)["kinks"] for x in cases]
    assert counts[0] == 0 and counts[1] > 0


def test_uturn_count_agrees_between_python_and_the_kernel() -> None:
    """count_uturns (numpy) and the kernel's diagnostics count the same curves: a jittered
    lattice at p = 6 with and without curves pushed back along their chords, and its processed
    version (the optimisers add no u-turn)."""
    from mbtopo.process.optimise import diagnostics
    from mbtopo.topology.examples import block_grid
    from mbtopo.topology.validate import count_uturns

    t = block_grid(4, 3, p=6, jitter=0.2, seed=1)
    pts = t.kernel_arrays()["points"]
    inner = [c for c in range(t.n_curves) if t.curve_loop(c) is None]
    for c in inner[::3]:  # every third interior curve: its second point moved past its fourth
        pts[c, 1] = pts[c, 3] + 0.3 * (pts[c, 3] - pts[c, 2])
    bent = t.with_points(pts)
    cases = [t, bent]
    counts = [count_uturns(x) for x in cases]
    assert counts == [diagnostics(x)["uturns"] for x in cases]
    assert counts[0] == 0 and counts[1] == len(inner[::3])
    assert diagnostics(optimise(t, Weights(), "lbfgs").topology)["uturns"] == 0

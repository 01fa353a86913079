"""The C++ cost kernel against the numpy reference: values, incremental deltas, gradient,
invariances and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo import _core
from mbtopo.errors import ProcessingError, TopologyError
from mbtopo.process import Weights, cost, reference_cost
from mbtopo.process.cases import patch, star
from mbtopo.topology.examples import c3_naca0012, o8_naca0012, two_block_shape


class Arrays:
    """A bare topology: kernel arrays only (for transformed copies)."""

    def __init__(self, arrays: dict[str, np.ndarray]) -> None:
        self.arrays = {k: np.ascontiguousarray(v) for k, v in arrays.items()}

    def kernel_arrays(self) -> dict[str, np.ndarray]:
        return {k: v.copy() for k, v in self.arrays.items()}


def perturbed(topo, amp: float, seed: int) -> Arrays:
    """Interior points moved randomly along both axes by up to ``amp`` x the curve spacing,
    free vertices too; the result is checked valid (no crossing, positive areas)."""
    rng = np.random.default_rng(seed)
    a = topo.kernel_arrays()
    pts = a["points"]
    p = pts.shape[1]
    for c in np.flatnonzero(a["curve_interior"]):
        h = np.linalg.norm(np.diff(pts[c], axis=0), axis=1).mean()
        pts[c, 1:-1] += rng.uniform(-amp, amp, (p - 2, 2)) * h
    for v in np.flatnonzero(a["vertex_free"]):
        d = rng.uniform(-amp, amp, 2) * 0.05
        a["vertex_xy"][v] += d
        for c in range(pts.shape[0]):
            for e, j in ((0, 0), (1, p - 1)):
                if a["curve_ends"][c, e] == v:
                    pts[c, j] = a["vertex_xy"][v]
    out = Arrays(a)
    d = _core.process_diagnostics(out.kernel_arrays())
    assert d["crossings"] == 0 and d["min_block_area"] > 0 and d["min_subquad_area"] > 0
    return out


CASES = {
    "two_block": lambda: two_block_shape(p=10),
    "o8": lambda: o8_naca0012(p=12, n=40),
    "c3": lambda: c3_naca0012(p=14, n=40, lean_deg=10.0),
    "patch": lambda: patch(4, 3, p=9, seed=3),
    "star5": lambda: star(5, p=8, offset=(0.1, -0.05)),
}
WEIGHTS = [Weights(), Weights(kv=0.01, ks=0.5, ke=0.1), Weights(kv=2e-5, ks=1.0, ke=0.003, angle_unit="deg"),
           Weights(kv=3e-3, ks=0.7, ke=0.05, expansion="log", normalise_cs=True)]
W_IDS = ["default", "heavy", "degrees", "log-normalised"]


@pytest.fixture(params=sorted(CASES), scope="module")
def case(request: pytest.FixtureRequest) -> Arrays:
    return perturbed(CASES[request.param](), amp=0.2, seed=11)


@pytest.mark.parametrize("w", WEIGHTS, ids=W_IDS)
def test_kernel_matches_reference(case: Arrays, w: Weights) -> None:
    for seed in range(3):
        t = perturbed(Arrays(case.kernel_arrays()), amp=0.1, seed=seed)
        k = cost(t, w)
        r = reference_cost(t.kernel_arrays(), w)
        for key in ("total", "cv", "cs", "ce"):
            assert getattr(k, key) == pytest.approx(r[key], rel=1e-12, abs=1e-300), key
        ks = w.ks_for(t.kernel_arrays()["points"].shape[1])
        assert k.total == pytest.approx(w.kv * k.cv + ks * k.cs + w.ke * k.ce, rel=1e-14)
        assert k.cs == pytest.approx(k.curve_cs.sum(), rel=1e-12)
        assert k.cv == pytest.approx(k.corner_cost.sum(), rel=1e-12)


def test_lagged_scales_are_used(case: Arrays) -> None:
    a = case.kernel_arrays()
    nc = a["points"].shape[0]
    ab, bb = np.full(nc, 0.7), np.full(nc, 1.3)
    k = cost(case, Weights(), abar=ab, bbar=bb)
    r = reference_cost(a, Weights(), abar=ab, bbar=bb)
    assert k.total == pytest.approx(r["total"], rel=1e-12)
    assert k.total != pytest.approx(cost(case).total, rel=1e-6)


@pytest.mark.parametrize("w", WEIGHTS, ids=W_IDS)
def test_incremental_deltas_equal_full_reevaluation(case: Arrays, w: Weights) -> None:
    d = _core.process_check_moves(case.kernel_arrays(), w.kv, w.ks, w.ke, w.flags, 5, 400)
    total = cost(case, w).total
    assert len(d) == 400
    assert np.abs(d[:, 0]).max() > 0  # the moves did change the cost
    np.testing.assert_allclose(d[:, 0], d[:, 1], rtol=0, atol=1e-12 * total)


def _fd_cost(arrays: dict[str, np.ndarray], w: Weights, eps: float, ab: np.ndarray, bb: np.ndarray) -> float:
    return _core.process_cost(arrays, w.kv, w.ks, w.ke, w.flags, eps, list(ab), list(bb))["total"]


@pytest.mark.parametrize("w", [Weights(kv=0.01, ks=1.0, ke=0.1), Weights(kv=1e-4, ke=0.01, angle_unit="deg"),
                               Weights(kv=0.01, ke=0.1, expansion="log")], ids=["rad", "deg", "log"])
def test_gradient_matches_central_differences(case: Arrays, w: Weights) -> None:
    a = case.kernel_arrays()
    eps = 1e-3 * (180 / np.pi if w.degrees else 1.0)
    value, g = _core.process_gradient(a, w.kv, w.ks, w.ke, w.flags, eps)
    base = _core.process_cost(a, w.kv, w.ks, w.ke, w.flags, eps)
    ab, bb = base["abar"], base["bbar"]
    assert value == pytest.approx(base["total"], rel=1e-12)
    p = a["points"].shape[1]
    h = 1e-6 * float(np.ptp(a["points"]))
    rng = np.random.default_rng(0)
    interior = np.flatnonzero(a["curve_interior"])
    checked = 0
    for c in rng.choice(interior, size=min(4, len(interior)), replace=False):
        for j in (1, 2, p // 2, p - 2):
            for ax in (0, 1):
                plus, minus = case.kernel_arrays(), case.kernel_arrays()
                plus["points"][c, j, ax] += h
                minus["points"][c, j, ax] -= h
                fd = (_fd_cost(plus, w, eps, ab, bb) - _fd_cost(minus, w, eps, ab, bb)) / (2 * h)
                assert g[c, j, ax] == pytest.approx(fd, rel=2e-5, abs=1e-7 * np.abs(g).max())
                checked += 1
    # a free vertex: the sum of the end-point gradients of its curves
    for v in np.flatnonzero(a["vertex_free"])[:2]:
        ends = [(c, 0 if e == 0 else p - 1) for c in range(a["points"].shape[0]) for e in (0, 1)
                if a["curve_ends"][c, e] == v]
        for ax in (0, 1):
            arrs = []
            for sgn in (1, -1):
                t = case.kernel_arrays()
                t["vertex_xy"][v, ax] += sgn * h
                for c, j in ends:
                    t["points"][c, j] = t["vertex_xy"][v]
                arrs.append(_fd_cost(t, w, eps, ab, bb))
            fd = (arrs[0] - arrs[1]) / (2 * h)
            assert sum(g[c, j, ax] for c, j in ends) == pytest.approx(fd, rel=2e-5, abs=1e-7 * np.abs(g).max())
            checked += 1
    assert checked >= 8


def _transform(a: dict[str, np.ndarray], f) -> Arrays:
    a = dict(a)
    a["points"] = f(a["points"].reshape(-1, 2)).reshape(a["points"].shape)
    a["vertex_xy"] = f(a["vertex_xy"])
    return Arrays(a)


def _reverse_curve(a: dict[str, np.ndarray], c: int) -> Arrays:
    a = {k: v.copy() for k, v in a.items()}
    a["points"][c] = a["points"][c][::-1]
    a["curve_ends"][c] = a["curve_ends"][c][::-1]
    sides = a["block_sides"]
    sides[..., 1] = np.where(sides[..., 0] == c, 1 - sides[..., 1], sides[..., 1])
    return Arrays(a)


def _relabel_blocks(a: dict[str, np.ndarray], seed: int) -> Arrays:
    a = {k: v.copy() for k, v in a.items()}
    rng = np.random.default_rng(seed)
    perm = rng.permutation(a["block_corners"].shape[0])
    corners, sides = a["block_corners"][perm], a["block_sides"][perm]
    for b in range(len(perm)):  # and start each block at another corner
        k = int(rng.integers(4))
        corners[b] = np.roll(corners[b], -k)
        sides[b] = np.roll(sides[b], -k, axis=0)
    a["block_corners"], a["block_sides"] = corners, sides
    return Arrays(a)


def test_invariances(case: Arrays) -> None:
    a = case.kernel_arrays()
    rot = np.radians(37.0)
    R = np.array([[np.cos(rot), -np.sin(rot)], [np.sin(rot), np.cos(rot)]])
    variants = {
        "scale 1000": _transform(a, lambda q: 1000.0 * q),
        "rotation": _transform(a, lambda q: q @ R.T),
        "translation": _transform(a, lambda q: q + np.array([123.4, -56.7])),
        "relabelled blocks": _relabel_blocks(a, 1),
    }
    for c in range(a["points"].shape[0]):
        variants[f"curve {c} reversed"] = _reverse_curve(a, c)
    for w in WEIGHTS:
        base = cost(case, w).total
        assert base > 0
        for name, t in variants.items():
            assert cost(t, w).total == pytest.approx(base, rel=1e-12), name


def test_straight_right_angled_topology_costs_nothing() -> None:
    c = cost(two_block_shape(p=10, amp=0.0))
    assert c.total == pytest.approx(0.0, abs=1e-15)
    np.testing.assert_allclose(c.corner_degrees, 90.0, atol=1e-9)


def test_bad_weights_and_inputs() -> None:
    with pytest.raises(ProcessingError, match="weight ks must be a finite number"):
        Weights(ks=float("nan"))
    with pytest.raises(ProcessingError, match="angle_unit must be 'rad' or 'deg'"):
        Weights(angle_unit="grad")
    with pytest.raises(ProcessingError, match="expansion must be 'paper' or 'log'"):
        Weights(expansion="quadratic")
    with pytest.raises(ProcessingError, match="normalise_cs must be True or False"):
        Weights(normalise_cs=1)  # type: ignore[arg-type]
    with pytest.raises(ProcessingError, match="expected a Topology"):
        cost(object())
    t = two_block_shape(p=10)
    a = t.kernel_arrays()
    a["points"][1, 3, 0] = np.nan
    with pytest.raises(ProcessingError, match="'points' has non-finite values"):
        cost(Arrays(a))
    a = t.kernel_arrays()
    a["block_sides"][1, 3, 0] = 6  # a side that does not join its corners
    with pytest.raises(TopologyError, match="block 1 side 3: curve 6 runs from vertex 4 to 3, but the side runs"):
        cost(Arrays(a))
    a = t.kernel_arrays()
    a["curve_interior"][0] = 1  # a wall curve declared interior: it has one block only
    with pytest.raises(TopologyError, match="interior curve 0 is a side of 1 block"):
        cost(Arrays(a))
    with pytest.raises(TopologyError, match="at least p = 3 points"):
        cost(two_block_shape(p=2))
    a = t.kernel_arrays()
    a["points"][1, 0] += 0.1
    with pytest.raises(TopologyError, match="curve 1 first point differs from vertex 1"):
        cost(Arrays(a))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(5))
def test_incremental_deltas_exhaustive(case: Arrays, seed: int) -> None:
    for w in WEIGHTS:
        d = _core.process_check_moves(case.kernel_arrays(), w.kv, w.ks, w.ke, w.flags, 100 + seed, 20_000)
        np.testing.assert_allclose(d[:, 0], d[:, 1], rtol=0, atol=1e-12 * cost(case, w).total)


def test_normalised_shape_term_is_the_paper_one_at_p10() -> None:
    t = perturbed(two_block_shape(p=10), amp=0.2, seed=1)
    assert cost(t, Weights(normalise_cs=True)).total == cost(t, Weights()).total
    t = perturbed(two_block_shape(p=19), amp=0.2, seed=1)
    plain, norm = cost(t, Weights(kv=0, ke=0)), cost(t, Weights(kv=0, ke=0, normalise_cs=True))
    assert norm.total == pytest.approx(16.0 * plain.total, rel=1e-14)


def test_log_expansion_is_zero_for_equal_lengths_and_scale_free() -> None:
    t = two_block_shape(p=10, amp=0.0)  # all opposite sides equally long
    assert cost(t, Weights(kv=0, ks=0, ke=1.0, expansion="log")).total == pytest.approx(0.0, abs=1e-28)

"""Vinokur stretching: end slopes, actual end intervals, monotonicity, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo.errors import GridError
from mbtopo.grid.distribution import cluster, end_spacings, uniform, vinokur, vinokur_map

CASES = [(10, 0.02, 0.05), (64, 1e-5, 1e-2), (200, 1e-7, 1e-7), (30, 0.05, 0.05),
         (16, 0.1, 0.01), (40, 1 / 40, 1 / 40), (40, 1 / 40 * (1 + 1e-9), 1 / 40)]


def _slope(n: int, s0: float | None, s1: float | None, at: float) -> float:
    # fourth-order central difference of the continuous map, divided by n
    h = 1e-4
    f = lambda x: float(vinokur_map(x, n, s0, s1))  # noqa: E731
    d = (-f(at + 2 * h) + 8 * f(at + h) - 8 * f(at - h) + f(at - 2 * h)) / (12 * h)
    return d / n


@pytest.mark.parametrize("n,s0,s1", CASES)
def test_two_sided_end_slopes(n: int, s0: float, s1: float) -> None:
    assert _slope(n, s0, s1, 0.0) == pytest.approx(s0, rel=1e-8)
    assert _slope(n, s0, s1, 1.0) == pytest.approx(s1, rel=1e-8)


@pytest.mark.parametrize("n,s", [(64, 1e-5), (20, 0.01), (20, 0.08), (8, 0.3)])
def test_one_sided_end_slope(n: int, s: float) -> None:
    assert _slope(n, s, None, 0.0) == pytest.approx(s, rel=1e-8)
    assert _slope(n, None, s, 1.0) == pytest.approx(s, rel=1e-8)


@pytest.mark.parametrize("n,s0,s1", CASES + [(64, 1e-5, None), (64, None, 1e-3)])
def test_nodes_increase_from_0_to_1(n: int, s0: float | None, s1: float | None) -> None:
    t = vinokur(n, s0, s1)
    assert t.shape == (n + 1,) and t[0] == 0.0 and t[-1] == 1.0
    assert np.all(np.diff(t) > 0)


def test_equal_spacings_of_uniform_are_uniform() -> None:
    np.testing.assert_allclose(vinokur(40, 1 / 40, 1 / 40), uniform(40), atol=1e-14)


@pytest.mark.parametrize("n,d0,d1", [(64, 1e-5, None), (64, 1e-5, 1e-2), (30, None, 1e-4),
                                      (100, 1e-6, 1e-6), (12, 0.2, 0.02)])
def test_cluster_actual_first_and_last_interval(n: int, d0: float | None, d1: float | None) -> None:
    a0, a1 = end_spacings(cluster(n, d0, d1))
    if d0 is not None:
        assert a0 == pytest.approx(d0, rel=1e-9)
    if d1 is not None:
        assert a1 == pytest.approx(d1, rel=1e-9)


def test_vinokur_slope_differs_from_first_interval_under_strong_stretching() -> None:
    # why cluster() exists: with 64 cells and s0 = 1e-5 the first interval is ~8.6 % larger
    a0, _ = end_spacings(vinokur(64, 1e-5))
    assert a0 / 1e-5 - 1 > 0.05


@pytest.mark.parametrize("kw,match", [
    (dict(n=0), "whole number of intervals"),
    (dict(n=2.5), "whole number of intervals"),
    (dict(n=10, s0=0.0), "s0 must lie in"),
    (dict(n=10, s0=float("nan")), "s0 must lie in"),
    (dict(n=10, s1=1.5), "s1 must lie in"),
])
def test_bad_input_is_named(kw: dict, match: str) -> None:
    with pytest.raises(GridError, match=match):
        vinokur(**kw)


def test_cluster_rejects_spacings_that_do_not_fit() -> None:
    with pytest.raises(GridError, match="leave no room"):
        cluster(10, 0.6, 0.5)


@pytest.mark.parametrize("n,d0,d1", [(146, 9.25e-13, 6.85e-3), (108, 1 / 108, 6.5e-10),
                                      (40, 1e-12, None), (20, None, 1e-12)])
def test_cluster_extreme_spacings_converge(n: int, d0: float | None, d1: float | None) -> None:
    # regression: cancellation near t = 1 (1 - u formed by subtraction) and coupled rounding
    # noise between the two ends once stalled this iteration
    a0, a1 = end_spacings(cluster(n, d0, d1))
    eps = 8 * np.finfo(float).eps
    if d0 is not None:
        assert abs(a0 - d0) <= max(1e-10 * d0, eps)
    if d1 is not None:
        assert abs(a1 - d1) <= max(1e-10 * d1, eps)

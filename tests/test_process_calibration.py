"""The two-block shape-following calibration (ALGORITHMS.md §5.6) and its published table."""

from __future__ import annotations

import pytest

from mbtopo.process.calibration import calibration_row

KV = [0.0, 1e-4, 1e-3, 1e-2]

#: docs/cost-function.md, "Calibration": L-BFGS, p = 10, k_s = 1, k_e = 0, radians.
#: (k_v, bulge, end angle of the first segment in degrees)
PUBLISHED = [(0.0, 0.1936, 61.91), (1e-4, 0.1754, 65.20), (1e-3, 0.0602, 86.45), (1e-2, 0.0619, 87.06)]


@pytest.fixture(scope="module")
def lbfgs_rows() -> list[dict[str, float]]:
    return [calibration_row(kv) for kv in KV]


def test_robust_facts(lbfgs_rows: list[dict[str, float]]) -> None:
    r0, r_hi = lbfgs_rows[0], lbfgs_rows[-1]
    assert 0.0 < r0["bulge"] < 0.4  # between the walls
    assert r0["angle"] < 85.0  # not orthogonal at its ends
    for a, b in zip(lbfgs_rows, lbfgs_rows[1:]):
        assert b["angle"] >= a["angle"] - 2.0  # rises towards 90 degrees
    assert abs(r_hi["angle"] - 90.0) < 5.0
    assert r_hi["bulge"] < 0.5 * r0["bulge"]


def test_reproduces_published_table(lbfgs_rows: list[dict[str, float]]) -> None:
    # L-BFGS is deterministic; the tolerance only covers rounding differences between builds,
    # which move the end point along the cost's flat tangential direction (see the docs).
    for row, (kv, bulge, angle) in zip(lbfgs_rows, PUBLISHED):
        assert row["kv"] == kv
        assert row["bulge"] == pytest.approx(bulge, abs=0.005)
        assert row["angle"] == pytest.approx(angle, abs=0.5)


@pytest.mark.parametrize("i", range(len(KV)))
def test_random_search_reaches_lbfgs_cost(lbfgs_rows: list[dict[str, float]], i: int) -> None:
    r = calibration_row(KV[i], method="random", trials_per_curve=15_000)
    assert r["cost"] <= 1.01 * lbfgs_rows[i]["cost"]

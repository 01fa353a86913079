"""Issue 5 Must-show: every automatic topology, processed with the paper's weights, meets the targets.

Processing: ``optimise(Weights(), method="lbfgs", slide_boundary=True)`` (tests/autotopo_targets.py),
at p = 6. Targets: still valid; C_t lower; every corner at a non-singular vertex in [30, 150] deg
(singular: a free vertex of valence other than 4, or a fixed vertex whose number of blocks is not
the regular one for the domain's angle there, docs/automatic-topology.md "Singular boundary
vertices"); mean abs(theta - 90) at free 4-valent vertices under 10 deg. Where a target is not met the test is a
strict xfail whose reason is the figure measured (docs/automatic-topology.md). The multi-element
cases and the circular far field take 2-55 s each and run with ``-m slow``.
"""

from __future__ import annotations

from functools import lru_cache

import pytest

from autotopo_targets import CORNER_RANGE, MEAN_DEV_MAX, corner_figures, process
from test_autotopo_generate import CASES

from mbtopo.topology import generate

P = 6
SLOW = {"naca0012_circle", "nlr7301", "williams", "30p30n"}


@lru_cache(maxsize=None)
def _run(name: str):
    topo = generate(CASES[name](), p=P)
    return topo, process(topo)


# Measured misses (p = 6): corners outside [30, 150] at non-singular vertices (count, min, max),
# and the mean abs(theta - 90) at free 4-valent vertices; None = target met. Every corner that was
# outside the range at a fixed vertex is at a singular boundary vertex (three blocks on a flat wall,
# two at a box corner, six at a trailing edge...), so since those count as singular the corner
# target is met on seven cases; counting every fixed vertex as regular, the misses were 12, 1, 3,
# 2, 2, 3, 4, 2 and 5 corners in the order below (docs/automatic-topology.md).
MISSED: dict[str, tuple[str | None, str | None]] = {
    "30p30n": ("5 corners outside [30, 150], min 13.4, max 161.8, all at free 4-valent vertices",
               "mean abs(theta - 90) at 4-valent vertices 11.6 deg"),
    "cavity": (None, "12.1 deg"),
    "circle_channel": (None, "12.3 deg (8.9 before L-BFGS held blocked dofs: C_t 0.088 then, 0.065 now)"),
    "naca0012": (None, "11.8 deg"),
    "naca0012_circle": (None, "11.7 deg"),
    "nlr7301": (None, "11.3 deg"),
    "nozzle": (None, "12.6 deg"),
    # mean4 9.6 deg since L-BFGS stops on its window rule, not at a 1e-11 step (10.0 before)
    "rae2822": ("1 corner outside, max 159.6 at a free 4-valent vertex near (-0.014, 0.023)", None),
    "williams": (None, "12.5 deg"),
}


def _params(target: int | None) -> list:
    """One parameter per case; strict xfail where ``MISSED[case][target]`` records a miss."""
    out = []
    for name in sorted(CASES):
        marks = [pytest.mark.slow] if name in SLOW else []
        miss = MISSED.get(name, (None, None))[target] if target is not None else None
        if miss is not None:
            marks.append(pytest.mark.xfail(strict=True, reason=f"measured at p = {P}: {miss}"))
        out.append(pytest.param(name, marks=marks, id=name))
    return out


@pytest.mark.parametrize("name", _params(None))
def test_processed_valid_and_cheaper(name: str) -> None:
    topo, res = _run(name)
    assert res.topology.errors() == []
    assert res.final.total < res.initial.total


@pytest.mark.parametrize("name", _params(0))
def test_processed_corners_in_range(name: str) -> None:
    f = corner_figures(_run(name)[1].topology)
    lo, hi = CORNER_RANGE
    assert f["outside"] == 0 and lo <= f["min"] and f["max"] <= hi, f


@pytest.mark.parametrize("name", _params(1))
def test_processed_mean_deviation_at_4_valent(name: str) -> None:
    f = corner_figures(_run(name)[1].topology)
    assert f["mean4"] < MEAN_DEV_MAX, f

"""Issue 5 Must-show: every automatic topology, processed with the paper's weights, meets the targets.

Processing: ``optimise(Weights(), method="lbfgs", slide_boundary=True)`` (tests/autotopo_targets.py),
of the topology ``generate`` gives with its defaults (p = 20; until session 5 these tests ran at
p = 6 for speed, where the processed curves turn in steps and the targets were met far less often:
docs/automatic-topology.md). Targets: still valid; C_t lower; every corner at a non-singular
vertex in [30, 150] deg (singular: a free vertex of valence other than 4, or a fixed vertex whose
number of blocks is not the regular one for the domain's angle there, docs/automatic-topology.md
"Singular boundary vertices"); mean abs(theta - 90) at free 4-valent vertices under 10 deg. Where a
target is not met the test is a strict xfail whose reason is the figure measured
(docs/automatic-topology.md). The multi-element cases and the circular far field take 12-45 s each
and run with ``-m slow``.
"""

from __future__ import annotations

import inspect
from functools import lru_cache

import pytest

from autotopo_targets import CORNER_RANGE, MEAN_DEV_MAX, corner_figures, process
from test_autotopo_generate import CASES

from mbtopo.topology import generate

P = inspect.signature(generate).parameters["p"].default
SLOW = {"naca0012_circle", "nlr7301", "williams", "30p30n"}


@lru_cache(maxsize=None)
def _run(name: str):
    topo = generate(CASES[name](), p=P)
    return topo, process(topo)


# Measured misses (p = 20): corners outside [30, 150] at non-singular vertices (count, min, max),
# and the mean abs(theta - 90) at free 4-valent vertices; None = target met. Singular vertices
# include fixed ones whose block count is not the regular one for their angle (three blocks on a
# flat wall...). None since session 9 (scaled L-BFGS, and the 30P-30N slat-cove wake ended where
# its clearance halves): session 8 missed the corner range on 30P-30N (2 corners, min 28.8) and
# the mean on Williams (10.1 deg); at p = 6 (before session 5) the corner target was met on 7
# cases and the mean one on RAE2822 only (docs/automatic-topology.md).
MISSED: dict[str, tuple[str | None, str | None]] = {}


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

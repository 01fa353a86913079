"""Interval assignment on the hand-made topologies: equal counts on opposite sides, conflicts."""

from __future__ import annotations

import pytest

from mbtopo.errors import TopologyError
from mbtopo.grid.intervals import assign_intervals, curve_lengths, total_cells
from mbtopo.topology import Topology
from mbtopo.topology.examples import c3_naca0012, o8_naca0012, two_block_shape

EXAMPLES = {"two_block": lambda: two_block_shape(p=8), "o8": lambda: o8_naca0012(p=8),
            "c3": lambda: c3_naca0012(p=8, lean_deg=10.0)}


def _opposite_equal(t: Topology, n) -> bool:  # type: ignore[no-untyped-def]
    return all(n[t.block_sides(b)[s][0]] == n[t.block_sides(b)[s + 2][0]]
               for b in range(t.n_blocks) for s in (0, 1))


@pytest.mark.parametrize("name", EXAMPLES)
def test_opposite_sides_match_and_budget_kept(name: str) -> None:
    t = EXAMPLES[name]()
    for budget in (500, 5000, 40000):
        n = assign_intervals(t, max_cells=budget)
        assert _opposite_equal(t, n)
        cells = total_cells(t, n)
        assert cells <= budget
        assert cells > 0.6 * budget  # the search gets close to the budget


@pytest.mark.parametrize("name", EXAMPLES)
def test_spacing_gives_ceil_of_longest_curve(name: str) -> None:
    t = EXAMPLES[name]()
    L = curve_lengths(t)
    n = assign_intervals(t, spacing=0.05)
    assert _opposite_equal(t, n)
    assert all((L[c] / n[c] <= 0.05 * (1 + 1e-9)) or n[c] == 2 for c in range(t.n_curves))


def test_hard_count_fixes_its_class() -> None:
    t = o8_naca0012(p=8)
    wall = next(c for c in range(t.n_curves) if t.curve_loop(c) and t.curve_loop(c)[0] == 1)
    n = assign_intervals(t, max_cells=4000, counts={wall: 37})
    assert n[wall] == 37 and _opposite_equal(t, n)


def test_conflicting_hard_counts_name_both_curves() -> None:
    t = c3_naca0012(p=8)
    c_a, c_b = t.block_sides(0)[0][0], t.block_sides(0)[2][0]  # opposite sides of the C-block
    with pytest.raises(TopologyError, match=rf"curve {c_a} was given 40 and curve {c_b} 41"):
        assign_intervals(t, max_cells=4000, counts={c_a: 40, c_b: 41})


@pytest.mark.parametrize("kw,match", [
    (dict(), "exactly one of spacing= and max_cells="),
    (dict(spacing=0.1, max_cells=10), "exactly one of"),
    (dict(spacing=-1.0), "spacing must be a positive length"),
    (dict(max_cells=3), "below the .* cells that the hard counts and n_min=2 already need"),
    (dict(max_cells=100, counts={99: 4}), "curve 99, but the topology has curves 0..6"),
    (dict(max_cells=100, counts={0: 0}), "curve 0 must be a whole number >= 1"),
])
def test_bad_requests(kw: dict, match: str) -> None:
    with pytest.raises(TopologyError, match=match):
        assign_intervals(two_block_shape(p=5), **kw)

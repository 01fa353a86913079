"""Loop intersection tests and domain validation: known answers, invariance, speed."""

from __future__ import annotations

import time

import numpy as np
import pytest

from mbtopo.errors import InvalidGeometryError
from mbtopo.geometry import Domain, Loop, box, circle, find_intersections, naca, validate_loops
from mbtopo.geometry.validate import point_in_loop


def _rot(p: np.ndarray, deg: float) -> np.ndarray:
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    return p @ np.array([[c, s], [-s, c]])


SQUARE = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)


def test_bow_tie_crossing_point() -> None:
    bow = np.array([[0, 0], [2, 1], [2, 0], [0, 1]], dtype=float)
    (x,) = find_intersections([bow])
    assert (x.seg_a, x.seg_b, x.proper) == (0, 2, True)
    assert x.point == pytest.approx((1.0, 0.5), abs=1e-15)


@pytest.mark.parametrize("deg", [0.0, 17.0, 90.0, 233.0])
@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e4])
@pytest.mark.parametrize("shift", [0, 1, 5])
def test_crossing_is_invariant(deg: float, scale: float, shift: int) -> None:
    # A 7-point loop whose segment 1 crosses segment 4 at a known point.
    p = np.array([[0, 0], [4, 0], [1, 2], [0, 3], [3, 3], [3.5, -1], [0.5, -1]], dtype=float)
    ref = find_intersections([p])
    assert len(ref) == 2
    q = np.roll(_rot(p, deg) * scale + np.array([1e3, -7.0]) * scale, shift, axis=0)
    got = find_intersections([q])
    assert len(got) == len(ref)
    want = sorted((_rot(np.array([r.point]), deg)[0] * scale + np.array([1e3, -7.0]) * scale).tolist() for r in ref)
    assert np.allclose(sorted(list(g.point) for g in got), want, rtol=0, atol=1e-12 * scale * 1e3)
    # np.roll by `shift` turns old segment k into new segment k + shift.
    moved = sorted(tuple(sorted(((r.seg_a + shift) % 7, (r.seg_b + shift) % 7))) for r in ref)
    assert sorted((g.seg_a, g.seg_b) for g in got) == moved


def test_touching_vertex_and_t_junction_and_collinear_overlap() -> None:
    a = SQUARE
    touch_corner = SQUARE + [1, 1]
    t_junction = np.array([[1, 0.5], [2, 0], [2, 1]], dtype=float)
    collinear = SQUARE + [1, 0.25]
    for other in (touch_corner, t_junction, collinear):
        hits = find_intersections([a, other])
        assert hits and all(not h.proper for h in hits if h.loop_a != h.loop_b)
        assert any(h.loop_a == 0 and h.loop_b == 1 for h in hits)
    apart = SQUARE + [1 + 1e-6, 0]
    assert find_intersections([a, apart]) == []


def test_fold_back_of_neighbouring_segments_is_reported() -> None:
    spike = np.array([[0, 0], [2, 0], [1, 0], [1, 1]], dtype=float)  # goes to (2, 0) and back
    hits = find_intersections([spike])
    assert hits and not hits[0].proper


def test_point_in_loop() -> None:
    lp = naca("2412", 50)
    assert point_in_loop([[0.3, 0.02], [0.3, 0.5], [-0.1, 0.0], [1.1, 0.0]], lp).tolist() == [True, False, False, False]


def test_valid_three_element_domain_passes() -> None:
    main = naca("2412", 80, name="main")
    flap = naca("0012", 40, chord=0.3, name="flap").transformed(angle_deg=-20, offset=(0.95, -0.08))
    dom = Domain(box(20).build([main, flap]), [main, flap])
    assert [lp.name for lp in dom.loops] == ["farfield", "main", "flap"]


def test_element_inside_another_is_an_overlap() -> None:
    big = Loop("big", SQUARE * 10)
    small = Loop("small", SQUARE + 4)
    with pytest.raises(InvalidGeometryError, match=r"elements 'small' and 'big' overlap: 'small' lies inside 'big'"):
        validate_loops(None, [big, small])


def test_self_intersection_message_names_loop_segments_and_point() -> None:
    p = np.array([[0, 0], [2, 1], [2, 0], [0, 1.5]], dtype=float)
    with pytest.raises(InvalidGeometryError, match=r"loop 'bow' intersects itself at \(1\.\d+, 0\.\d+\): segment 0 "
                       r"\(points 0-1\) crosses segment 2 \(points 2-3\)"):
        validate_loops(None, [Loop("bow", p)])


def test_far_field_self_intersection_is_named() -> None:
    ff = Loop("farfield", np.array([[-5, -5], [5, -5], [5, 5], [6, -6], [-5, 5]], dtype=float), kind="outer")
    with pytest.raises(InvalidGeometryError, match=r"far-field loop 'farfield' intersects itself"):
        validate_loops(ff, [Loop("e", SQUARE)])


def test_nearly_touching_within_tolerance_is_touching() -> None:
    a = Loop("a", SQUARE)
    b = Loop("b", SQUARE + [1 + 1e-12, 0])
    with pytest.raises(InvalidGeometryError, match=r"elements 'a' and 'b' touch"):
        validate_loops(None, [a, b])
    validate_loops(None, [a, Loop("b", SQUARE + [1 + 1e-8, 0])])  # 1e-8 apart: flow between


def test_twenty_thousand_segments_validate_fast() -> None:
    main = naca("2412", 10_001, name="main")  # 20,000 points
    assert len(main) == 20_000
    flap = naca("0012", 2_000, chord=0.3, name="flap").transformed(angle_deg=-20, offset=(0.95, -0.08))
    for ff in (box(20), circle(20)):
        outer = ff.build([main, flap])
        t0 = time.perf_counter()
        validate_loops(outer, [main, flap])
        dt = time.perf_counter() - t0
        assert dt < 1.0, f"{ff}: {dt:.3f} s"
    # And a crossing in a 20,000-point loop is found and located.
    pts = main.points.copy()
    k = int(np.argmax(pts[:, 1]))
    pts[k, 1] = -0.5  # pull the highest upper-surface point down through the lower surface
    hits = find_intersections([pts])
    assert len(hits) == 2 and all(h.proper and {h.seg_a, h.seg_b} & {k - 1, k} for h in hits)


def _cross2(u: np.ndarray, v: np.ndarray) -> float:
    return float(u[0] * v[1] - u[1] * v[0])


def test_random_segment_pairs_against_brute_force() -> None:
    rng = np.random.default_rng(5)
    for _ in range(200):
        p = rng.random((12, 2))
        hits = {(h.seg_a, h.seg_b) for h in find_intersections([p])}
        segs = np.stack([p, np.roll(p, -1, axis=0)], axis=1)
        brute = set()
        for i in range(12):
            for j in range(i + 2, 12):
                if i == 0 and j == 11:
                    continue
                a, b = segs[i]
                c, d = segs[j]
                o = [_cross2(b - a, c - a), _cross2(b - a, d - a), _cross2(d - c, a - c), _cross2(d - c, b - c)]
                if o[0] * o[1] < 0 and o[2] * o[3] < 0:
                    brute.add((i, j))
        assert brute <= hits


def test_hopelessly_tangled_loop_fails_fast() -> None:
    # A {n/k} star polygon: every one of its 20,001 edges passes near the centre and crosses
    # thousands of others (~1e8 crossings in all). It must be rejected quickly, not exhaust memory.
    n = 20_001
    t = 2 * np.pi * (np.arange(n) * 10_000 % n) / n
    star = np.column_stack([np.cos(t), np.sin(t)])
    t0 = time.perf_counter()
    hits = find_intersections([star])
    assert len(hits) >= 10_000 and all(h.proper for h in hits[:100])
    with pytest.raises(InvalidGeometryError, match=r"loop 'star' intersects itself at .* more such places"):
        validate_loops(None, [Loop("star", star)])
    # A hang guard, not a benchmark: the batched search takes about 0.7 s here; an exhaustive
    # pairing of the ~1e8 crossings would take hours.
    assert time.perf_counter() - t0 < 120.0

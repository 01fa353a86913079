"""The local untangler (mbtopo.grid.untangle): folded cells opened by moving nodes together,
fixed nodes untouched, anchored nodes kept at their distance."""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo.grid.untangle import _penalty, untangle_nodes


def _patch(n: int, jitter: float, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An n x n cell patch of the unit square, interior nodes moved by up to ``jitter`` cells."""
    x, y = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1), indexing="ij")
    xy = np.column_stack([x.ravel(), y.ravel()])
    ids = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    cells = np.stack([ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:]], -1).reshape(-1, 4)
    fixed = np.ones(len(xy), bool)
    fixed[ids[1:-1, 1:-1].ravel()] = False
    rng = np.random.default_rng(seed)
    xy[~fixed] += rng.uniform(-jitter, jitter, size=(int((~fixed).sum()), 2)) / n
    return xy, cells, fixed


def _folded(xy: np.ndarray, cells: np.ndarray) -> int:
    p = xy[cells]
    a = np.roll(p, -1, axis=1) - p
    b = np.roll(p, 1, axis=1) - p
    return int(((a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]).min(axis=1) <= 0).sum())


@pytest.mark.parametrize("seed", range(5))
def test_jittered_patches_are_untangled_and_fixed_nodes_stay(seed: int) -> None:
    xy, cells, fixed = _patch(12, 0.9, seed)
    assert _folded(xy, cells) > 0
    out, left = untangle_nodes(xy, cells, fixed)
    assert left == 0 == _folded(out, cells)
    assert np.array_equal(out[fixed], xy[fixed])


def test_anchored_nodes_keep_their_distance() -> None:
    n = 12
    xy, cells, fixed = _patch(n, 0.9, 7)
    ids = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    anchor = np.full(len(xy), -1)
    anchor[ids[1:-1, 1]] = ids[1:-1, 0]  # the first layer above the bottom side
    r0 = np.hypot(*(xy[ids[1:-1, 1]] - xy[ids[1:-1, 0]]).T)
    out, left = untangle_nodes(xy, cells, fixed, anchor)
    assert left == 0
    r1 = np.hypot(*(out[ids[1:-1, 1]] - out[ids[1:-1, 0]]).T)
    assert np.allclose(r1, r0, rtol=1e-12, atol=0)


def test_a_valid_mesh_is_returned_unchanged() -> None:
    xy, cells, fixed = _patch(6, 0.2, 0)
    assert _folded(xy, cells) == 0
    out, left = untangle_nodes(xy, cells, fixed)
    assert left == 0 and np.array_equal(out, xy)


def test_penalty_gradient_matches_central_differences() -> None:
    rng = np.random.default_rng(3)
    p = rng.normal(size=(6, 4, 2))
    ref = np.full((6, 4), 0.7)
    f, g = _penalty(p, 0.5, ref)
    assert f > 0
    h = 1e-6
    num = np.zeros_like(p)
    for idx in np.ndindex(p.shape):
        q = p.copy()
        q[idx] += h
        fp = _penalty(q, 0.5, ref)[0]
        q[idx] -= 2 * h
        num[idx] = (fp - _penalty(q, 0.5, ref)[0]) / (2 * h)
    assert np.allclose(g, num, rtol=1e-6, atol=1e-7)


def test_bad_input_is_a_grid_error_naming_it() -> None:
    from mbtopo.errors import GridError

    xy, cells, fixed = _patch(3, 0.0, 0)
    with pytest.raises(GridError, match=r"finite \(n, 2\) node coordinates, got shape \(16, 3\)"):
        untangle_nodes(np.hstack([xy, xy[:, :1]]), cells, fixed)
    bad = xy.copy()
    bad[5, 0] = np.nan
    with pytest.raises(GridError, match="finite"):
        untangle_nodes(bad, cells, fixed)
    with pytest.raises(GridError, match=r"node ids in 0\.\.15"):
        untangle_nodes(xy, cells + 1, fixed)
    with pytest.raises(GridError, match=r"one entry per node \(16\)"):
        untangle_nodes(xy, cells, fixed[:-1])
    with pytest.raises(GridError, match=r"one entry per node \(16\)"):
        untangle_nodes(xy, cells, fixed, np.full(3, -1))

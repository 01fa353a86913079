"""Valence clean-up of the automatic block layout (mbtopo.topology.generate.cleanup).

Exact small layouts: a grid spoilt by one inverse operation (a vertex split into a diamond, a
doublet, a swapped edge) must come back to the grid; a layout where the operation would not
lower the irregularity (a picture frame) or would move protected vertices must stay as it is.
Then, on generated cases, the clean-up keeps walls, wakes and far field and lowers the block and
singular-vertex counts.
"""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo.errors import TopologyError
from mbtopo.topology import generate
from mbtopo.topology.generate.cleanup import cleanup_layout
from mbtopo.topology.generate.wake import cast_wakes
from mbtopo.topology.generate.report import singular_vertices
from mbtopo.topology.generate.smooth import smooth_vertices

from test_autotopo_generate import CASES


def _grid(n: int) -> tuple[np.ndarray, list[list[int]]]:
    """(n + 1) x (n + 1) unit grid: vertices (id = i + (n + 1) j) and CCW blocks."""
    m = n + 1
    xy = np.array([[i, j] for j in range(m) for i in range(m)], dtype=float)
    blocks = [[i + m * j, i + 1 + m * j, i + 1 + m * (j + 1), i + m * (j + 1)] for j in range(n) for i in range(n)]
    return xy, blocks


def _as_sets(xy: np.ndarray, blocks: np.ndarray) -> set[frozenset[tuple[float, float]]]:
    """Blocks as sets of rounded corner coordinates (independent of vertex numbering)."""
    return {frozenset((round(float(x), 9), round(float(y), 9)) for x, y in xy[q]) for q in blocks}


def _by_old_ids(blocks: np.ndarray, renum: np.ndarray) -> set[frozenset[int]]:
    """Blocks as sets of the vertex ids they had before the clean-up."""
    old = {int(n): o for o, n in enumerate(renum) if n >= 0}
    return {frozenset(old[int(v)] for v in q) for q in blocks}


def _valences(blocks: np.ndarray) -> dict[int, int]:
    nb: dict[int, set[int]] = {}
    for q in blocks:
        for k in range(4):
            nb.setdefault(int(q[k]), set()).update((int(q[k - 1]), int(q[(k + 1) % 4])))
    return {v: len(s) for v, s in nb.items()}


def _diamond_grid() -> tuple[np.ndarray, np.ndarray, list[int]]:
    """4 x 4 grid whose centre vertex (2, 2) is split into a diamond between (1.7, 2) and (2.3, 2).

    The diamond's other corners (2, 1) and (2, 3) are then 5-valent, its two new vertices
    3-valent: collapsing it gives back the grid (irregularity 4 -> 0).
    """
    xy, blocks = _grid(4)
    m = 5
    centre = 2 + m * 2
    a, c = len(xy), len(xy) + 1
    xy = np.vstack([xy, [[1.7, 2.0], [2.3, 2.0]]])
    out = []
    for q in blocks:
        if centre in q:
            left = min(xy[v][0] for v in q) < 2.0
            q = [(a if left else c) if v == centre else v for v in q]
        out.append(q)
    out.append([2 + m * 1, c, 2 + m * 3, a])  # the diamond, CCW: below, right, above, left
    used = sorted({v for q in out for v in q})
    new = {v: k for k, v in enumerate(used)}
    return xy[used], np.array([[new[v] for v in q] for q in out]), [new[a], new[c]]


def test_diamond_is_collapsed_back_to_the_grid() -> None:
    xy, blocks, _ = _diamond_grid()
    assert len(blocks) == 17 and sorted(_valences(blocks).values()).count(3) > 0
    v, b, renum = cleanup_layout(xy, blocks, set())
    g, gb = _grid(4)
    assert len(b) == 16 and len(v) == 25
    assert _as_sets(v, b) == _as_sets(g, np.array(gb))
    assert (renum >= 0).sum() == 25


@pytest.mark.parametrize("angle, scale, shift", [(0.5, 3.0, (10.0, -4.0)), (2.0, 1e-3, (0.0, 0.0))])
def test_diamond_collapse_is_invariant_under_similarity(angle: float, scale: float, shift: tuple[float, float]) -> None:
    xy, blocks, _ = _diamond_grid()
    rot = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    moved = scale * xy @ rot.T + np.array(shift)
    v0, b0, _ = cleanup_layout(xy, blocks, set())
    v1, b1, _ = cleanup_layout(moved, blocks, set())
    assert b0.tolist() == b1.tolist()
    np.testing.assert_allclose(v1, scale * v0 @ rot.T + np.array(shift), atol=1e-9 * max(scale, 1.0))


def test_protected_diamond_is_kept() -> None:
    xy, blocks, (a, c) = _diamond_grid()
    v, b, renum = cleanup_layout(xy, blocks, {a, c})
    assert _by_old_ids(b, renum) == {frozenset(int(x) for x in q) for q in blocks}
    np.testing.assert_array_equal(v[renum[[a, c]]], xy[[a, c]])


def test_picture_frame_is_kept() -> None:
    """A square cut into an inner quad and four trapezoids: collapsing the inner quad would turn
    two 3-valent corners into one 4-valent vertex but make the other two corners 2-valent
    (irregularity 4 -> 4, squares 4 -> 8), and no swap lowers it either: nothing happens."""
    xy = np.array([[0, 0], [3, 0], [3, 3], [0, 3], [1, 1], [2, 1], [2, 2], [1, 2]], dtype=float)
    blocks = np.array([[4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]])
    v, b, renum = cleanup_layout(xy, blocks, set())
    assert renum.tolist() == list(range(8))
    assert b.tolist() == blocks.tolist()
    np.testing.assert_array_equal(v, xy)


def test_doublet_is_removed() -> None:
    """The centre block of a 3 x 3 grid cut in two through a 2-valent vertex: merged back."""
    xy, blocks = _grid(3)
    v = len(xy)
    xy = np.vstack([xy, [[1.6, 1.4]]])
    lo, hi = 1 + 4 * 1, 2 + 4 * 2  # (1, 1) and (2, 2)
    blocks = [q for q in blocks if q != [5, 6, 10, 9]] + [[v, lo, 6, hi], [v, hi, 9, lo]]
    out_v, out_b, renum = cleanup_layout(xy, np.array(blocks), set())
    g, gb = _grid(3)
    assert renum[v] == -1
    assert _as_sets(out_v, out_b) == _as_sets(g, np.array(gb))


def test_swapped_edge_is_swapped_back() -> None:
    """Two blocks of a 4 x 4 grid re-split along the other diagonal of their hexagon: the ends
    of the new edge are 5-valent and the two hexagon corners 3-valent; one swap restores the grid."""
    xy, blocks = _grid(4)
    m = 5
    p, q_ = 2 + m * 1, 2 + m * 2  # the shared edge (2, 1)-(2, 2), moved apart so both splits are convex
    xy[p] = [2.0, 0.8]
    xy[q_] = [2.0, 2.2]
    h = [1 + m * 1, p, 3 + m * 1, 3 + m * 2, q_, 1 + m * 2]  # hexagon CCW
    old = [[1 + m * 1, p, q_, 1 + m * 2], [p, 3 + m * 1, 3 + m * 2, q_]]
    assert all(b in blocks for b in old)
    bad = [[h[0], h[1], h[2], h[3]], [h[3], h[4], h[5], h[0]]]
    spoilt = np.array([b for b in blocks if b not in old] + bad)
    assert _valences(spoilt)[h[0]] == 5 and _valences(spoilt)[p] == 3
    v, b, renum = cleanup_layout(xy, spoilt, set())
    assert _by_old_ids(b, renum) == {frozenset(q) for q in blocks}


@pytest.mark.parametrize("method", ["laplacian", "angle", "corners"])
def test_smoothing_restores_a_jittered_grid(method: str) -> None:
    xy, blocks = _grid(6)
    fixed = np.ones(len(xy), dtype=bool)
    inner = [i + 7 * j for j in range(1, 6) for i in range(1, 6)]
    fixed[inner] = False
    jit = xy.copy()
    jit[inner] += np.random.default_rng(3).uniform(-0.25, 0.25, (len(inner), 2))
    out = smooth_vertices(jit, np.array(blocks), fixed, iterations=200)
    assert np.abs(out - xy).max() < 0.05 * np.abs(jit - xy).max()
    np.testing.assert_array_equal(out[fixed], xy[fixed])


def test_corner_smoothing_keeps_a_graded_grid() -> None:
    """A geometrically graded grid has all corners 90 deg: the corner smoothing leaves it (the
    Laplacian one would even the spacing out)."""
    xs = np.concatenate([[0.0], np.cumsum(1.5 ** np.arange(6))])
    xy, blocks = _grid(6)
    xy = np.column_stack([xs[xy[:, 0].astype(int)], xs[xy[:, 1].astype(int)]])
    fixed = np.ones(len(xy), dtype=bool)
    fixed[[i + 7 * j for j in range(1, 6) for i in range(1, 6)]] = False
    np.testing.assert_allclose(smooth_vertices(xy, np.array(blocks), fixed, method="corners"), xy, atol=1e-9)
    assert np.abs(smooth_vertices(xy, np.array(blocks), fixed) - xy).max() > 0.1


@pytest.mark.parametrize("name", ["naca0012", "cavity", "nozzle"])
def test_cleanup_keeps_boundary_and_lowers_counts(name: str) -> None:
    dom = CASES[name]()
    on, off = generate(dom, p=3, cleanup="valence"), generate(dom, p=3, cleanup="none")
    assert on.errors() == []

    def walls(t) -> set:
        return {tuple(np.round(x, 12)) for x in t.vertices[t.vertex_fixed]}

    # walls, far field and features: the same vertices before dissolving (the clean-up never
    # moves or removes them); dissolving then removes line ends, never adds a vertex
    assert walls(generate(dom, p=3, cleanup="valence", dissolve=False)) == walls(generate(dom, p=3, cleanup="none", dissolve=False))
    assert walls(on) <= walls(off) | walls(generate(dom, p=3, cleanup="valence", dissolve=False))
    assert on.n_blocks < off.n_blocks
    assert singular_vertices(on).sum() < singular_vertices(off).sum()


def test_neutral_collapses_give_fewer_blocks() -> None:
    dom = CASES["naca0012"]()
    valence, blocks = generate(dom, p=3, cleanup="valence"), generate(dom, p=3, cleanup="blocks")
    assert blocks.errors() == []
    assert blocks.n_blocks < valence.n_blocks


def test_bad_cleanup_option() -> None:
    with pytest.raises(TopologyError, match="cleanup must be 'valence', 'blocks' or 'none', got 'yes'"):
        generate(CASES["cavity"](), p=3, cleanup="yes")


def test_cleanup_keeps_the_wake_line() -> None:
    """The wake of the NACA0012 (its trailing edge straight downstream to the box) keeps its
    vertices and stays a line of block edges: the clean-up never moves or removes a wake vertex."""
    dom = CASES["naca0012"]()
    (w,) = cast_wakes(dom)
    d = (w.end - w.start) / np.hypot(*(w.end - w.start))

    def on_wake(t) -> set:
        rel = t.vertices - w.start
        off = np.abs(rel[:, 0] * d[1] - rel[:, 1] * d[0])
        along = rel @ d
        pick = (off < 1e-9) & (along > 1e-9)
        return {tuple(np.round(x, 12)) for x in t.vertices[pick]}

    on = generate(dom, p=3, cleanup="valence", dissolve=False)
    off = generate(dom, p=3, cleanup="none", dissolve=False)
    assert len(on_wake(off)) >= 2
    assert on_wake(on) == on_wake(off)

"""Chord pairing, dissolving and smoothing of the automatic topology (quads.chord_split, dissolve, smooth)."""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo.geometry import Domain, Loop, naca
from mbtopo.topology import generate
from mbtopo.topology.generate.quads import chord_split
from mbtopo.topology.report import corner_angles

from autotopo_cases import cavity, circle_in_channel, nozzle


def _strip(n: int) -> tuple[Domain, np.ndarray, list[list[int]]]:
    """A 1 x (n + 2) box: a triangle pair at each end (split by a diagonal), n unit quads between."""
    w = n + 2
    box = Loop("box", [[0, 0], [w, 0], [w, 1], [0, 1]], kind="outer")
    xy = np.array([[x, 0.0] for x in range(w + 1)] + [[x, 1.0] for x in range(w + 1)])
    top = w + 1
    faces = [[0, 1, top]] + [[1, top + 1, top]]  # left square as two triangles
    faces += [[k, k + 1, top + k + 1, top + k] for k in range(1, w - 1)]
    faces += [[w - 1, w, top + w - 1], [w, top + w, top + w - 1]]  # right square as two triangles
    return Domain(box), xy, faces


def _conforming(blocks: np.ndarray) -> bool:
    e = np.sort(np.vstack([blocks[:, [k, (k + 1) % 4]] for k in range(4)]), axis=1)
    _, c = np.unique(e, axis=0, return_counts=True)
    return bool((c <= 2).all())


def test_chord_split_pairs_triangles_through_quads() -> None:
    dom, xy, faces = _strip(3)
    # no wall sides given: the chords end at triangles only
    out = chord_split(dom, xy, np.full(len(xy), -1), np.full(len(xy), np.nan), faces, {})
    assert out is not None
    pts, blocks = out
    assert blocks.shape[1] == 4 and _conforming(blocks)
    # every triangle is now a quad; every quad is either whole or split in two by one chord
    assert len(faces) <= len(blocks) <= 2 * len(faces)
    q = pts[blocks]
    a = np.roll(q, -1, axis=1) - q
    b = np.roll(q, 1, axis=1) - q
    assert ((a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]) > 0).all()  # all CCW and convex


@pytest.mark.parametrize("make", [circle_in_channel, cavity, nozzle,
                                  lambda: Domain.with_farfield([naca("0012", n=60)], "box:5")])
def test_no_reflex_or_flat_corner_on_a_wall(make) -> None:
    # a midpoint alone on a triangle's wall side (a "wall cap") gave a 186 deg corner at the
    # NACA0012 leading edge and a folded 1e-5 grid there; the chord pairing must not make one
    topo = generate(make(), p=4)
    ang = corner_angles(topo)
    fixed = topo.vertex_fixed[topo.blocks]
    assert ang[fixed].max() < 175.0


def test_dissolving_merges_blocks_and_keeps_validity() -> None:
    dom = circle_in_channel()
    kept, merged = generate(dom, p=3, dissolve=False), generate(dom, p=3)
    assert kept.errors() == [] and merged.errors() == []
    assert merged.n_blocks < kept.n_blocks


def _cover(solution: list, cands: list) -> bool:
    """Each triangle the end of exactly one chosen chord, each side crossed at most once."""
    picked = [c for c in cands if c[3] in solution]
    ends = [t for c in picked for t in [c[1]] + ([] if c[2] is None else [c[2]])]
    sides = [e for c in picked for e in c[3]]
    return sorted(ends) == sorted(set(ends)) and len(sides) == len(set(sides))


def test_exact_pairing_finds_what_greedy_misses_and_proves_what_does_not_exist() -> None:
    """Taking the shortest chord 0-1 first leaves triangle 2 nothing (its only chord crosses the
    same side); the exhaustive search pairs all three, by the other chords. Three triangles
    that can only pair with each other (an odd cycle) have no pairing at all."""
    from mbtopo.topology.generate.quads import _exact_match

    s1, s2, s3, s4 = (0, 1), (2, 3), (4, 5), (6, 7)
    cands = [(1, 0, 1, [s1], 0), (2, 1, None, [s2], 1), (2, 2, None, [s1, s4], 0), (3, 0, None, [s3], 2)]
    found = _exact_match([0, 1, 2], cands, 1000)
    assert found is not None and _cover(found, cands)
    assert sorted(map(tuple, found)) == sorted([(s1, s4), (s2,), (s3,)])
    odd = [(1, 0, 1, [s1], 0), (1, 1, 2, [s2], 1), (1, 2, 0, [s3], 2)]
    assert _exact_match([0, 1, 2], odd, 1000) is None
    assert _exact_match([0, 1, 2], cands, 0) is None  # out of steps: None, never a partial pairing


def test_exact_pairing_on_a_real_layout_is_an_exact_cover() -> None:
    """On the NACA0012 layout's triangles (pairable greedily), the exhaustive search also gives
    a valid pairing."""
    import importlib

    q = importlib.import_module("mbtopo.topology.generate.quads")
    seen = {}
    orig = q._match

    def spy(tris, both):
        seen.setdefault("args", (list(tris), list(both)))
        return orig(tris, both)

    q._match = spy
    try:
        generate(Domain.with_farfield([naca("0012", n=60)], "box:5"), p=4)
    finally:
        q._match = orig
    tris, both = seen["args"]
    found = q._exact_match(tris, both, 200_000)
    assert found is not None
    picked = [c for c in both if c[3] in found]
    ends = [t for c in picked for t in [c[1]] + (list(c[2]) if isinstance(c[2], tuple) else [] if c[2] is None else [c[2]])]
    assert sorted(ends) == sorted(tris)
    sides = [e for c in picked for e in c[3]]
    assert len(sides) == len(set(sides))


def test_pair_across_a_smooth_wall_vertex_is_refused() -> None:
    """Two triangles that share the one interior edge of wall vertex 1 (on a wall that bends by
    54 deg over its two edges there): merged, the quad's corner at 1 is 126 deg between the
    chords, within the pairing's 60 deg of 90, but the block corner, measured along the
    wall's tangents, is flat. With the wall edges and the smooth vertex given, the pair is
    refused; at a loop feature (vertex 1 not smooth) it is still merged."""
    from mbtopo.topology.generate.quads import pair_triangles

    xy = np.array([[-0.0431, -0.0851], [-0.0395, -0.1028], [-0.0267, -0.1087], [-0.0296, -0.0957]])
    tri = np.array([[3, 0, 1], [2, 3, 1]])
    walls = {(0, 1), (1, 2)}
    assert pair_triangles(xy, tri, walls) == [[1, 2, 3, 0]]
    assert pair_triangles(xy, tri, walls, walls, smooth={1}) == [[3, 0, 1], [2, 3, 1]]
    assert pair_triangles(xy, tri, walls, walls, smooth={0, 2}) == [[1, 2, 3, 0]]

"""Invariance: the same topology rotated, scaled, translated or relabelled keeps its validity and counts."""

from __future__ import annotations

import re

import numpy as np
import pytest

from mbtopo.geometry import Domain
from mbtopo.topology import Topology, examples
from mbtopo.topology.generate.report import boundary_angles, boundary_singular_vertices
from mbtopo.topology.report import corner_angles, valence_histogram
from mbtopo.topology.validate import block_exact_areas, euler_sums

CASES = {
    "two_block": lambda: examples.two_block_shape(p=10),
    "o8": lambda: examples.o8_naca0012(p=12, n=40),
    "c3": lambda: examples.c3_naca0012(p=16, n=40, lean_deg=17.0),
    "grid": lambda: examples.block_grid(3, 3, p=6, jitter=0.25),
}
TRANSFORMS = [
    {"scale": 1000.0},
    {"scale": 1e-3},
    {"angle_deg": 37.0, "about": (0.3, -0.2)},
    {"offset": (125.0, -40.0)},
    {"offset": (3e6, -1e6)},
    {"scale": 3.0, "angle_deg": -120.0, "offset": (-7.0, 2.0)},
]


def _move(xy: np.ndarray, scale: float = 1.0, angle_deg: float = 0.0, about=(0.0, 0.0), offset=(0.0, 0.0)):
    # The same arithmetic as Loop.transformed, so points on a loop stay on it.
    c, s = np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))
    R = np.array([[c, -s], [s, c]])
    o = np.asarray(about, dtype=np.float64)
    return (np.asarray(xy) - o) @ R.T * float(scale) + o + np.asarray(offset, dtype=np.float64)


def _interior_shapes(t: Topology, **tf) -> dict:
    return {t.curve_ends(c): _move(t.points_of(c), **tf) for c in range(t.n_curves) if t.curve_kind(c) == "interior"}


def _summary(t: Topology) -> dict:
    return {"errors": len(t.errors()), "n": (t.n_blocks, t.n_curves, t.n_vertices),
            "kinds": [t.curve_kind(c) for c in range(t.n_curves)], "valence": valence_histogram(t),
            "euler": euler_sums(t), "chords": t.n_chord_classes, "fixed": int(t.vertex_fixed.sum()),
            "boundary_singular": int(boundary_singular_vertices(t).sum())}


@pytest.mark.parametrize("tf", TRANSFORMS, ids=lambda tf: ",".join(f"{k}={v}" for k, v in tf.items()))
@pytest.mark.parametrize("name", sorted(CASES))
def test_similarity_transform(name: str, tf: dict) -> None:
    # Reference: rebuilt in place from its own interior points (re-resampling a resampled
    # polyline moves its points slightly, so compare like with like).
    t0 = CASES[name]()
    t = Topology.from_blocks(t0.domain, t0.vertices, t0.blocks, t0.p, interior_points=_interior_shapes(t0))
    dom = Domain(t.domain.outer.transformed(**tf), [e.transformed(**tf) for e in t.domain.elements])
    moved = Topology.from_blocks(dom, _move(t.vertices, **tf), t.blocks, t.p,
                                 interior_points=_interior_shapes(t0, **tf))
    assert _summary(moved) == _summary(t)
    assert moved.errors() == []
    scale = tf.get("scale", 1.0)
    np.testing.assert_allclose(block_exact_areas(moved), block_exact_areas(t) * scale**2, rtol=1e-9)
    np.testing.assert_allclose(corner_angles(moved), corner_angles(t), atol=1e-7)
    np.testing.assert_array_equal(boundary_singular_vertices(moved), boundary_singular_vertices(t))
    # degrees; at 3e6 from the origin a direction over a 1e-3 segment is good to about 1e-5 deg
    np.testing.assert_allclose(boundary_angles(moved), boundary_angles(t), atol=1e-4)


@pytest.mark.parametrize("name", sorted(CASES))
def test_relabel_blocks_vertices_and_start_corner(name: str) -> None:
    t0 = CASES[name]()
    t = Topology.from_blocks(t0.domain, t0.vertices, t0.blocks, t0.p, interior_points=_interior_shapes(t0))
    rng = np.random.default_rng(7)
    perm_v = rng.permutation(t.n_vertices)  # new id of old vertex v is perm_v[v]
    xy = np.empty_like(t.vertices)
    xy[perm_v] = t.vertices
    order = rng.permutation(t.n_blocks)
    blocks = []
    for b in order:
        # Any cyclic shift keeps the corners CCW, as long as a pinched pair stays in order.
        shift = int(rng.integers(4))
        blocks.append([int(perm_v[v]) for v in np.roll(t.blocks[b], -shift)])
    shapes = {(int(perm_v[a]), int(perm_v[z])): q for (a, z), q in _interior_shapes(t0).items()}
    r = Topology.from_blocks(t.domain, xy, blocks, t.p, interior_points=shapes)
    s0, s1 = _summary(t), _summary(r)
    assert s1["errors"] == s0["errors"] == 0
    for key in ("n", "valence", "euler", "chords", "fixed"):
        assert s1[key] == s0[key], key
    assert sorted(s1["kinds"]) == sorted(s0["kinds"])
    np.testing.assert_allclose(np.sort(block_exact_areas(r)), np.sort(block_exact_areas(t)), rtol=1e-12)
    np.testing.assert_allclose(np.sort(corner_angles(r).ravel()), np.sort(corner_angles(t).ravel()), atol=1e-9)


def _kinds(errors: list[str]) -> list[str]:
    """Messages with every number replaced, so that errors compare across frames."""
    return sorted(re.sub(r"[-+]?\d*\.?\d+(?:e[-+]?\d+)?", "#", e) for e in errors)


@pytest.mark.parametrize("name", sorted(CASES))
def test_broken_stays_broken_when_transformed(name: str) -> None:
    # Reversing one block's corners (clockwise) is invalid in every frame, in the same ways.
    t = CASES[name]()
    blocks = t.blocks.copy()
    blocks[0] = blocks[0][::-1]
    ref = Topology.from_blocks(t.domain, t.vertices, blocks, t.p).errors()
    assert ref
    for tf in TRANSFORMS:
        dom = Domain(t.domain.outer.transformed(**tf), [e.transformed(**tf) for e in t.domain.elements])
        bad = Topology.from_blocks(dom, _move(t.vertices, **tf), blocks, t.p)
        assert _kinds(bad.errors()) == _kinds(ref), tf

"""Shared medial-axis test cases and an independent numpy distance oracle (with its own tests).

Other tests/test_medial_*.py modules import from here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mbtopo.geometry import Domain, Loop, naca
from mbtopo.geometry.farfield import overall_chord

DATA = Path(__file__).parent / "data"

REAL = {
    "naca0012": ["uiuc_single/naca0012.dat"],
    "nlr7301": ["nlr7301/NLR7301MainECARP.dat", "nlr7301/NLR7301FlapECARP.dat"],
    "williams": ["williams/williams_main.dat", "williams/williams_flap.dat"],
    "30p30n": ["30p30n/30P-30N-Slat-Normalized.dat", "30p30n/30P-30N-Main-Normalized.dat",
               "30p30n/30P-30N-Flap-Normalized.dat"],
}


def real_domain(name: str, farfield: str = "box:5") -> Domain:
    """One of the real aerofoil configurations in a box."""
    return Domain.from_files([DATA / f for f in REAL[name]], farfield=farfield)


def chord_of(dom: Domain) -> float:
    """Overall chord of the elements (the domain diagonal when there is none)."""
    return overall_chord(dom.elements) if dom.elements else dom.diagonal


def outer(points: list[list[float]] | np.ndarray, name: str = "outer") -> Loop:
    return Loop(name, points, kind="outer")


def rectangle(w: float = 2.0, h: float = 1.0) -> Domain:
    return Domain(outer([[0, 0], [w, 0], [w, h], [0, h]]))


def l_shape() -> Domain:
    return Domain(outer([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]))


def disc(n: int = 32) -> Domain:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return Domain(outer(np.c_[np.cos(t), np.sin(t)]))


def channel_with_hole(n: int = 32) -> Domain:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    hole = Loop("hole", np.c_[2 + 0.3 * np.cos(t), 0.5 + 0.3 * np.sin(t)])
    return Domain(outer([[0, 0], [4, 0], [4, 1], [0, 1]]), [hole])


def naca_in_box(n: int = 60) -> Domain:
    return Domain(outer([[-2, -2], [3, -2], [3, 2], [-2, 2]], "box"), [naca("0012", n)])


def segments(dom: Domain) -> np.ndarray:
    """(m, 2, 2) every boundary segment of the domain."""
    return np.concatenate([lp.segments() for lp in dom.loops])


def distances(x: np.ndarray, seg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distances (k, m) from points x (k, 2) to segments (m, 2, 2) and the feet (k, m, 2)."""
    a, b = seg[:, 0], seg[:, 1]
    d = b - a
    t = np.clip(np.einsum("kmj,mj->km", x[:, None, :] - a[None], d) / np.einsum("mj,mj->m", d, d), 0, 1)
    foot = a[None] + t[..., None] * d[None]
    return np.hypot(*(x[:, None, :] - foot).transpose(2, 0, 1)), foot


def check_defining_property(dom: Domain, pts: np.ndarray, radii: np.ndarray, tol: float,
                            chunk: int = 2000) -> dict[str, float]:
    """Distance to the boundary == stored radius (to tol) and attained at >= 2 distinct feet.

    Samples with radius <= tol (the boundary corners where leaves end) are counted, not checked
    for two feet. Returns the worst radius error and the number of samples with fewer feet.
    """
    seg = segments(dom)
    worst, single, corner = 0.0, 0, 0
    for s in range(0, len(pts), chunk):
        x, r = pts[s:s + chunk], radii[s:s + chunk]
        dist, foot = distances(x, seg)
        dmin = dist.min(axis=1)
        worst = max(worst, float(np.abs(dmin - r).max()))
        for k in range(len(x)):
            if r[k] <= tol:
                corner += 1
                continue
            f = foot[k][dist[k] <= dmin[k] + tol]
            spread = np.hypot(*(f - f[0]).T).max()
            if spread <= max(tol, 1e-6 * r[k]):
                single += 1
    return {"worst": worst, "single": single, "corner": corner, "n": len(pts)}


def graph_segments(g) -> np.ndarray:
    """(m, 2, 2) segments of the sampled polylines of every chain of a MedialGraph."""
    out = [np.stack([x[:-1], x[1:]], axis=1) for x in (g.chain(c)[0] for c in range(g.n_chains)) if len(x) > 1]
    return np.concatenate(out) if out else np.zeros((0, 2, 2))


def _seg_dist(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = b - a
    L2 = np.einsum("...j,...j->...", d, d)
    t = np.clip(np.einsum("...j,...j->...", x - a, d) / np.where(L2 > 0, L2, 1.0), 0, 1)
    return np.hypot(*np.moveaxis(x - (a + t[..., None] * d), -1, 0))


def to_polyline_distance(x: np.ndarray, seg: np.ndarray, k: int = 16) -> np.ndarray:
    """Exact distance from each point of x to the union of segments ``seg`` (m, 2, 2).

    Long segments are split so that all are short; the k segments with the nearest midpoints
    are checked exactly, and points where a farther segment could still be nearer (midpoint
    bound) are checked against all segments.
    """
    from scipy.spatial import cKDTree

    L = np.hypot(*(seg[:, 1] - seg[:, 0]).T)
    h = 4 * float(np.median(L)) if len(L) else 1.0
    parts = np.maximum(1, np.ceil(L / h).astype(int))
    rep = np.repeat(np.arange(len(seg)), parts)
    j = np.concatenate([np.arange(p) for p in parts])
    t0, t1 = (j / parts[rep])[:, None], ((j + 1) / parts[rep])[:, None]
    a0, d0 = seg[rep, 0], seg[rep, 1] - seg[rep, 0]
    fine = np.stack([a0 + t0 * d0, a0 + t1 * d0], axis=1)
    half = 0.5 * float(np.hypot(*(fine[:, 1] - fine[:, 0]).T).max())
    tree = cKDTree(fine.mean(axis=1))
    k = min(k, len(fine))
    _, idx = tree.query(x, k=k)
    idx = idx.reshape(len(x), k)
    best = _seg_dist(x[:, None], fine[idx, 0], fine[idx, 1]).min(axis=1)
    # Any nearer segment has its midpoint within best + half: check all of those exactly.
    for i, cand in enumerate(tree.query_ball_point(x, best + half)):
        if len(cand) > k:
            c = np.asarray(cand)
            best[i] = min(best[i], float(_seg_dist(x[i], fine[c, 0], fine[c, 1]).min()))
    return best


def hausdorff(pa: np.ndarray, sa: np.ndarray, pb: np.ndarray, sb: np.ndarray) -> float:
    """Symmetric Hausdorff distance between two polyline sets, from their dense samples."""
    return max(float(to_polyline_distance(pa, sb).max()), float(to_polyline_distance(pb, sa).max()))


# --- the oracle's own tests ---------------------------------------------------------------------
def test_distance_oracle_on_a_square():
    seg = segments(Domain(outer([[0, 0], [1, 0], [1, 1], [0, 1]])))
    d, _ = distances(np.array([[0.5, 0.5], [0.25, 0.5], [2.0, 2.0]]), seg)
    np.testing.assert_allclose(d.min(axis=1), [0.5, 0.25, np.sqrt(2)])


def test_defining_property_check_catches_an_off_axis_point():
    dom = rectangle()
    bad = check_defining_property(dom, np.array([[1.0, 0.4]]), np.array([0.4]), 1e-9)
    assert bad["single"] == 1  # nearest only to the bottom side
    good = check_defining_property(dom, np.array([[1.0, 0.5]]), np.array([0.5]), 1e-9)
    assert good["single"] == 0 and good["worst"] < 1e-15
    wrong_r = check_defining_property(dom, np.array([[1.0, 0.5]]), np.array([0.45]), 1e-9)
    assert wrong_r["worst"] == pytest.approx(0.05)


@pytest.mark.parametrize("name", sorted(REAL))
def test_real_cases_load(name: str):
    dom = real_domain(name)
    assert len(dom.elements) == len(REAL[name])
    assert 0.9 < chord_of(dom) < 1.5


def test_hausdorff_of_two_offset_segments():
    sa = np.array([[[0.0, 0.0], [1.0, 0.0]]])
    sb = np.array([[[0.0, 0.1], [1.0, 0.1]]])
    pa = np.c_[np.linspace(0, 1, 11), np.zeros(11)]
    pb = pa + [0, 0.1]
    assert hausdorff(pa, sa, pb, sb) == pytest.approx(0.1)
    assert hausdorff(pa, sa, pa[::-1], sa) == 0.0

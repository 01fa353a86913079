"""Cross-check against an independent Voronoi code: Boost.Polygon through pyvoronoi.

Both codes get the same input, snapped to the int32 grid pyvoronoi needs (ALGORITHMS.md 12).
pyvoronoi's medial axis: the primary, finite edges whose middle lies inside the domain.
"""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.path import Path
from test_medial_cases import (
    REAL,
    channel_with_hole,
    chord_of,
    graph_segments,
    hausdorff,
    l_shape,
    naca_in_box,
    real_domain,
    rectangle,
)

from mbtopo.geometry import Domain, Loop
from mbtopo.medial import medial_axis

pyvoronoi = pytest.importorskip("pyvoronoi")


def snapped(dom: Domain) -> tuple[Domain, float]:
    """The domain with coordinates rounded to the grid pyvoronoi uses, and the scale factor."""
    factor = float(np.floor(2.0e9 / max(float(np.abs(lp.points).max()) for lp in dom.loops)))
    loops = [Loop(lp.name, np.round(lp.points * factor) / factor, kind=lp.kind) for lp in dom.loops]
    return Domain(loops[0], loops[1:]), factor


def inside(dom: Domain, p: np.ndarray) -> np.ndarray:
    ok = Path(dom.outer.points).contains_points(p)
    for e in dom.elements:
        ok &= ~Path(e.points).contains_points(p)
    return ok


def _max_curvature(pv, e, a: np.ndarray, b: np.ndarray) -> float:
    """Largest curvature of the parabolic edge e (focus: its point site, directrix: the line of
    its segment site) between its vertices a and b."""
    cells = [pv.GetCell(e.cell), pv.GetCell(pv.GetEdge(e.twin).cell)]
    pt = next(c for c in cells if c.contains_point)
    sg = next(c for c in cells if c.contains_segment)
    f = np.array(pv.RetrieveScaledPoint(pt), dtype=float)
    s0, s1 = (np.array(q, dtype=float) for q in pv.RetrieveScaledSegment(sg))
    tau = (s1 - s0) / np.hypot(*(s1 - s0))
    d = abs(tau[0] * (f[1] - s0[1]) - tau[1] * (f[0] - s0[0]))
    uf, ua, ub = (float(tau @ (q - s0)) for q in (f, a, b))
    u = min(max(uf, min(ua, ub)), max(ua, ub))  # the arc point nearest the parabola's vertex
    return (1.0 / d) / (1.0 + ((u - uf) / d) ** 2) ** 1.5


def boost_medial_polylines(dom: Domain, factor: float, step: float, err: float) -> list[np.ndarray]:
    pv = pyvoronoi.Pyvoronoi(factor)
    for lp in dom.loops:
        p = lp.points
        for k in range(len(p)):
            pv.AddSegment([p[k].tolist(), p[(k + 1) % len(p)].tolist()])
    pv.Construct()
    edges, verts = pv.GetEdges(), pv.GetVertices()
    out = []
    for i, e in enumerate(edges):
        if i > e.twin or not e.is_primary or e.start == -1 or e.end == -1:
            continue
        a = np.array([verts[e.start].X, verts[e.start].Y])
        b = np.array([verts[e.end].X, verts[e.end].Y])
        if e.is_linear:
            m = max(2, int(np.ceil(np.hypot(*(b - a)) / step)) + 1)
            line = a + np.linspace(0, 1, m)[:, None] * (b - a)
        else:
            # Spacing that keeps the chords within err of the parabola: s^2 kappa / 8 <= err.
            h = min(step, float(np.sqrt(8 * err / _max_curvature(pv, e, a, b))))
            line = np.array(list(pv.DiscretizeCurvedEdge(i, h)), dtype=float).reshape(-1, 2)
        if len(line) < 2:
            continue
        mid = line[len(line) // 2] if len(line) > 2 else 0.5 * (line[0] + line[1])
        if inside(dom, mid[None])[0]:
            out.append(line)
    return out


CASES = {"rectangle": rectangle, "L-shape": l_shape, "channel with hole": channel_with_hole,
         "NACA0012 (60) in a box": naca_in_box}
CASES.update({name: (lambda n=name: real_domain(n)) for name in sorted(REAL)})


@pytest.mark.parametrize("case", list(CASES))
def test_hausdorff_to_boost_polygon_voronoi(case: str):
    dom, factor = snapped(CASES[case]())
    chord = chord_of(dom)
    step = 2e-3 * chord
    err = 1e-7 * chord  # chord error of both polylines, well below the 1e-6 asserted
    g = medial_axis(dom, prune=False, samples_per_edge=2, sample_tol=err)
    boost = boost_medial_polylines(dom, factor, step, err)
    assert boost, "pyvoronoi found no medial edge"
    sb = np.concatenate([np.stack([x[:-1], x[1:]], axis=1) for x in boost])
    pb = np.vstack(boost)
    h = hausdorff(g.samples()[0], graph_segments(g), pb, sb)
    assert h < 1e-6 * chord, h

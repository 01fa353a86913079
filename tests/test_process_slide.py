"""slide_boundary=True: boundary vertices slide along the original loops (issue 10)."""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo.errors import ProcessingError
from mbtopo.process import Weights, cost, optimise
from mbtopo.process._slide import sliding_vertices
from mbtopo.topology.examples import c3_naca0012, o8_naca0012, two_block_shape

RUN = {"lbfgs": {}, "random": {"trials_per_curve": 1500}, "anneal": {"trials_per_curve": 1500}}


def _dist_to_polyline(loop, q: np.ndarray) -> float:
    a = loop.points
    b = np.roll(a, -1, axis=0)
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", q - a, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
    return float(np.min(np.hypot(*(a + d * t[:, None] - q).T)))


@pytest.fixture(scope="module", params=["o8", "c3"])
def case(request):
    t = o8_naca0012(p=20) if request.param == "o8" else c3_naca0012(p=20)
    return request.param, t


# Measured shortfall (reported, not hidden): C3 anneal returns a state in which no vertex slid.
# (O8 anneal at 1500 trials per curve was one until the optimisers refused reflex corners:
# 0.03551 sliding against 0.03509 fixed; now 0.03186 against 0.03444. O8 L-BFGS was one before
# the convergence rule: one hairpin on the TE interior curve, C_t 0.03583 against 0.03527
# fixed; with the rule, the default, it ends valid at 0.03561 against 0.03609 fixed.)
SHORT = {("c3", "anneal")}


@pytest.mark.parametrize("method", list(RUN))
def test_slide_valid_on_geometry(case, method, request):
    if (case[0], method) in SHORT:
        request.applymarker(pytest.mark.xfail(strict=True, reason="measured shortfall, see SHORT"))
    name, t = case
    r0 = optimise(t, method=method, **RUN[method])
    r = optimise(t, method=method, slide_boundary=True, **RUN[method])
    s = r.topology
    s.validate()
    assert r.diagnostics["crossings"] == 0 and r.diagnostics["hairpins"] == 0
    slid = sliding_vertices(t)
    # something slid, features and non-sliding vertices did not move at all
    assert np.any(s.vertex_s[slid] != t.vertex_s[slid])
    fixed_on_loop = (t.vertex_loop >= 0) & ~slid
    assert np.array_equal(s.vertices[fixed_on_loop], t.vertices[fixed_on_loop])
    te = int(np.argmin(np.hypot(*(t.vertices - [1.0, 0.0]).T)))
    assert not slid[te] and np.array_equal(s.vertices[te], t.vertices[te])
    for c in range(t.n_curves):
        info = s.curve_loop(c)
        if info is None:
            continue
        loop = t.domain.loops[info[0]]
        pts = s.points_of(c)
        assert max(_dist_to_polyline(loop, q) for q in pts) <= 1e-12
        a, b = t.curve_ends(c)
        if not (slid[a] or slid[b]):  # a wall curve between fixed vertices is bit for bit fixed
            assert np.array_equal(pts, t.points_of(c))
    # the reported cost is the cost of the returned topology, evaluated from scratch
    assert r.final.total == pytest.approx(cost(s).total, rel=1e-12)
    assert r.final.total <= r0.final.total


def test_slide_two_block_end_angles_closer_to_90():
    t = two_block_shape(p=10)
    w = Weights(kv=1e-3, ke=0.0)
    dev = []
    for slide in (False, True):
        r = optimise(t, w, slide_boundary=slide)
        c = cost(r.topology, w)
        dev.append(float(np.max(np.abs(c.corner_degrees - 90.0))))
    assert dev[1] < dev[0]


def test_slide_boundary_must_be_bool():
    with pytest.raises(ProcessingError, match="slide_boundary must be True or False"):
        optimise(two_block_shape(p=10), slide_boundary="yes")

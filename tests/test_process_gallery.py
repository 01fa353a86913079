"""Every optimiser returns a valid topology with no crossings and no hairpins on the gallery's
hand-made topologies and on every automatic one of the issue-5 cases (issue: processing on real
aerofoil topologies). The small automatic cases run by default, the rest with ``-m slow``."""

from __future__ import annotations

from pathlib import Path

import pytest

import mbtopo as mt
from mbtopo.gallery import shapes
from mbtopo.process import Weights, optimise
from test_autotopo_generate import CASES as AUTO_CASES

DATA = Path(__file__).parent / "data"

BUILDERS = {
    "nozzle": shapes.nozzle_plume,
    "cavity": shapes.cavity,
    "marine": shapes.marine_hull,
    "williams_A": lambda: shapes.williams("A"),
    "williams_B": lambda: shapes.williams("B"),
    "auto_naca0012": lambda: mt.topology.generate(
        mt.geometry.Domain.from_files([DATA / "uiuc_single" / "naca0012.dat"], farfield="box:5"), p=8),
}


#: Automatic topologies (tests/test_autotopo_generate.py CASES, p = 6) that run by default.
AUTO_FAST = {"cavity", "circle_channel", "nozzle"}


@pytest.fixture(scope="module", params=sorted(BUILDERS))
def topo(request):
    return request.param, BUILDERS[request.param]()


def _check(name: str, t, method: str) -> None:  # type: ignore[no-untyped-def]
    """Every assertion of the two tests below, on one topology and one optimiser."""
    assert t.diagnostics()["hairpins"] == 0, name
    r = optimise(t, Weights(), method=method, trials_per_curve=300)
    r.topology.validate()
    assert (r.diagnostics["crossings"], r.diagnostics["hairpins"]) == (0, 0), (name, method)
    # never worse; 1e-12 relative is the round-off of evaluating an unchanged shape again
    assert r.final.total <= r.initial.total * (1 + 1e-12)


@pytest.mark.parametrize("method", ["lbfgs", "random", "anneal"])
def test_no_crossings_no_hairpins(topo, method):
    _check(*topo, method)


@pytest.fixture(scope="module", params=[pytest.param(n, marks=[] if n in AUTO_FAST else [pytest.mark.slow], id=n)
                                        for n in sorted(AUTO_CASES)])
def auto_topo(request):
    return request.param, mt.topology.generate(AUTO_CASES[request.param](), p=6)


@pytest.mark.parametrize("method", ["lbfgs", "random", "anneal"])
def test_automatic_no_crossings_no_hairpins(auto_topo, method):
    _check(*auto_topo, method)

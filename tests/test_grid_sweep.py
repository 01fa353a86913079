"""Issue 6 (a) over everything: every topology the quick gallery and the automatic generator
produce grids at a 1e-5 wall spacing, 8000 and 20 000 cells, without a folded cell, with its
interfaces matched (benchmarks/grid_validity_sweep.py; docs/grid.md, "Issue 6 Must show,
session 6"). Slow (about 5 minutes); the default run samples it through
tests/test_grid_jacobian.py (the annealed Williams A, the last topology that folded)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import grid_validity_sweep as sweep  # noqa: E402


@pytest.mark.slow
@pytest.mark.parametrize("what", ["gallery", "auto"])
def test_every_gallery_and_automatic_topology_grids_valid(what: str, capsys) -> None:  # type: ignore[no-untyped-def]
    topos = sweep.gallery(quick=True) if what == "gallery" else sweep.automatic()
    assert len(topos) >= (50 if what == "gallery" else 18)
    bad = sum(sweep.check(name, t) for name, t in topos)
    out = capsys.readouterr().out
    assert bad == 0, [line for line in out.splitlines() if "FOLDED" in line or "UNMATCHED" in line]

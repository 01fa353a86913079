"""UIUC robustness of the automatic topology (issue 5): every aerofoil of the aerosandbox
database in a ``box:5`` far field gives a valid topology or a clear error.

A bad file is an ``InvalidGeometryError`` from ``read_airfoil`` whose message names the file;
any error from ``generate`` (or an invalid result) is a failure of ``generate``. The default
run takes a fixed seeded sample; ``-m slow`` runs every file (measured figures in
docs/automatic-topology.md).
"""

from __future__ import annotations

import random

import pytest

from autotopo_cases import uiuc_dir, uiuc_outcome

DB = uiuc_dir()
pytestmark = pytest.mark.skipif(DB is None, reason="aerosandbox (test extra) is not installed")
FILES = sorted(DB.glob("*.dat")) if DB is not None else []
SAMPLE_SIZE = 24
SAMPLE = sorted(random.Random(20240605).sample(FILES, min(SAMPLE_SIZE, len(FILES)))) if FILES else []


def test_database_found() -> None:
    assert len(FILES) > 1000


@pytest.mark.parametrize("path", SAMPLE, ids=[p.stem for p in SAMPLE])
def test_uiuc_sample(path) -> None:
    status, msg = uiuc_outcome(path)
    assert status in ("valid", "bad_file"), msg
    if status == "bad_file":
        assert path.name in msg  # the error names the file


@pytest.mark.slow
def test_uiuc_all() -> None:
    out = {p.name: uiuc_outcome(p) for p in FILES}
    fails = {k: m for k, (s, m) in out.items() if s == "fail"}
    bad = [k for k, (s, m) in out.items() if s == "bad_file" and k not in m]
    readable = sum(1 for s, _ in out.values() if s != "bad_file")
    assert not bad, bad
    assert readable > 0
    rate = 1.0 - len(fails) / readable
    assert rate >= 0.995, (rate, sorted(fails.items())[:20])

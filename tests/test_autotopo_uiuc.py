"""UIUC robustness of the automatic topology (issue 5): every aerofoil of the aerosandbox database
in a ``box:5`` far field gives a valid topology or a clear error.

A bad file is an ``InvalidGeometryError`` from ``read_airfoil`` whose message names the file;
any error from ``generate`` (or an invalid result) is a failure of ``generate``. Success is a
valid topology or a bad file, and the success rate must be at least 99.5 %: over a fixed seeded
sample of 300 files by default, over every file with ``-m slow`` (measured figures in
docs/automatic-topology.md; ``benchmarks/uiuc_sweep.py`` runs the whole set with timings). The
same rate with ``o_layer=True``: over the first 20 files of the sample by default, the whole
sample with ``-m slow``.
"""

from __future__ import annotations

import random

import pytest

from autotopo_cases import uiuc_dir, uiuc_outcome

DB = uiuc_dir()
pytestmark = pytest.mark.skipif(DB is None, reason="aerosandbox (test extra) is not installed")
FILES = sorted(DB.glob("*.dat")) if DB is not None else []
SAMPLE_SIZE = 300
SAMPLE = sorted(random.Random(20240605).sample(FILES, min(SAMPLE_SIZE, len(FILES)))) if FILES else []
MIN_SUCCESS_RATE = 0.995  # the target


def _check_success_rate(paths, o_layer: bool = False) -> None:
    out = {p.name: uiuc_outcome(p, o_layer=o_layer) for p in paths}
    unnamed = [k for k, (s, m) in out.items() if s == "bad_file" and k not in m]
    assert not unnamed, f"bad-file errors that do not name the file: {unnamed}"
    fails = sorted((k, m) for k, (s, m) in out.items() if s == "fail")
    rate = 1.0 - len(fails) / len(out)
    assert rate >= MIN_SUCCESS_RATE, (f"success rate {100 * rate:.2f} % < {100 * MIN_SUCCESS_RATE:g} % over "
                                      f"{len(out)} files; failures of generate: {fails[:20]}")


def test_database_found() -> None:
    assert len(FILES) > 1000
    assert len(SAMPLE) == SAMPLE_SIZE


def test_uiuc_sample() -> None:
    _check_success_rate(SAMPLE)


@pytest.mark.slow
def test_uiuc_all() -> None:
    _check_success_rate(FILES)


def test_uiuc_o_layer_first_of_sample() -> None:
    # the first 20 files of the sample with o_layer=True (the whole sample: -m slow)
    _check_success_rate(SAMPLE[:20], o_layer=True)


@pytest.mark.slow
def test_uiuc_sample_o_layer() -> None:
    _check_success_rate(SAMPLE, o_layer=True)

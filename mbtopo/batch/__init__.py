"""Batch processing: sweeps of cases on one machine (processes) or a Dask cluster.

A sweep expands into cases, each a plain dict identified by a content hash. Every case runs in
its own folder and adds one row to ``results.csv`` (and ``results.parquet`` when pyarrow is
installed). Rerunning a sweep skips the cases already finished, a failing case records its
error and the sweep carries on, and the results file is rewritten atomically after every case,
so an interrupted sweep leaves a consistent file.

Examples
--------
>>> from mbtopo.batch import Sweep
>>> s = Sweep(base={"amp": 0.4, "p": 8}, grid={"amp": [0.2, 0.4]})
>>> [c.params for c in s.cases()]
[{'amp': 0.2}, {'amp': 0.4}]
"""

from __future__ import annotations

from .run import SweepSummary, run_sweep
from .sweep import Case, Sweep, case_id, load_sweep

__all__ = ["Case", "Sweep", "SweepSummary", "case_id", "load_sweep", "run_sweep"]

"""Case runners for the batch tests (imported by worker processes through PYTHONPATH)."""

from __future__ import annotations

import os
from pathlib import Path

from mbtopo.batch.runners import shape_case
from mbtopo.errors import MbtopoError


def flaky_case(case: dict, folder: Path) -> dict:
    """``shape_case``, except: ``crash_once`` kills the worker process the first time it runs
    (never the test process itself), and ``fail`` raises a MbtopoError."""
    case = dict(case)
    if case.pop("fail", False):
        raise MbtopoError(f"case asked to fail (amp={case.get('amp')})")
    if case.pop("crash_once", False):
        marker = folder / ".crashed"
        if not marker.exists() and os.getpid() != int(os.environ["MBTOPO_TEST_PARENT_PID"]):
            marker.write_text("x")
            os._exit(17)
    return shape_case(case, folder)


def interrupted_once(case: dict, folder: Path) -> dict:
    """``shape_case``, but the first run in a folder reports an interrupted optimiser."""
    marker = folder / ".ran"
    out = dict(shape_case(dict(case), folder))
    if not marker.exists():
        marker.write_text("x")
        out["status"] = "interrupted"
    return out

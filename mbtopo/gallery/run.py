"""Run gallery cases into a folder: one sub-folder per case, ``index.html`` and ``results.json``."""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from .._atomic import atomic_write_text
from ..errors import MbtopoError
from .html import index_html
from .registry import CASES, Context

__all__ = ["run_gallery"]


def run_gallery(out: str | os.PathLike[str], *, quick: bool = False, cases: Sequence[str] | None = None,
                figures: bool = True, echo: Callable[..., Any] = print) -> dict[str, Any]:
    """Run gallery cases (all by default) into folder ``out`` and return the results.

    Writes ``out/<case>/*.png``, ``out/index.html`` and ``out/results.json`` (atomically). A
    case that fails with an :class:`~mbtopo.errors.MbtopoError` is recorded with its message
    and the others still run.

    Raises
    ------
    MbtopoError
        An unknown case name (the message lists the known ones).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     r = run_gallery(d, quick=True, cases=["two_block_kv"], echo=lambda *a: None)
    >>> r["cases"][0]["name"]
    'two_block_kv'
    """
    names = list(CASES) if cases is None else list(cases)
    unknown = [n for n in names if n not in CASES]
    if unknown:
        raise MbtopoError(f"unknown gallery case(s) {', '.join(unknown)}; known: {', '.join(CASES)}")
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    results: dict[str, Any] = {"quick": quick, "cases": []}
    for name in names:
        c = CASES[name]
        t0 = time.perf_counter()
        try:
            rec = c.run(Context(folder / name, quick=quick, figures=figures))
            rec.setdefault("status", "ok")
        except MbtopoError as exc:
            rec = {"status": f"failed: {exc}", "runs": [], "measures": {}, "claim": "", "holds": False,
                   "paragraph": f"The case failed: {exc}"}
        rec.update(name=name, title=c.title, paper=c.paper, seconds=time.perf_counter() - t0)
        results["cases"].append(rec)
        echo(f"{name:16s} {rec['status']:30s} claim holds: {rec['holds']}  ({rec['seconds']:.1f} s)")
    atomic_write_text(folder / "results.json", json.dumps(results, indent=1, default=float) + "\n")
    atomic_write_text(folder / "index.html", index_html(results))
    echo(f"wrote {folder / 'index.html'} and {folder / 'results.json'}")
    return results

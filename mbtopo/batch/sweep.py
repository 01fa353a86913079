"""Sweep definitions: a base case plus a parameter grid, a list of overrides, or case files."""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import MbtopoError

__all__ = ["Case", "Sweep", "case_id", "load_sweep", "reuse_plan", "set_dotted"]


class SweepError(MbtopoError, ValueError):
    """A sweep file or definition that cannot be used."""


def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def case_id(case: Mapping[str, Any], runner: str = "") -> str:
    """Content hash of a case (and the name of the job that runs it): 16 hex digits.

    Two cases with the same content have the same id whatever the key order, so a rerun
    recognises finished work.

    Examples
    --------
    >>> case_id({"a": 1, "b": [2, 3]}) == case_id({"b": [2, 3], "a": 1})
    True
    >>> case_id({"a": 1}) == case_id({"a": 1.5})
    False
    """
    h = hashlib.sha256((runner + "\n" + _canonical(dict(case))).encode())
    return h.hexdigest()[:16]


def set_dotted(case: dict[str, Any], key: str, value: Any) -> None:
    """Set ``case["a"]["b"] = value`` for ``key = "a.b"``, creating tables on the way.

    Examples
    --------
    >>> c = {"flap": {"gap": 0.01}}
    >>> set_dotted(c, "flap.deflection", 25); c
    {'flap': {'gap': 0.01, 'deflection': 25}}
    """
    parts = key.split(".")
    node = case
    for k in parts[:-1]:
        nxt = node.setdefault(k, {})
        if not isinstance(nxt, dict):
            raise SweepError(f"sweep key {key!r}: {k!r} is a value, not a table")
        node = nxt
    node[parts[-1]] = value


@dataclass(frozen=True)
class Case:
    """One case of a sweep: its parameters (the overrides) and the full case dict."""

    params: dict[str, Any]
    case: dict[str, Any]
    id: str
    source: str = ""


@dataclass
class Sweep:
    """A base case with a Cartesian grid of overrides, a list of overrides, or both.

    Parameters
    ----------
    base : dict
        The case every variant starts from.
    grid : dict of str to list, optional
        Dotted keys and their values; the cases are the Cartesian product, in key order.
    overrides : list of dict, optional
        Explicit variants (dotted keys to values), run after the grid's.
    files : list of path, optional
        Whole case files (TOML), one case each, run after the others.
    runner : str
        ``"module:function"`` that runs one case; default the pipeline
        (:func:`mbtopo.batch.runners.pipeline_case`).
    source : str
        The sweep file: relative paths in the cases are resolved against its folder.
    reuse_topology : bool
        Start each case from the processed topology of a neighbour (its parent in
        :func:`reuse_plan`) instead of a new one; the runner must take a ``parent`` argument.
    """

    base: dict[str, Any] = field(default_factory=dict)
    grid: dict[str, list[Any]] = field(default_factory=dict)
    overrides: list[dict[str, Any]] = field(default_factory=list)
    files: list[str] = field(default_factory=list)
    runner: str = "mbtopo.batch.runners:pipeline_case"
    source: str = ""
    reuse_topology: bool = False

    def cases(self) -> list[Case]:
        """The expanded cases, in a fixed order, without duplicates."""
        out: list[Case] = []
        variants: list[dict[str, Any]] = []
        for key, values in self.grid.items():
            if not isinstance(values, list) or not values:
                raise SweepError(f"sweep grid key {key!r}: expected a non-empty list of values")
        if self.grid:
            keys = list(self.grid)
            for combo in itertools.product(*(self.grid[k] for k in keys)):
                variants.append(dict(zip(keys, combo)))
        variants.extend(dict(v) for v in self.overrides)
        if not variants and not self.files:
            variants.append({})
        for params in variants:
            case = copy.deepcopy(self.base)
            for k, v in params.items():
                set_dotted(case, k, v)
            out.append(Case(params=params, case=case, id=case_id(case, self.runner), source=self.source))
        for f in self.files:
            case = _read_toml(Path(f))
            out.append(Case(params={"file": str(f)}, case=case, id=case_id(case, self.runner), source=str(f)))
        seen: set[str] = set()
        unique = []
        for c in out:
            if c.id not in seen:
                seen.add(c.id)
                unique.append(c)
        return unique


def _read_toml(path: Path) -> dict[str, Any]:
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib  # type: ignore[no-redef]
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError as exc:
        raise SweepError(f"{path}: no such file") from exc
    except tomllib.TOMLDecodeError as exc:
        raise SweepError(f"{path}: not valid TOML: {exc}") from exc
    except UnicodeDecodeError as exc:
        raise SweepError(f"{path}: not a text file") from exc


_SWEEP_KEYS = {"base", "base_file", "grid", "cases", "files", "runner", "reuse_topology"}


def load_sweep(path: str | os.PathLike[str]) -> Sweep:
    """Read a sweep file (TOML).

    Layout::

        [sweep]
        base_file = "case.toml"          # or an inline [sweep.base] table
        runner = "mbtopo.batch.runners:pipeline_case"   # optional (the default)
        files = ["a.toml", "b.toml"]     # optional: whole case files
        [sweep.grid]                     # optional: Cartesian product of dotted keys
        "flap.deflection" = [20, 25, 30]
        [[sweep.cases]]                  # optional: explicit overrides
        "flap.gap" = 0.02

    Relative paths are relative to the sweep file. Unknown keys are errors.
    """
    p = Path(path)
    doc = _read_toml(p)
    if set(doc) != {"sweep"}:
        extra = sorted(set(doc) - {"sweep"})
        raise SweepError(f"{p}: expected one [sweep] table" + (f"; unknown tables {extra}" if extra else ""))
    sw = doc["sweep"]
    unknown = sorted(set(sw) - _SWEEP_KEYS)
    if unknown:
        raise SweepError(f"{p}: unknown key(s) in [sweep]: {', '.join(unknown)} (known: {', '.join(sorted(_SWEEP_KEYS))})")
    if "base" in sw and "base_file" in sw:
        raise SweepError(f"{p}: give [sweep.base] or base_file, not both")
    base = dict(sw.get("base", {}))
    if "base_file" in sw:
        base = _read_toml(p.parent / sw["base_file"])
    grid = sw.get("grid", {})
    if not isinstance(grid, dict):
        raise SweepError(f"{p}: [sweep.grid] must be a table of lists")
    cases = sw.get("cases", [])
    if not isinstance(cases, list) or not all(isinstance(c, dict) for c in cases):
        raise SweepError(f"{p}: [[sweep.cases]] must be an array of tables")
    files = sw.get("files", [])
    if not isinstance(files, Sequence) or isinstance(files, str):
        raise SweepError(f"{p}: files must be a list of case file names")
    reuse = sw.get("reuse_topology", False)
    if not isinstance(reuse, bool):
        raise SweepError(f"{p}: reuse_topology = {reuse!r} must be true or false")
    src = str(p.parent / sw["base_file"]) if "base_file" in sw else str(p)
    return Sweep(base=base, grid=dict(grid), overrides=list(cases), files=[str(p.parent / f) for f in files],
                 runner=str(sw.get("runner", Sweep.runner)), source=src, reuse_topology=reuse)


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _distances(cases: Sequence[Case]) -> list[list[float]]:
    """Pairwise distances of the cases' parameter vectors.

    A numeric parameter counts as its difference over the range of its values in the sweep; any
    other (or a parameter one case lacks) as 0 when equal, 1 when not.
    """
    keys = sorted({k for c in cases for k in c.params})
    spans = {}
    for k in keys:
        vals = [c.params[k] for c in cases if k in c.params]
        if len(vals) == len(cases) and all(_is_number(v) for v in vals):
            spans[k] = (max(vals) - min(vals)) or 1.0
    n = len(cases)
    d = [[0.0] * n for _ in range(n)]
    for i in range(n):
        for j in range(i + 1, n):
            a, b = cases[i].params, cases[j].params
            s = 0.0
            for k in keys:
                if k in spans:
                    s += ((a[k] - b[k]) / spans[k]) ** 2
                else:
                    s += 0.0 if (k in a and k in b and a[k] == b[k]) else 1.0
            d[i][j] = d[j][i] = s ** 0.5
    return d


def reuse_plan(cases: Sequence[Case]) -> tuple[list[Case], dict[str, str | None]]:
    """The order to run ``cases`` in and each case's parent (case id, ``None`` for the root).

    The plan depends only on the cases, never on workers or timing, so a sweep with topology
    reuse gives the same rows however it runs. The root is the medoid (the case with the least
    summed distance to the others, see :func:`_distances`); the others follow in order of
    distance from it, and each one's parent is the nearest case before it in that order (ties:
    sweep order). Every parent runs before its children, and a grid sweep gets a tree of
    neighbours one grid step apart whose branches run in parallel.

    Examples
    --------
    >>> s = Sweep(grid={"x": [0.0, 1.0, 2.0, 3.0]})
    >>> order, parent = reuse_plan(s.cases())
    >>> [c.params["x"] for c in order], [parent[c.id] and next(
    ...     d.params["x"] for d in order if d.id == parent[c.id]) for c in order]
    ([1.0, 0.0, 2.0, 3.0], [None, 1.0, 1.0, 2.0])
    """
    cases = list(cases)
    if not cases:
        return [], {}
    d = _distances(cases)
    root = min(range(len(cases)), key=lambda i: (sum(d[i]), i))
    order = sorted(range(len(cases)), key=lambda i: (d[root][i], i))
    parent: dict[str, str | None] = {cases[root].id: None}
    for pos in range(1, len(order)):
        i = order[pos]
        j = min(order[:pos], key=lambda k: d[i][k])  # min keeps the first of equals: the earliest
        parent[cases[i].id] = cases[j].id
    return [cases[i] for i in order], parent

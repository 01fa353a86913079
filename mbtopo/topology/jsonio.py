"""The versioned topology JSON file (``"format": "mbtopo-topology", "version": 1``).

The file stands alone: it holds the domain loops as well as the topology. Floats are written
with ``repr`` so that load -> save is byte-identical and load(save(t)) == t exactly. The format
is documented in docs/formats.md and by the JSON schema shipped beside this module
(:func:`schema`).
"""

from __future__ import annotations

import json
import os
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from .._atomic import atomic_write_text
from ..errors import InvalidGeometryError, TopologyError
from ..geometry.domain import Domain
from ..geometry.loop import Loop
from .model import Topology

__all__ = ["FORMAT", "VERSION", "to_dict", "from_dict", "dumps", "loads", "save", "load", "schema"]

FORMAT = "mbtopo-topology"
VERSION = 1


def schema() -> dict[str, Any]:
    """The JSON schema (draft 2020-12) of the topology file.

    Examples
    --------
    >>> schema()["properties"]["format"]["const"]
    'mbtopo-topology'
    """
    text = resources.files("mbtopo.topology").joinpath("topology.schema.json").read_text(encoding="utf-8")
    return json.loads(text)


def _xy(a: np.ndarray) -> list[list[float]]:
    return [[float(x), float(y)] for x, y in a]


def to_dict(topo: Topology) -> dict[str, Any]:
    """The topology as plain JSON data (see docs/formats.md).

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> d = to_dict(two_block_shape(p=4))
    >>> d["format"], d["version"], len(d["blocks"]), d["vertices"][1]
    ('mbtopo-topology', 1, 2, {'xy': [1.0, 0.0], 'fixed': True, 'loop': 0, 's': 1.0})
    """
    loops = [{"name": lp.name, "kind": lp.kind, "source": lp.source,
              "features": [int(f) for f in lp.features], "points": _xy(lp.points)}
             for lp in topo.domain.loops]
    verts = []
    for v in range(topo.n_vertices):
        li = int(topo.vertex_loop[v])
        verts.append({"xy": [float(c) for c in topo.vertices[v]], "fixed": bool(topo.vertex_fixed[v]),
                      "loop": li if li >= 0 else None, "s": float(topo.vertex_s[v]) if li >= 0 else None})
    curves = []
    for c in range(topo.n_curves):
        ref = topo.curve_loop(c)
        curves.append({"kind": topo.curve_kind(c), "ends": list(topo.curve_ends(c)),
                       "loop": None if ref is None else ref[0],
                       "s": None if ref is None else [ref[1], ref[2]],
                       "points": _xy(topo.points_of(c))})
    blocks = [{"corners": [int(v) for v in topo.blocks[b]],
               "sides": [[c, int(r)] for c, r in topo.block_sides(b)]} for b in range(topo.n_blocks)]
    return {"format": FORMAT, "version": VERSION, "p": topo.p, "domain": {"loops": loops},
            "vertices": verts, "curves": curves, "blocks": blocks}


def _scalar(x: Any) -> bool:
    return x is None or isinstance(x, (str, int, float, bool))


def _inline(key: str, x: Any) -> bool:
    """Values that fit on their record's line: scalars, scalar lists and a block's sides."""
    if _scalar(x) or (isinstance(x, list) and all(_scalar(i) for i in x)):
        return True
    return key == "sides"


def _emit(obj: Any, indent: int) -> str:
    """Deterministic layout: small records and coordinate pairs on one line each."""
    pad, inner = " " * indent, " " * (indent + 2)
    if isinstance(obj, dict):
        if all(_inline(k, v) for k, v in obj.items()):
            return json.dumps(obj, allow_nan=False)
        body = ",\n".join(f"{inner}{json.dumps(k)}: {_emit(v, indent + 2)}" for k, v in obj.items())
        return "{\n" + body + "\n" + pad + "}"
    if isinstance(obj, list):
        if all(_scalar(i) for i in obj):
            return json.dumps(obj, allow_nan=False)
        body = ",\n".join(inner + _emit(i, indent + 2) for i in obj)
        return "[\n" + body + "\n" + pad + "]"
    return json.dumps(obj, allow_nan=False)


def dumps(topo: Topology) -> str:
    """The file text (UTF-8, ending with a newline)."""
    return _emit(to_dict(topo), 0) + "\n"


class _Reader:
    """Field access with messages naming the file and the field."""

    def __init__(self, where: str) -> None:
        self.where = where

    def fail(self, field: str, msg: str) -> TopologyError:
        return TopologyError(f"{self.where}field '{field}': {msg}")

    def get(self, d: Any, key: str, field: str) -> Any:
        if not isinstance(d, dict):
            if not field:
                raise TopologyError(f"{self.where}the top level must be a JSON object, got {type(d).__name__}")
            raise self.fail(field, f"expected an object, got {type(d).__name__}")
        if key not in d:
            raise self.fail(f"{field}.{key}" if field else key, "missing")
        return d[key]

    def int_(self, x: Any, field: str, null: bool = False) -> int | None:
        if x is None and null:
            return None
        if isinstance(x, bool) or not isinstance(x, int):
            raise self.fail(field, f"expected an integer{' or null' if null else ''}, got {x!r}")
        return x

    def num(self, x: Any, field: str, null: bool = False) -> float | None:
        if x is None and null:
            return None
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise self.fail(field, f"expected a number{' or null' if null else ''}, got {x!r}")
        return float(x)

    def list_(self, x: Any, field: str, n: int | None = None, nonempty: bool = False) -> list[Any]:
        if not isinstance(x, list):
            raise self.fail(field, f"expected a list, got {type(x).__name__}")
        if n is not None and len(x) != n:
            raise self.fail(field, f"expected {n} items, got {len(x)}")
        if nonempty and not x:
            raise self.fail(field, "must not be empty")
        return x

    def xy(self, x: Any, field: str) -> list[list[float]]:
        pts = self.list_(x, field, nonempty=True)
        return [[self.num(c, f"{field}[{i}][{k}]") for k, c in enumerate(self.list_(q, f"{field}[{i}]", 2))]
                for i, q in enumerate(pts)]  # type: ignore[misc]


def from_dict(data: Any, where: str = "") -> Topology:
    """Rebuild a topology from :func:`to_dict` data.

    Raises
    ------
    TopologyError
        A missing or malformed field (named in the message) or inconsistent tables.
    """
    r = _Reader(f"{where}: " if where else "")
    fmt = r.get(data, "format", "")
    if fmt != FORMAT:
        raise r.fail("format", f"expected {FORMAT!r}, got {fmt!r}")
    ver = r.get(data, "version", "")
    if ver != VERSION or isinstance(ver, bool):
        raise r.fail("version", f"version {ver!r} is not supported (this mbtopo reads version {VERSION})")
    p = r.int_(r.get(data, "p", ""), "p")
    loops = []
    for i, ld in enumerate(r.list_(r.get(r.get(data, "domain", ""), "loops", "domain"), "domain.loops",
                                   nonempty=True)):
        f = f"domain.loops[{i}]"
        name = r.get(ld, "name", f)
        kind = r.get(ld, "kind", f)
        source = r.get(ld, "source", f)
        if not isinstance(name, str):
            raise r.fail(f"{f}.name", f"expected a string, got {name!r}")
        if kind not in ("outer", "element") or (kind == "outer") != (i == 0):
            raise r.fail(f"{f}.kind", f"got {kind!r}; loop 0 must be 'outer' and the others 'element'")
        if source is not None and not isinstance(source, str):
            raise r.fail(f"{f}.source", f"expected a string or null, got {source!r}")
        feats = [r.int_(x, f"{f}.features[{k}]") for k, x in enumerate(r.list_(r.get(ld, "features", f),
                                                                               f"{f}.features"))]
        pts = r.xy(r.get(ld, "points", f), f"{f}.points")
        try:
            loops.append(Loop(name, pts, kind=kind, features=feats, source=source))  # type: ignore[arg-type]
        except (InvalidGeometryError, ValueError) as exc:
            raise r.fail(f, str(exc)) from exc
        if not np.array_equal(loops[-1].points, np.array(pts)):
            raise r.fail(f"{f}.points", "not a clean loop (repeated or collinear points, or the wrong "
                                        "orientation); files written by mbtopo are always clean")
    try:
        domain = Domain(loops[0], loops[1:])
    except InvalidGeometryError as exc:
        raise r.fail("domain.loops", str(exc)) from exc

    vd = r.list_(r.get(data, "vertices", ""), "vertices", nonempty=True)
    xy, vloop, vs = [], [], []
    for i, v in enumerate(vd):
        f = f"vertices[{i}]"
        q = r.list_(r.get(v, "xy", f), f"{f}.xy", 2)
        xy.append([r.num(c, f"{f}.xy[{k}]") for k, c in enumerate(q)])
        li = r.int_(r.get(v, "loop", f), f"{f}.loop", null=True)
        s = r.num(r.get(v, "s", f), f"{f}.s", null=True)
        fixed = r.get(v, "fixed", f)
        if (li is None) != (s is None):
            raise r.fail(f, "'loop' and 's' must both be null (free vertex) or both be set")
        if fixed is not (li is not None):
            raise r.fail(f"{f}.fixed", f"got {fixed!r}, but a vertex is fixed exactly when it is on a loop")
        vloop.append(-1 if li is None else li)
        vs.append(np.nan if s is None else s)
    cd = r.list_(r.get(data, "curves", ""), "curves", nonempty=True)
    pts_all, ends, cloop, cs = [], [], [], []
    for i, c in enumerate(cd):
        f = f"curves[{i}]"
        kind = r.get(c, "kind", f)
        li = r.int_(r.get(c, "loop", f), f"{f}.loop", null=True)
        s = r.get(c, "s", f)
        if kind not in ("interior", "exterior") or (kind == "exterior") != (li is not None):
            raise r.fail(f"{f}.kind", f"got {kind!r} with loop {li!r}; an exterior curve has a loop, an "
                                      f"interior curve has loop null")
        if li is None:
            if s is not None:
                raise r.fail(f"{f}.s", "must be null for an interior curve")
            cs.append([np.nan, np.nan])
        else:
            cs.append([r.num(x, f"{f}.s[{k}]") for k, x in enumerate(r.list_(s, f"{f}.s", 2))])
        ends.append([r.int_(x, f"{f}.ends[{k}]") for k, x in enumerate(r.list_(r.get(c, "ends", f),
                                                                              f"{f}.ends", 2))])
        cloop.append(-1 if li is None else li)
        q = r.xy(r.get(c, "points", f), f"{f}.points")
        if len(q) != p:
            raise r.fail(f"{f}.points", f"expected p = {p} points, got {len(q)}")
        pts_all.append(q)
    bd = r.list_(r.get(data, "blocks", ""), "blocks", nonempty=True)
    blocks, sides = [], []
    for i, b in enumerate(bd):
        f = f"blocks[{i}]"
        blocks.append([r.int_(x, f"{f}.corners[{k}]") for k, x in enumerate(r.list_(r.get(b, "corners", f),
                                                                                    f"{f}.corners", 4))])
        sd = r.list_(r.get(b, "sides", f), f"{f}.sides", 4)
        sides.append([[r.int_(x, f"{f}.sides[{k}][{m}]") for m, x in enumerate(r.list_(sv, f"{f}.sides[{k}]", 2))]
                      for k, sv in enumerate(sd)])
    try:
        return Topology(domain, xy, vloop, vs, pts_all, ends, cloop, cs, blocks, sides)
    except TopologyError as exc:
        raise TopologyError(f"{where + ': ' if where else ''}{exc}") from exc


def loads(text: str, where: str = "") -> Topology:
    """Parse file text (see :func:`load`)."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise TopologyError(f"{where}:{exc.lineno}:{exc.colno}: not valid JSON ({exc.msg})") from exc
    return from_dict(data, where)


def save(topo: Topology, path: str | os.PathLike[str]) -> Path:
    """Write ``topo`` to ``path`` atomically; returns the path.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from mbtopo.topology.examples import two_block_shape
    >>> t = two_block_shape(p=4)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     f = save(t, pathlib.Path(d) / "t.json")
    ...     load(f) == t
    True
    """
    atomic_write_text(path, dumps(topo))
    return Path(path)


def load(path: str | os.PathLike[str]) -> Topology:
    """Read a topology file.

    Raises
    ------
    TopologyError
        The file cannot be read, is not JSON, or a field is missing or malformed (the message
        names the file and the field, or the line and column of a JSON syntax error).
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise TopologyError(f"{path}: cannot read topology file ({why})") from exc
    return loads(text, str(path))

"""The ``mbtopo run`` job: a TOML case file, then geometry -> topology -> processing -> grid -> exports.

A case file (docs/case-files.md) has the tables ``[geometry]``, ``[topology]``, ``[process]``,
``[grid]`` and ``[export]``. Paths are relative to the case file. Unknown keys and bad values
are :class:`~mbtopo.errors.CaseFileError` naming the key and the file.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ._atomic import atomic_write_text
from .errors import MbtopoError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["CaseFileError", "load_case", "run_case", "FORMATS"]

FORMATS = ("openfoam", "blockmesh", "cgns", "plot3d", "vtk", "su2", "gmsh")


class CaseFileError(MbtopoError, ValueError):
    """A case file that cannot be read, or has an unknown key or a bad value."""


_SCHEMA: dict[str, dict[str, tuple[type | tuple[type, ...], Any]]] = {
    "geometry": {"elements": (list, []), "names": (list, None), "farfield": (str, "box:20"), "deploy": (dict, {})},
    "topology": {"source": (str, None), "p": (int, None), "builder_args": (dict, {})},
    "process": {"enabled": (bool, True), "method": (str, "lbfgs"), "kv": ((int, float), 0.001),
                "ks": ((int, float), 1.0), "ke": ((int, float), 0.001), "trials_per_curve": (int, 15_000),
                "seed": (int, 0), "expansion": (str, "paper"), "slide_boundary": (bool, False)},
    "grid": {"enabled": (bool, True), "max_cells": (int, 20_000), "wall_spacing": ((int, float), 1e-5),
             "smooth": (bool, True)},
    "export": {"formats": (list, []), "plots": (bool, True)},
}
_REQUIRED_TABLES = ("topology",)


def _builders() -> dict[str, Callable[..., Any]]:
    from .gallery import shapes
    from .topology import examples

    return {"example:two_block_shape": examples.two_block_shape, "example:o8_naca0012": examples.o8_naca0012,
            "example:c3_naca0012": examples.c3_naca0012, "gallery:two_block_at": shapes.two_block_at,
            "gallery:nozzle_plume": shapes.nozzle_plume, "gallery:cavity": shapes.cavity,
            "gallery:marine_hull": shapes.marine_hull, "gallery:williams": shapes.williams,
            "gallery:high_lift_30p30n": shapes.high_lift_30p30n}


def load_case(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read and check a TOML case file; return it with every default filled in.

    Relative paths (``geometry.elements``, a topology file ``source``) are resolved against the
    case file's folder. ``spec["file"]`` is the case file.

    Raises
    ------
    CaseFileError
        The file is missing or not TOML, a table or key is unknown, a value has the wrong type
        or is out of range; the message names the key and the file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as d:
    ...     f = pathlib.Path(d) / "c.toml"
    ...     _ = f.write_text('[topology]\\nsource = "example:o8_naca0012"\\np = 10\\n[grid]\\ncells = 5\\n')
    ...     load_case(f)
    Traceback (most recent call last):
    ...
    mbtopo.pipeline.CaseFileError: ...c.toml: unknown key grid.cells (known: enabled, max_cells, wall_spacing, smooth)
    """
    f = Path(path)
    try:
        raw = tomllib.loads(f.read_text(encoding="utf-8"))
    except FileNotFoundError as exc:
        raise CaseFileError(f"{f}: case file not found") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise CaseFileError(f"{f}: cannot read the case file: {exc}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise CaseFileError(f"{f}: not valid TOML: {exc}") from exc
    return case_from_dict(raw, f)


def case_from_dict(raw: dict[str, Any], source: str | os.PathLike[str]) -> dict[str, Any]:
    """Check a case given as a dict (the TOML tables); return it with every default filled in.

    ``source`` names the case in messages, and relative paths are resolved against its folder
    (a sweep passes its sweep file). Raises :class:`CaseFileError` like :func:`load_case`.

    Examples
    --------
    >>> spec = case_from_dict({"topology": {"source": "example:two_block_shape", "p": 8}}, "sweep.toml")
    >>> spec["topology"]["p"], spec["grid"]["enabled"]
    (8, True)
    """
    f = Path(source)
    spec: dict[str, Any] = {"file": f}
    for table in raw:
        if table not in _SCHEMA and table != "case":
            raise CaseFileError(f"{f}: unknown table [{table}] (known: case, {', '.join(_SCHEMA)})")
    spec["case"] = raw.get("case", {})
    for table, keys in _SCHEMA.items():
        given = raw.get(table, {})
        if not isinstance(given, dict):
            raise CaseFileError(f"{f}: {table} must be a table")
        if table in _REQUIRED_TABLES and table not in raw:
            raise CaseFileError(f"{f}: missing table [{table}]")
        out = {}
        for k, v in given.items():
            if k not in keys:
                raise CaseFileError(f"{f}: unknown key {table}.{k} (known: {', '.join(keys)})")
            typ = keys[k][0]
            if isinstance(v, bool) and typ is not bool or not isinstance(v, typ):
                raise CaseFileError(f"{f}: {table}.{k} = {v!r} has the wrong type "
                                    f"(expected {getattr(typ, '__name__', 'a number')})")
            out[k] = v
        for k, (_t, default) in keys.items():
            out.setdefault(k, default)
        spec[table] = out
    _check_values(spec, f)
    return spec


def _check_values(spec: dict[str, Any], f: Path) -> None:
    base = f.parent
    g, t, pr, gr = spec["geometry"], spec["topology"], spec["process"], spec["grid"]
    g["elements"] = [base / e for e in g["elements"]]
    src = t["source"]
    if src is None:
        raise CaseFileError(f"{f}: missing key topology.source (a topology .json file, \"auto\", or a builder "
                            f"such as \"example:o8_naca0012\")")
    if src != "auto" and ":" in src and not src.endswith(".json"):
        if src not in _builders():
            raise CaseFileError(f"{f}: topology.source = {src!r} is not a known builder ({', '.join(_builders())})")
    elif src != "auto":
        t["source"] = base / src
    _check_deploy(g, f)
    if src == "auto" and not g["elements"]:
        raise CaseFileError(f"{f}: topology.source = \"auto\" needs geometry.elements")
    if t["p"] is not None and t["p"] < 2:
        raise CaseFileError(f"{f}: topology.p = {t['p']} must be at least 2")
    from .process import METHODS

    if pr["method"] not in METHODS:
        raise CaseFileError(f"{f}: process.method = {pr['method']!r} is not one of {', '.join(METHODS)}")
    for k in ("kv", "ks", "ke"):
        if not pr[k] >= 0:
            raise CaseFileError(f"{f}: process.{k} = {pr[k]!r} must be >= 0")
    if pr["trials_per_curve"] < 0:
        raise CaseFileError(f"{f}: process.trials_per_curve = {pr['trials_per_curve']} must be >= 0")
    if gr["max_cells"] < 1 or not gr["wall_spacing"] > 0:
        raise CaseFileError(f"{f}: grid.max_cells must be >= 1 and grid.wall_spacing > 0")
    for fmt in spec["export"]["formats"]:
        if fmt not in FORMATS:
            raise CaseFileError(f"{f}: export.formats has {fmt!r}; known formats: {', '.join(FORMATS)}")


_DEPLOY_KEYS = {"relative_to": str, "kind": str, "deflection_deg": (int, float), "gap": (int, float),
                "overlap": (int, float)}


def _check_deploy(g: dict[str, Any], f: Path) -> None:
    if g["names"] is not None and len(g["names"]) != len(g["elements"]):
        raise CaseFileError(f"{f}: geometry.names has {len(g['names'])} names for {len(g['elements'])} elements")
    names = g["names"] if g["names"] is not None else [Path(e).stem for e in g["elements"]]
    g["deploy"] = {n: dict(d) if isinstance(d, dict) else d for n, d in g["deploy"].items()}
    for name, d in g["deploy"].items():
        where = f"{f}: geometry.deploy.{name}"
        if name not in names:
            raise CaseFileError(f"{where}: no element named {name!r} (elements: {', '.join(map(str, names))})")
        if not isinstance(d, dict):
            raise CaseFileError(f"{where} must be a table (relative_to, kind, deflection_deg, gap, overlap)")
        for k, v in d.items():
            if k not in _DEPLOY_KEYS:
                raise CaseFileError(f"{where}: unknown key {k} (known: {', '.join(_DEPLOY_KEYS)})")
            if isinstance(v, bool) or not isinstance(v, _DEPLOY_KEYS[k]):
                raise CaseFileError(f"{where}.{k} = {v!r} has the wrong type")
        missing = [k for k in _DEPLOY_KEYS if k != "kind" and k not in d]
        if missing:
            raise CaseFileError(f"{where}: missing {', '.join(missing)}")
        d.setdefault("kind", "flap")
        if d["kind"] not in ("flap", "slat"):
            raise CaseFileError(f"{where}.kind = {d['kind']!r} must be \"flap\" or \"slat\"")
        if d["relative_to"] not in names or d["relative_to"] == name:
            raise CaseFileError(f"{where}.relative_to = {d['relative_to']!r} must name another element")
        if d["relative_to"] in g["deploy"]:
            raise CaseFileError(f"{where}.relative_to = {d['relative_to']!r} is itself deployed; deploy relative "
                                f"to a fixed element")


def domain(spec: dict[str, Any]) -> Any:
    """The domain of a checked case: the elements read, deployed (``geometry.deploy``), in the far field."""
    from .geometry import Domain, deploy, parse_farfield, read_airfoil

    g = spec["geometry"]
    names = g["names"] if g["names"] is not None else [Path(e).stem for e in g["elements"]]
    loops = {n: read_airfoil(e, n) for n, e in zip(names, g["elements"])}
    for n, d in g["deploy"].items():
        loops[n] = deploy(loops[n], loops[d["relative_to"]], float(d["deflection_deg"]), float(d["gap"]),
                          float(d["overlap"]), kind=d["kind"], name=n)
    return Domain.with_farfield([loops[n] for n in names], parse_farfield(g["farfield"]))


def _topology(spec: dict[str, Any], reuse: Any = None) -> tuple[Any, str, str]:
    """(topology, source, why): source is "reused", "repaired", "generated", "fallback" (auto) or "given"."""
    from .topology import load

    t, g = spec["topology"], spec["geometry"]
    src = t["source"]
    kwargs = dict(t["builder_args"])
    if t["p"] is not None:
        kwargs["p"] = t["p"]
    if reuse is not None and src != "auto":
        raise CaseFileError(f"{spec['file']}: reusing a topology needs topology.source = \"auto\", not {src!r}")
    if isinstance(src, Path):
        return load(src), "given", ""
    if src == "auto":
        from .topology.reuse import reuse_or_generate

        parent = load(reuse) if isinstance(reuse, (str, os.PathLike)) else reuse
        return reuse_or_generate(parent, domain(spec), **kwargs)
    try:
        return _builders()[src](**kwargs), "given", ""
    except TypeError as exc:
        raise CaseFileError(f"{spec['file']}: topology.builder_args do not fit {src}: {exc}") from exc


def _bar(total: int, desc: str, enabled: bool, unit: str = "trial") -> Any:
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, disable=not enabled, unit=unit, leave=False, file=sys.stderr)


def _near_window(dom: Any) -> tuple[float, float, float, float] | None:
    """The elements' window (:func:`mbtopo.plot.elements_window`) when the far field dwarfs
    it (``PLOT_NEAR_VIEW_RATIO``), else None."""
    from . import constants, plot

    if not dom.elements:
        return None
    x0, y0, x1, y1 = plot.elements_window(dom)
    return (x0, y0, x1, y1) if dom.diagonal > constants.PLOT_NEAR_VIEW_RATIO * math.hypot(x1 - x0, y1 - y0) else None


def run_case(spec: dict[str, Any] | str | os.PathLike[str], out: str | os.PathLike[str], *,
             progress: bool = True, echo: Callable[..., Any] = print, reuse: Any = None) -> dict[str, Any]:
    """Run a case (a file or a :func:`load_case` result) into folder ``out``; return its summary.

    ``reuse`` (a Topology or a topology file, for ``topology.source = "auto"``) is mapped onto
    the case's domain (:func:`mbtopo.topology.reuse.map_topology`) and processed instead of a
    new topology; a mapping that is not valid is repaired, and if that fails a new one is
    generated. The summary's ``topology_source`` says which: ``reused``, ``repaired`` (reused
    after the repair), ``fallback`` (with ``reuse_error``), ``generated`` (auto, nothing to
    reuse) or ``given``; ``timing`` holds the seconds of the
    stages (``topology``, ``process``, ``grid``, ``total``).

    Writes ``domain.png``, ``topology.json``/``.png``, ``processed.json``/``.png`` (the overlay),
    ``grid.npz``, one export per format and ``summary.json``; prints a summary table.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as d:
    ...     f = pathlib.Path(d) / "c.toml"
    ...     _ = f.write_text('[topology]\\nsource = "example:two_block_shape"\\np = 8\\n'
    ...                      '[grid]\\nmax_cells = 400\\n[export]\\nformats = ["vtk"]\\n')
    ...     s = run_case(f, pathlib.Path(d) / "out", progress=False, echo=lambda *a: None)
    >>> s["n_blocks"], s["after"]["total"] < s["before"]["total"], s["exports"]["vtk"]
    (2, True, 'grid.vtm')
    """
    from . import constants, io, plot
    from .grid import generate
    from .grid.quality import quality_and_worst_cells
    from .process import Weights, optimise

    spec = load_case(spec) if not isinstance(spec, dict) else spec
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    topo, topo_source, why = _topology(spec, reuse)
    topo = topo.validate()
    timing = {"topology": time.perf_counter() - t0}
    plots = spec["export"]["plots"]
    if plots:
        plot.save(plot.domain(topo.domain), folder / "domain.png")
    topo.save(folder / "topology.json")
    angles = topo.n_blocks <= constants.PLOT_ANGLE_LABELS_MAX_BLOCKS
    near = _near_window(topo.domain)
    if plots:
        plot.save(plot.topology(topo, show_angles=angles), folder / "topology.png")
        if near is not None:
            plot.save(plot.topology(topo, show_angles=angles, window=near), folder / "topology_near.png")
    summary: dict[str, Any] = {"case": str(spec["file"]), "n_blocks": topo.n_blocks, "p": topo.p,
                               "topology_source": topo_source, "reuse_error": why}
    pr = spec["process"]
    t1 = time.perf_counter()
    if pr["enabled"]:
        w = Weights(kv=float(pr["kv"]), ks=float(pr["ks"]), ke=float(pr["ke"]), expansion=pr["expansion"])
        n_int = int(topo.kernel_arrays()["curve_interior"].sum())
        budget = pr["trials_per_curve"] * max(n_int, 1) if pr["method"] != "lbfgs" else 0
        with _bar(budget or None, f"processing ({pr['method']})", progress,
                  unit="iteration" if pr["method"] == "lbfgs" else "trial") as bar:
            def cb(trials: int, accepted: int, c: float) -> bool:
                bar.n = trials
                bar.set_postfix(C_t=f"{c:.4g}", refresh=True)
                return True

            res = optimise(topo, w, pr["method"], seed=pr["seed"], trials_per_curve=pr["trials_per_curve"],
                           progress=cb, slide_boundary=pr["slide_boundary"])
        topo1 = res.topology
        summary.update(before={"total": res.initial.total, "cv": res.initial.cv, "cs": res.initial.cs, "ce": res.initial.ce},
                       after={"total": res.final.total, "cv": res.final.cv, "cs": res.final.cs, "ce": res.final.ce},
                       status=res.status, process_iterations=res.trials)
        echo(res.table())
    else:
        topo1 = topo
    timing["process"] = time.perf_counter() - t1
    topo1.save(folder / "processed.json")
    if plots:
        plot.save(plot.overlay(topo, topo1), folder / "processed.png")
        if near is not None:
            plot.save(plot.overlay(topo, topo1, window=near), folder / "processed_near.png")
    exports: dict[str, str] = {}
    gr = spec["grid"]
    grid = None
    t2 = time.perf_counter()
    if gr["enabled"]:
        with _bar(1, "grid", progress, unit="grid") as bar:
            grid = generate(topo1, wall_spacing=float(gr["wall_spacing"]), max_cells=gr["max_cells"], smooth=gr["smooth"])
            bar.update(1)
        grid.save(folder / "grid.npz")
        q, worst = quality_and_worst_cells(grid)
        summary.update(n_cells=int(q["n_cells"]), min_jacobian=q["min_jacobian"],
                       max_non_orthogonality_deg=q["max_non_orthogonality_deg"], max_skewness=q["max_skewness"],
                       max_aspect_ratio=q["max_aspect_ratio"],
                       worst={k: worst[k] for k in ("max_skewness", "max_non_orthogonality_deg", "max_aspect_ratio")
                              if k in worst})
    timing["grid"] = time.perf_counter() - t2
    for fmt in spec["export"]["formats"]:
        if fmt == "blockmesh":
            bad = io.rejected_blocks(topo1)
            if bad:  # a property of the processed layout, not of the case file: say so and go on
                reason = (f"not written: blockMesh would reject {len(bad)} processed blocks (first {bad[0]}: "
                          "their corner vertices are too far from a convex quad); the openfoam export "
                          "(polyMesh) has the grid")
                summary.setdefault("export_skipped", {})[fmt] = reason
                echo(f"blockmesh: {reason}")
                continue
            exports[fmt] = os.path.relpath(str(io.write_blockmeshdict(topo1, folder / "blockmesh", cells=gr["max_cells"],
                                                      wall_spacing=float(gr["wall_spacing"]), overwrite=True)), folder)
            continue
        if grid is None:
            raise CaseFileError(f"{spec['file']}: export.formats has {fmt!r}, which needs the grid (grid.enabled = true)")
        writers = {"openfoam": lambda: io.write_polymesh(grid, folder / "openfoam", overwrite=True),
                   "cgns": lambda: io.write_cgns(grid, folder / "grid.cgns", overwrite=True),
                   "plot3d": lambda: io.write_plot3d(grid, folder / "grid.xyz", overwrite=True)[0],
                   "vtk": lambda: io.write_vtk(grid, folder / "grid.vtm", overwrite=True),
                   "su2": lambda: io.write_su2(grid, folder / "grid.su2", overwrite=True),
                   "gmsh": lambda: io.write_gmsh(grid, folder / "grid.msh", overwrite=True)}
        exports[fmt] = os.path.relpath(str(writers[fmt]()), folder)
    summary["exports"] = exports
    summary["seconds"] = time.perf_counter() - t0
    summary["timing"] = {**timing, "total": summary["seconds"]}
    atomic_write_text(folder / "summary.json", json.dumps(summary, indent=2, default=str) + "\n")
    rows = [("blocks", summary["n_blocks"]), ("p", summary["p"])]
    if "after" in summary:
        rows += [("C_t before", f"{summary['before']['total']:.6g}"), ("C_t after", f"{summary['after']['total']:.6g}")]
    if "n_cells" in summary:
        # OpenFOAM's checkMesh fails skewness above 4 and aspect ratio above 1000; `mbtopo check
        # grid.npz` says where the worst cells are
        def at(key: str) -> str:
            w = summary["worst"].get(key)
            return f"  (block {w['block']} near ({w['xy'][0]:.4g}, {w['xy'][1]:.4g}))" if w else ""

        rows += [("cells", summary["n_cells"]), ("min Jacobian", f"{summary['min_jacobian']:.3g}"),
                 ("max skewness", f"{summary['max_skewness']:.3g}{at('max_skewness')}"),
                 ("max non-orth.", f"{summary['max_non_orthogonality_deg']:.1f} deg{at('max_non_orthogonality_deg')}"),
                 ("max aspect", f"{summary['max_aspect_ratio']:.3g}{at('max_aspect_ratio')}")]
    rows += [(f"export {k}", v) for k, v in exports.items()] + [("seconds", f"{summary['seconds']:.2f}"),
                                                                ("folder", str(folder))]
    echo("\n".join(f"{k:<16s}{v}" for k, v in rows))
    return summary

"""Geometries for the automatic-topology tests and gallery (built here, not read from files)."""

from __future__ import annotations

import numpy as np

from mbtopo.geometry import Domain, Loop


def circle_in_channel(n: int = 64) -> Domain:
    """A 10 x 2 channel with a cylinder of radius 0.3 at the origin."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    cyl = Loop("cylinder", np.column_stack([0.3 * np.cos(t), 0.3 * np.sin(t)]))
    box = Loop("channel", [[-4, -1], [6, -1], [6, 1], [-4, 1]], kind="outer")
    return Domain(box, [cyl])


def cavity(r: float = 0.25, n: int = 12) -> Domain:
    """Channel floor with a 2 x 1 rectangular cut-out whose downstream lip is a quarter circle."""
    a = np.linspace(np.pi, np.pi / 2, n)[1:-1]
    lip = np.column_stack([2 + r + r * np.cos(a), -r + r * np.sin(a)])
    pts = [[-3, 0], [0, 0], [0, -1], [2, -1], [2, -r], *lip.tolist(), [2 + r, 0], [6, 0], [6, 2], [-3, 2]]
    return Domain(Loop("cavity", pts, kind="outer"))


def nozzle() -> Domain:
    """A 2-D nozzle: two tapered walls with sharp exit lips inside a box (the plume downstream)."""
    upper = Loop("upper_wall", [[0, 0.6], [1.5, 0.45], [3, 0.35], [1.5, 0.6], [0, 0.75]])
    lower = Loop("lower_wall", [[0, -0.6], [0, -0.75], [1.5, -0.6], [3, -0.35], [1.5, -0.45]])
    box = Loop("box", [[-3, -4], [12, -4], [12, 4], [-3, 4]], kind="outer")
    return Domain(box, [upper, lower])


def uiuc_dir():
    """The airfoil database folder of the installed aerosandbox package (None if not installed)."""
    import importlib.util
    from pathlib import Path

    spec = importlib.util.find_spec("aerosandbox")
    if spec is None or spec.origin is None:
        return None
    d = Path(spec.origin).parent / "geometry" / "airfoil" / "airfoil_database"
    return d if d.is_dir() else None


def uiuc_outcome(path, p: int = 3, o_layer: bool = False) -> tuple[str, str]:
    """``("valid", "")``, ``("bad_file", message)`` or ``("fail", message)`` for one aerofoil file.

    The aerofoil is read with :func:`mbtopo.geometry.read_airfoil` (an
    ``InvalidGeometryError`` there is a bad file, a clear error), put in a ``box:5`` far field and
    given to ``generate`` (with ``o_layer``); any ``TopologyError`` or other exception from ``generate`` or an
    invalid result is a failure.
    """
    from mbtopo.errors import InvalidGeometryError
    from mbtopo.geometry import read_airfoil
    from mbtopo.topology import generate

    try:
        loop = read_airfoil(path)
        dom = Domain.with_farfield([loop], "box:5")
    except InvalidGeometryError as exc:
        return "bad_file", str(exc)
    try:
        topo = generate(dom, p=p, o_layer=o_layer)
    except Exception as exc:  # noqa: BLE001 - every exception of generate is a failure
        return "fail", f"{type(exc).__name__}: {exc}"
    errs = topo.errors()
    if errs:
        return "fail", f"invalid result: {errs[0]}"
    return "valid", ""

"""The main job behind ``make demo``: the bundled 30P-30N section from files to an OpenFOAM case.

1. Read the three elements, build and validate the domain in a box far field, compute its exact
   medial axis and draw it.
2. The whole pipeline (``mbtopo run``) on the same files: the automatic block topology, topology
   processing with the paper's weights (L-BFGS), the multiblock grid with a 1e-5 chord wall
   spacing and elliptic smoothing, and the exports: an OpenFOAM case (polyMesh written directly)
   and a VTK multiblock file for ParaView. No blockMeshDict: blockMesh builds each block from its
   four corners, and processing leaves some blocks valid only through their curved sides, which
   blockMesh rejects (:func:`mbtopo.io.rejected_blocks`).
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any

from . import plot
from ._atomic import atomic_write_text
from .geometry import Domain, box

__all__ = ["bundled_30p30n", "run_demo"]

_DATA = Path(__file__).parent / "data" / "30p30n"

_CASE = """\
# The demo's pipeline: 30P-30N from geometry alone (written by mbtopo.demo).
[geometry]
elements = [{files}]
names = ["slat", "main", "flap"]
farfield = "box:{chords:g}"
[topology]
source = "auto"
p = {p}
[process]
method = "lbfgs"
[grid]
max_cells = 20000
wall_spacing = 1e-5
[export]
formats = ["openfoam", "vtk"]
"""


def bundled_30p30n() -> list[Path]:
    """Paths of the bundled 30P-30N element files: slat, main, flap.

    Examples
    --------
    >>> [p.name for p in bundled_30p30n()]
    ['30P-30N-Slat-raw.dat', '30P-30N-Main-raw.dat', '30P-30N-Flap-raw.dat']
    """
    return [_DATA / f"30P-30N-{part}-raw.dat" for part in ("Slat", "Main", "Flap")]


def _medial(folder: Path, chords: float, echo: Any) -> dict[str, Any]:
    from .medial import medial_axis
    from .medial import plot as medial_plot

    dom = Domain.from_files(bundled_30p30n(), farfield=box(chords=chords), names=["slat", "main", "flap"])
    echo(f"30P-30N: {len(dom.elements)} elements, {sum(len(e) for e in dom.elements)} points, "
         f"far field box:{chords:g}")
    t = time.perf_counter()
    graph = medial_axis(dom)
    t_medial = time.perf_counter() - t
    fig = plot.domain(dom)
    ax = fig.axes[0]
    medial_plot(graph, dom, ax=ax)
    ax.set_xlim(-0.15, 1.25)
    ax.set_ylim(-0.35, 0.25)
    ax.set_title(f"30P-30N: medial axis ({graph.n_chains} chains, {t_medial * 1e3:.0f} ms)")
    png = plot.save(fig, folder / "30p30n_medial.png")
    echo(f"  medial axis: {graph.n_nodes} nodes in {t_medial * 1e3:.0f} ms")
    return {"elements": [e.name for e in dom.elements], "farfield": f"box:{chords:g}",
            "medial_nodes": graph.n_nodes, "medial_seconds": t_medial, "figure": png.name}


def run_demo(out: str | os.PathLike[str] = "out", *, chords: float = 20.0, p: int = 10, echo: Any = print,
             progress: bool = True) -> dict:
    """Run the main job into folder ``out`` and return its summary (also ``summary.json``).

    The pipeline's own files (case.toml, topology.json, processed.json, grid.npz, figures and
    exports) are in ``out/30p30n``.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     s = run_demo(d, echo=lambda *a: None, progress=False)
    >>> r = s["pipeline"]
    >>> r["after"]["total"] < r["before"]["total"], r["min_jacobian"] > 0, sorted(r["exports"])
    (True, True, ['openfoam', 'vtk'])
    """
    from .pipeline import run_case

    t0 = time.perf_counter()
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    medial = _medial(folder, chords, echo)
    case = folder / "30p30n" / "case.toml"
    case.parent.mkdir(parents=True, exist_ok=True)
    files = ", ".join(json.dumps(str(f)) for f in bundled_30p30n())
    atomic_write_text(case, _CASE.format(files=files, chords=chords, p=p))
    echo(f"30P-30N from geometry alone: automatic topology (p = {p}), processing, grid, exports")
    run = run_case(case, case.parent, progress=progress, echo=echo)
    summary = {"medial": medial, "pipeline": run, "seconds": time.perf_counter() - t0}
    atomic_write_text(folder / "summary.json", json.dumps(summary, indent=2, default=str) + "\n")
    sub = case.parent
    echo(f"figures: {folder}/30p30n_medial.png, {sub}/topology.png, {sub}/processed.png (and *_near.png, the elements close up)")
    echo(f"OpenFOAM case: {sub}/openfoam (polyMesh, run checkMesh there); where the grid's worst cells are: "
         f"mbtopo check {sub}/grid.npz")
    echo(f"ParaView: {sub}/grid.vtm; everything in {time.perf_counter() - t0:.0f} s")
    return summary

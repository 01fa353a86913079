"""The main job behind ``make demo``: the bundled 30P-30N section, then a processed grid.

1. 30P-30N (bundled): read the three elements, build and validate the domain in a box far
   field, compute its exact medial axis and the automatic block topology, and draw them.
2. The paper's 8-block O-type NACA0012 topology (Fig. 11) through the rest of the pipeline
   (``mbtopo run``): topology processing with the paper's weights, the multiblock grid with a
   1e-5 chord wall spacing, and an OpenFOAM case (polyMesh and blockMeshDict).

The automatic 30P-30N topology is not processed here: at p = 30 it has about 2,000 blocks and
processing takes minutes (docs/automatic-topology.md).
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
from .topology.report import check_report

__all__ = ["bundled_30p30n", "run_demo"]

_DATA = Path(__file__).parent / "data" / "30p30n"

_O8_CASE = """\
# The demo's second part: the paper's 8-block O-type NACA0012 topology, processed and gridded.
[topology]
source = "example:o8_naca0012"
p = 20
[process]
method = "lbfgs"
[grid]
max_cells = 20000
wall_spacing = 1e-5
[export]
formats = ["openfoam", "blockmesh", "vtk"]
"""


def bundled_30p30n() -> list[Path]:
    """Paths of the bundled 30P-30N element files: slat, main, flap.

    Examples
    --------
    >>> [p.name for p in bundled_30p30n()]
    ['30P-30N-Slat-raw.dat', '30P-30N-Main-raw.dat', '30P-30N-Flap-raw.dat']
    """
    return [_DATA / f"30P-30N-{part}-raw.dat" for part in ("Slat", "Main", "Flap")]


def _high_lift(folder: Path, chords: float, p: int, echo: Any) -> dict[str, Any]:
    from .medial import medial_axis
    from .medial import plot as medial_plot
    from .topology import generate

    dom = Domain.from_files(bundled_30p30n(), farfield=box(chords=chords), names=["slat", "main", "flap"])
    echo(f"30P-30N: {len(dom.elements)} elements, {sum(len(e) for e in dom.elements)} points, "
         f"far field box:{chords:g}")
    t = time.perf_counter()
    graph = medial_axis(dom)
    t_medial = time.perf_counter() - t
    t = time.perf_counter()
    topo = generate(dom, p=p)
    t_topo = time.perf_counter() - t
    report = check_report(topo)
    topo.save(folder / "30p30n_topology.json")
    view = (-0.15, -0.35, 1.25, 0.25)
    fig = plot.domain(dom)
    ax = fig.axes[0]
    medial_plot(graph, dom, ax=ax)
    ax.set_xlim(view[0], view[2])
    ax.set_ylim(view[1], view[3])
    ax.set_title(f"30P-30N: medial axis ({graph.n_chains} chains, {t_medial * 1e3:.0f} ms)")
    medial_png = plot.save(fig, folder / "30p30n_medial.png")
    fig = plot.topology(topo)
    ax = fig.axes[0]
    ax.set_xlim(view[0], view[2])
    ax.set_ylim(view[1], view[3])
    ax.set_title(f"30P-30N: automatic topology, {topo.n_blocks} blocks (close up)")
    topo_png = plot.save(fig, folder / "30p30n_topology.png")
    echo(f"  medial axis {graph.n_nodes} nodes in {t_medial * 1e3:.0f} ms; automatic topology "
         f"{topo.n_blocks} blocks, valid={report['valid']}, in {t_topo:.1f} s")
    return {"elements": [e.name for e in dom.elements], "farfield": f"box:{chords:g}",
            "medial_nodes": graph.n_nodes, "medial_seconds": t_medial, "topology_blocks": topo.n_blocks,
            "topology_valid": report["valid"], "topology_seconds": t_topo,
            "figures": [medial_png.name, topo_png.name], "topology": "30p30n_topology.json"}


def run_demo(out: str | os.PathLike[str] = "out", *, chords: float = 20.0, p: int = 10, echo: Any = print,
             progress: bool = True) -> dict:
    """Run the main job into folder ``out`` and return its summary (also ``summary.json``).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     s = run_demo(d, echo=lambda *a: None, progress=False)
    >>> s["high_lift"]["topology_valid"], s["o8"]["after"]["total"] < s["o8"]["before"]["total"]
    (True, True)
    """
    from .pipeline import run_case

    t0 = time.perf_counter()
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    high_lift = _high_lift(folder, chords, p, echo)
    case = folder / "o8" / "case.toml"
    case.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(case, _O8_CASE)
    echo("NACA0012, hand-made 8-block O-type topology: processing, grid, exports")
    o8 = run_case(case, folder / "o8", progress=progress, echo=echo)
    summary = {"high_lift": high_lift, "o8": o8, "seconds": time.perf_counter() - t0}
    atomic_write_text(folder / "summary.json", json.dumps(summary, indent=2, default=str) + "\n")
    echo(f"figures: {folder}/30p30n_medial.png, {folder}/30p30n_topology.png, {folder}/o8/processed.png")
    echo(f"OpenFOAM case: {folder}/o8/openfoam (polyMesh), {folder}/o8/blockmesh (blockMeshDict)")
    return summary

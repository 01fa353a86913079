"""The main job behind ``make demo``: the bundled 30P-30N case, end to end as far as it goes.

What it runs now: read the three bundled 30P-30N elements, build and validate the domain in a
box far field, and draw it next to a hand-made block topology (the 8-block O-type NACA0012 of
the paper's Fig. 11) that is built, validated and saved. Later stages of the pipeline extend
this job; its output folder layout stays the same.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from . import plot
from ._atomic import atomic_write_text
from .geometry import Domain, box
from .topology import examples
from .topology.report import check_report

__all__ = ["bundled_30p30n", "run_demo"]

_DATA = Path(__file__).parent / "data" / "30p30n"


def bundled_30p30n() -> list[Path]:
    """Paths of the bundled 30P-30N element files: slat, main, flap.

    Examples
    --------
    >>> [p.name for p in bundled_30p30n()]
    ['30P-30N-Slat-raw.dat', '30P-30N-Main-raw.dat', '30P-30N-Flap-raw.dat']
    """
    return [_DATA / f"30P-30N-{part}-raw.dat" for part in ("Slat", "Main", "Flap")]


def run_demo(out: str | os.PathLike[str] = "out", *, chords: float = 20.0, echo=print) -> dict:
    """Run the main job into folder ``out`` and return its summary.

    Writes ``domain.png`` (the 30P-30N domain, whole and close up), ``o8_topology.json`` and
    ``o8_topology.png`` (the hand-made topology) and ``summary.json``.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     s = run_demo(d, echo=lambda *a: None)
    >>> s["domain"]["elements"], s["topology"]["valid"]
    (['slat', 'main', 'flap'], True)
    """
    t0 = time.perf_counter()
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    names = ["slat", "main", "flap"]
    dom = Domain.from_files(bundled_30p30n(), farfield=box(chords=chords), names=names)
    echo(f"30P-30N: {len(dom.elements)} elements, "
         f"{sum(len(e) for e in dom.elements)} points, far field box:{chords:g}, area {dom.area:.6g}")

    fig = plot.domain(dom)
    ax = fig.axes[0]
    ax.set_xlim(-0.15, 1.25)
    ax.set_ylim(-0.35, 0.25)
    ax.set_title("30P-30N three-element section (close up; far field box:%g)" % chords)
    domain_png = plot.save(fig, folder / "domain.png")

    topo = examples.o8_naca0012(p=20)
    topo.validate()
    topo_json = folder / "o8_topology.json"
    topo.save(topo_json)
    report = check_report(topo)
    fig = Figure(figsize=(12.0, 5.5), dpi=110)
    FigureCanvasAgg(fig)
    whole, close = fig.subplots(1, 2)
    for ax in (whole, close):
        ax.set_aspect("equal")
    plot.topology(topo, ax=whole)
    whole.set_title("hand-made 8-block O-type topology, NACA0012")
    plot.topology(topo, ax=close, show_angles=True)
    close.set_xlim(-0.4, 1.4)
    close.set_ylim(-0.6, 0.6)
    close.set_title("close up, with corner angles")
    topo_png = plot.save(fig, folder / "o8_topology.png")
    echo(f"O8 topology: {report['n_blocks']} blocks, valid={report['valid']}, corner angles "
         f"{report['corner_angles_deg']['min']:.1f}-{report['corner_angles_deg']['max']:.1f} deg")

    summary = {
        "domain": {"elements": [e.name for e in dom.elements], "area": dom.area,
                   "farfield": f"box:{chords:g}", "figure": domain_png.name},
        "topology": {"file": topo_json.name, "figure": topo_png.name, "valid": report["valid"],
                     "n_blocks": report["n_blocks"], "corner_angles_deg": report["corner_angles_deg"]},
        "seconds": time.perf_counter() - t0,
    }
    atomic_write_text(folder / "summary.json", json.dumps(summary, indent=2) + "\n")
    echo(f"wrote {domain_png}, {topo_png}, {topo_json}, {folder / 'summary.json'}")
    return summary

"""Figures of docs/automatic-topology.md: every Must-show case generated and processed.

For each case of ``tests/test_autotopo_generate.py``: ``generate(p)``, then
``optimise(Weights(), method="lbfgs", slide_boundary=True)`` (the settings of
``tests/test_autotopo_targets.py``); prints a markdown table (blocks, free-vertex valences,
corner angles at non-singular vertices before -> after, mean abs(theta - 90) at 4-valent
vertices, C_t, CPU times) and, with ``--figures``, writes ``docs/figures/autotopo_<case>.png``
(before | after). ``--o-layer`` generates with ``o_layer=True``, ``--cleanup`` chooses
``generate(cleanup=...)``; ``--grid`` also tries
``mbtopo.grid.generate(wall_spacing=1e-5, max_cells=20000)`` on the generated and the processed
topology (``ok`` or the start of the ``GridError``). Run with
``python benchmarks/measure_autotopo.py`` (never by the tests).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from autotopo_targets import corner_figures, process  # noqa: E402
from test_autotopo_generate import CASES  # noqa: E402

from mbtopo.topology import generate  # noqa: E402
from mbtopo.topology.report import valence_histogram  # noqa: E402


def _fmt(f: dict) -> str:
    return f"{f['min']:.1f} / {f['max']:.1f} / {f['outside']} / {f['mean4']:.1f}"


def _grid(topo) -> str:
    """``ok (cells, CPU s)`` or the start of the GridError of the 1e-5 wall-spacing grid."""
    from mbtopo.errors import GridError
    from mbtopo.grid import generate as grid

    t0 = time.process_time()
    try:
        g = grid(topo, wall_spacing=1e-5, max_cells=20000)
    except GridError as exc:
        return f"GridError: {str(exc)[:90]}"
    return f"ok ({g.n_cells} cells, {time.process_time() - t0:.1f} s)"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-p", type=int, default=20, help="points per curve (20: generate's default and the targets tests')")
    ap.add_argument("--cases", default=",".join(sorted(CASES)))
    ap.add_argument("--figures", action="store_true")
    ap.add_argument("--o-layer", action="store_true", help="generate(o_layer=True)")
    ap.add_argument("--cleanup", default="valence", choices=["valence", "blocks", "none"], help="generate(cleanup=...)")
    ap.add_argument("--grid", action="store_true", help="also the 1e-5 wall-spacing grid before and after")
    a = ap.parse_args()
    extra = " grid before | grid after |" if a.grid else ""
    print("| case | blocks | free valences | generate | corners before: min / max / outside [30,150] / mean4 "
          "| after | C_t before -> after | processing |" + extra)
    print("|---|---|---|---|---|---|---|---|" + ("---|---|" if a.grid else ""))
    for name in a.cases.split(","):
        dom = CASES[name]()
        t0 = time.process_time()
        topo = generate(dom, p=a.p, o_layer=a.o_layer, cleanup=a.cleanup)
        t1 = time.process_time()
        res = process(topo)
        t2 = time.process_time()
        f0, f1 = corner_figures(topo), corner_figures(res.topology)
        val = valence_histogram(topo, "free")
        print(f"| {name} | {topo.n_blocks} | {val} | {t1 - t0:.2f} s | {_fmt(f0)} | {_fmt(f1)} "
              f"| {res.initial.total:.3f} -> {res.final.total:.3f} | {t2 - t1:.2f} s ({res.status}) |"
              + (f" {_grid(topo)} | {_grid(res.topology)} |" if a.grid else ""), flush=True)
        if a.figures:
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt

            from mbtopo import plot

            fig, axs = plt.subplots(1, 2, figsize=(13, 6))
            for ax, t, title in ((axs[0], topo, "generated"), (axs[1], res.topology, "processed")):
                plot.topology(t, ax=ax)
                ax.set_title(f"{name}: {title}, {t.n_blocks} blocks")
                if dom.elements:
                    pts = np.vstack([e.points for e in dom.elements])
                    lo, hi = pts.min(axis=0), pts.max(axis=0)
                    pad = 0.6 * (hi - lo).max()
                    ax.set_xlim(lo[0] - pad, hi[0] + pad)
                    ax.set_ylim(lo[1] - pad, hi[1] + pad)
            fig.savefig(ROOT / "docs" / "figures" / f"autotopo_{name}.png", dpi=80)
            plt.close(fig)


if __name__ == "__main__":
    main()

"""The O8/C3 processing study of docs/cost-function.md, regenerated from the code.

``python -m mbtopo.process.study`` prints the Markdown table; the tests reproduce one row.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..topology.examples import c3_naca0012, o8_naca0012
from .optimise import optimise
from .weights import Weights

__all__ = ["StudyRow", "study_row", "ring_radius", "te_corners", "main"]


@dataclass(frozen=True)
class StudyRow:
    """One processed case: corner-angle statistics, cost terms and folds."""

    case: str
    p: int
    expansion: str
    normalise_cs: bool
    max_dev_free: float  # max |theta - 90| over corners at free vertices, degrees
    te_min: float        # smallest / largest corner angle at the trailing-edge vertex, degrees
    te_max: float
    cv_excess: float
    cs: float
    ce: float
    total: float
    folds: int           # crossings + hairpins + (1 if a sub-quad is non-positive)
    ring_min: float      # O8: radii of the middle ring about (0.5, 0); nan for C3
    ring_max: float


def ring_radius(topology: Any) -> tuple[float, float]:
    """Smallest and largest distance from (0.5, 0) of the curves joining two free vertices.

    Examples
    --------
    >>> lo, hi = ring_radius(o8_naca0012(p=10))
    >>> bool(1.0 < lo <= hi < 2.0)
    True
    """
    a = topology.kernel_arrays()
    free = a["vertex_free"].astype(bool)
    ring = [c for c in range(a["points"].shape[0]) if a["curve_interior"][c] and free[a["curve_ends"][c]].all()]
    if not ring:
        return float("nan"), float("nan")
    q = a["points"][ring].reshape(-1, 2)
    r = np.hypot(q[:, 0] - 0.5, q[:, 1])
    return float(r.min()), float(r.max())


def te_corners(result_cost: Any, topology: Any) -> np.ndarray:
    """Angles (degrees) of the corners at the trailing-edge vertex (the vertex at (1, 0))."""
    a = topology.kernel_arrays()
    v = a["block_corners"][result_cost.corner_block, result_cost.corner_index]
    xy = a["vertex_xy"][v]
    return result_cost.corner_degrees[np.hypot(xy[:, 0] - 1.0, xy[:, 1]) < 1e-9]


def study_row(case: str, p: int, expansion: str = "log", normalise_cs: bool = False,
              ke: float = 1e-3) -> StudyRow:
    """Process O8 (``o8_naca0012(p)``) or C3 (``c3_naca0012(p, lean_deg=17)``) with L-BFGS.

    Weights are the paper's (k_v = k_e = 0.001, k_s = 1, radians) with the given expansion form
    and C_s normalisation.

    Examples
    --------
    >>> r = study_row("c3", p=10)
    >>> r.folds, len(r.case)
    (0, 2)
    """
    topo = o8_naca0012(p=p) if case == "o8" else c3_naca0012(p=p, lean_deg=17)
    w = Weights(ke=ke, expansion=expansion, normalise_cs=normalise_cs)
    res = optimise(topo, w)
    c = res.final
    a = topo.kernel_arrays()
    v = a["block_corners"][c.corner_block, c.corner_index]
    on_free = a["vertex_free"].astype(bool)[v]
    dev = np.abs(c.corner_degrees - 90.0)
    te = te_corners(c, topo)
    d = res.diagnostics
    lo, hi = ring_radius(res.topology) if case == "o8" else (float("nan"), float("nan"))
    return StudyRow(case=case, p=p, expansion=expansion, normalise_cs=normalise_cs,
                    max_dev_free=float(dev[on_free].max()) if on_free.any() else float("nan"),
                    te_min=float(te.min()), te_max=float(te.max()), cv_excess=c.cv_excess, cs=c.cs,
                    ce=c.ce, total=c.total,
                    folds=int(d["crossings"] + d["hairpins"] + (0 if d["min_subquad_area"] > 0 else 1)),
                    ring_min=lo, ring_max=hi)


def main() -> None:
    """Print the study table (Markdown)."""
    print("| case | p | C_e form | C_s norm. | max dev. free (deg) | TE corners (deg) | C_v excess | "
          "C_s | C_e | C_t | folds | ring radius |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for case in ("o8", "c3"):
        for p in (10, 20, 40):
            for e in ("log", "paper"):
                for n in (False, True):
                    r = study_row(case, p, e, n)
                    ring = "-" if np.isnan(r.ring_min) else f"{r.ring_min:.2f}-{r.ring_max:.2f}"
                    free = "-" if np.isnan(r.max_dev_free) else f"{r.max_dev_free:.2f}"
                    print(f"| {case.upper()} | {p} | {e} | {'yes' if n else 'no'} | {free} | "
                          f"{r.te_min:.2f}-{r.te_max:.2f} | {r.cv_excess:.4g} | {r.cs:.4g} | {r.ce:.4g} | "
                          f"{r.total:.5g} | {r.folds} | {ring} |")

    print()
    print("| k_e | ring radius, log form | ring radius, paper form |")
    print("|---|---|---|")
    for ke in (0.0, 1e-4, 1e-3, 1e-2):
        cells = []
        for e in ("log", "paper"):
            r = study_row("o8", 20, e, False, ke=ke)
            cells.append(f"{r.ring_min:.2f}-{r.ring_max:.2f}")
        print(f"| {ke:g} | {cells[0]} | {cells[1]} |")


if __name__ == "__main__":
    main()

"""Small case runners for sweeps that do not need the whole pipeline.

``pipeline_case`` runs the whole pipeline (``mbtopo run``) on a case dict: the default runner
of a sweep. ``shape_case`` processes the two-block shape-following case of the paper (Fig. 9) with the
case's wall amplitude and weights: a real, seconds-long job used to exercise sweeps.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["shape_case", "pipeline_case"]


def shape_case(case: dict[str, Any], folder: Path) -> dict[str, Any]:
    """Process ``two_block_shape(p, amp)``; save the result; return cost terms and the bulge.

    Case keys: ``p`` (10), ``amp`` (0.4), ``kv`` (0.001), ``ks`` (1), ``ke`` (0), ``method``
    ("lbfgs").
    """
    from ..errors import MbtopoError
    from ..process import Weights, optimise
    from ..topology.examples import two_block_shape

    known = {"p", "amp", "kv", "ks", "ke", "method"}
    unknown = sorted(set(case) - known)
    if unknown:
        raise MbtopoError(f"shape_case: unknown key(s) {', '.join(unknown)}")
    topo = two_block_shape(p=int(case.get("p", 10)), amp=float(case.get("amp", 0.4)))
    w = Weights(kv=float(case.get("kv", 1e-3)), ks=float(case.get("ks", 1.0)), ke=float(case.get("ke", 0.0)))
    res = optimise(topo, w, method=str(case.get("method", "lbfgs")))
    res.topology.save(folder / "processed.json")
    shared = [c for c in range(res.topology.n_curves) if res.topology.curve_kind(c) == "interior"][0]
    bulge = float(res.topology.points_of(shared)[:, 0].max() - 1.0)
    return {"cost": {"total": res.final.total, "cv": res.final.cv, "cs": res.final.cs, "ce": res.final.ce},
            "bulge": bulge, "crossings": res.diagnostics["crossings"], "status_optimiser": res.status}


def pipeline_case(case: dict[str, Any], folder: Path, source: str = "", parent: Path | None = None) -> dict[str, Any]:
    """Run the pipeline on one case dict (the tables of a case file) into ``folder``.

    Relative paths in the case are resolved against the folder of ``source`` (the sweep
    file). With ``parent`` (the folder of a finished case, in a sweep with topology reuse) the
    parent's ``processed.json`` is mapped onto this case's domain and processed instead of a
    new topology (:func:`mbtopo.pipeline.run_case`, ``reuse``); a parent that left no processed
    topology means a new one. Returns the pipeline's summary, less what is not a figure; its
    stage timings become ``timing.*`` columns.
    """
    from ..pipeline import case_from_dict, run_case

    spec = case_from_dict(case, source or (Path.cwd() / "sweep"))
    reuse = None
    if parent is not None and (Path(parent) / "processed.json").is_file():
        reuse = Path(parent) / "processed.json"
    summary = run_case(spec, folder, progress=False, echo=lambda *a, **k: None, reuse=reuse)
    return {k: v for k, v in summary.items() if k not in ("case", "exports", "files", "seconds")}

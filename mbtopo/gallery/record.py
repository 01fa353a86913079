"""One processing run of a gallery case: run it, draw it, and record its figures as plain data."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .. import plot
from ..process import Result, Weights, optimise

__all__ = ["angle_stats", "vertex_corner_degrees", "process_run", "history_figure"]


def angle_stats(deg: np.ndarray) -> dict[str, float]:
    """Min, max, mean and max ``|angle - 90|`` of corner angles in degrees.

    Examples
    --------
    >>> angle_stats(np.array([80.0, 95.0]))["max_abs_dev"]
    10.0
    """
    if deg.size == 0:
        return {"min": float("nan"), "max": float("nan"), "mean_abs_dev": float("nan"), "max_abs_dev": float("nan")}
    dev = np.abs(deg - 90.0)
    return {"min": float(deg.min()), "max": float(deg.max()), "mean_abs_dev": float(dev.mean()),
            "max_abs_dev": float(dev.max())}


def vertex_corner_degrees(result_cost: Any, topology: Any, vertex: int) -> np.ndarray:
    """Corner angles (degrees) of the cost's corner terms that sit at ``vertex``.

    Examples
    --------
    >>> from mbtopo.process import cost
    >>> from mbtopo.topology.examples import two_block_shape
    >>> t = two_block_shape(p=6, amp=0.0)
    >>> vertex_corner_degrees(cost(t), t, 1).round(3).tolist()
    [90.0, 90.0]
    """
    at = topology.blocks[result_cost.corner_block, result_cost.corner_index] == vertex
    return result_cost.corner_degrees[at]


def history_figure(res: Result, title: str) -> Figure:
    """The cost history of each term (weighted) against trials, log scale.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> fig = history_figure(optimise(two_block_shape(p=6)), "t")
    >>> len(fig.axes[0].lines) >= 1
    True
    """
    fig = Figure(figsize=(6.0, 3.6), dpi=90)
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    h, w = res.history, res.final.weights
    x = np.maximum(h["trial"], 1)
    for key, k, label in (("total", 1.0, "C_t"), ("cv", w.kv, "k_v C_v"), ("cs", w.ks, "k_s C_s"), ("ce", w.ke, "k_e C_e")):
        y = k * np.asarray(h[key], dtype=float)
        if k > 0 and np.all(y > 0):
            ax.plot(x, y, label=label, marker="." if len(x) < 30 else None)
    ax.set_yscale("log")
    ax.set_xlabel("iterations (lbfgs)" if res.method == "lbfgs" else "trials")
    ax.set_ylabel("weighted cost")
    ax.set_title(title, fontsize=9)
    if ax.lines:
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _before_after(before: Any, after: Any, title: str, view: tuple[float, float, float, float] | None) -> Figure:
    fig = Figure(figsize=(13.0, 4.6), dpi=80)
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, 3)
    plot.topology(before, ax=axes[0], show_angles=True)
    axes[0].set_title("initial", fontsize=9)
    plot.topology(after, ax=axes[1], show_angles=True)
    axes[1].set_title("processed", fontsize=9)
    plot.overlay(before, after, ax=axes[2])
    axes[2].set_title("overlay (initial dashed)", fontsize=9)
    for ax in axes:
        ax.set_aspect("equal")
        if view is not None:
            ax.set_xlim(view[0], view[2])
            ax.set_ylim(view[1], view[3])
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def _cost_dict(c: Any) -> dict[str, float]:
    return {"total": float(c.total), "cv": float(c.cv), "cs": float(c.cs), "ce": float(c.ce)}


def process_run(topology: Any, weights: Weights, method: str, trials_per_curve: int, out: Path, stem: str,
                title: str, *, seed: int = 0, view: tuple[float, float, float, float] | None = None,
                figures: bool = True) -> tuple[dict[str, Any], Result]:
    """Process ``topology``, write ``stem.png`` (before/after) and ``stem_history.png``; record it.

    Returns the record (plain JSON data: weights, method, costs and corner-angle statistics
    before and after, status, figure names) and the :class:`~mbtopo.process.Result`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from mbtopo.topology.examples import two_block_shape
    >>> with tempfile.TemporaryDirectory() as d:
    ...     rec, res = process_run(two_block_shape(p=6), Weights(), "lbfgs", 10, pathlib.Path(d), "t", "t",
    ...                            figures=False)
    >>> rec["after"]["total"] < rec["before"]["total"]
    True
    """
    res = optimise(topology, weights, method, seed=seed, trials_per_curve=trials_per_curve)
    rec: dict[str, Any] = {
        "label": title, "method": method, "trials_per_curve": trials_per_curve, "seed": seed,
        "weights": {"kv": weights.kv, "ks": weights.ks, "ke": weights.ke},
        "before": _cost_dict(res.initial), "after": _cost_dict(res.final),
        "angles_before": angle_stats(res.initial.corner_degrees),
        "angles_after": angle_stats(res.final.corner_degrees),
        "status": res.status, "trials": res.trials, "accepted": res.accepted, "seconds": res.seconds,
        "crossings": int(res.diagnostics["crossings"]), "hairpins": int(res.diagnostics["hairpins"]),
        "figures": [],
    }
    if figures:
        out.mkdir(parents=True, exist_ok=True)
        a = plot.save(_before_after(topology, res.topology, title, view), out / f"{stem}.png")
        b = plot.save(history_figure(res, title), out / f"{stem}_history.png")
        rec["figures"] = [a.name, b.name]
    return rec, res

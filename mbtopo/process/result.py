"""The outcome of one processing run: the processed topology, histories and diagnostics."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .cost import CostBreakdown

__all__ = ["Result"]


@dataclass(frozen=True)
class Result:
    """What :func:`mbtopo.process.optimise` returns.

    Attributes
    ----------
    topology : Topology
        The processed topology (same structure, curves reshaped, free vertices moved).
    initial, final : CostBreakdown
        Cost of the input and of the result, each with a-bar, b-bar computed on its own shape.
    history : dict of ndarray
        ``trial`` (trials, or L-BFGS iterations, so far), ``cv``, ``cs``, ``ce``, ``total``,
        recorded at every refresh of the lagged scales.
    method, status : str
        The optimiser; ``"converged"``, ``"budget"`` (all trials used; for L-BFGS, every outer
        iteration used without C_t settling) or ``"interrupted"``.
    trials, accepted, refreshes, rejected_invalid : int
        Trial moves (iterations for L-BFGS), accepted ones, a-bar/b-bar refreshes, and moves
        rejected only because they would fold or cross.
    seconds : float
        Wall time of the run (the kernel call).
    cpu_seconds : float
        CPU time of the calling thread during the kernel call: the kernel is single-threaded
        and runs in that thread, so this is its time on one core, free of other jobs' load.
    diagnostics : dict
        ``crossings``, ``hairpins``, ``kinks``, ``uturns``, ``min_block_area``, ``min_subquad_area`` of the
        result (:func:`mbtopo.process.optimise.diagnostics`), and
        where the minima are: ``min_block``, ``min_subquad_block``, ``min_subquad_side`` (0 for
        the sides 0/2 strip, 1 for 1/3).
    """

    topology: Any
    initial: CostBreakdown
    final: CostBreakdown
    history: dict[str, np.ndarray] = field(repr=False)
    method: str
    status: str
    trials: int
    accepted: int
    refreshes: int
    rejected_invalid: int
    seconds: float
    cpu_seconds: float
    diagnostics: dict[str, float]

    def _at_regular_vertices(self) -> np.ndarray | None:
        """Per C_v corner: at a vertex that is not singular (a free vertex of valence 4, or a
        fixed one with the regular number of blocks for the domain's angle there,
        :func:`mbtopo.topology.generate.report.boundary_singular_vertices`). None without a
        topology to tell."""
        from ..topology.generate.report import boundary_singular_vertices, singular_vertices
        from ..topology.model import Topology

        t = self.topology
        a, b = self.initial, self.final
        if not isinstance(t, Topology) or not (np.array_equal(a.corner_block, b.corner_block)
                                               and np.array_equal(a.corner_index, b.corner_index)):
            return None
        singular = singular_vertices(t) | boundary_singular_vertices(t)
        return ~singular[t.blocks[self.final.corner_block, self.final.corner_index]]

    def table(self) -> str:
        """A before/after table of the cost terms and corner-angle statistics (the least and
        largest corner of all, then of those at regular vertices: the singular ones, where
        three or five blocks meet, cannot all be right angles).

        Examples
        --------
        >>> from mbtopo.process import optimise
        >>> from mbtopo.topology.examples import two_block_shape
        >>> print(optimise(two_block_shape(p=10)).table().splitlines()[0])
        term                          before         after
        """
        rows = [("C_t", "total"), ("C_v", "cv"), ("C_s", "cs"), ("C_e", "ce")]
        lines = [f"{'term':<22s}{'before':>14s}{'after':>14s}"]
        for label, key in rows:
            lines.append(f"{label:<22s}{getattr(self.initial, key):>14.6g}{getattr(self.final, key):>14.6g}")
        for label, fn in (("corner angle min (deg)", np.min), ("corner angle max (deg)", np.max)):
            a, b = self.initial.corner_degrees, self.final.corner_degrees
            if a.size:
                lines.append(f"{label:<22s}{float(fn(a)):>14.2f}{float(fn(b)):>14.2f}")
        regular = self._at_regular_vertices()
        if regular is not None and regular.any():
            for label, fn in (("min, regular vertices", np.min), ("max, regular vertices", np.max)):
                a, b = self.initial.corner_degrees[regular], self.final.corner_degrees[regular]
                lines.append(f"{label:<22s}{float(fn(a)):>14.2f}{float(fn(b)):>14.2f}")
        for label, cb in (("before", self.initial), ("after", self.final)):
            if cb.corner_theta.size:
                dev = np.abs(cb.corner_degrees - 90.0)
                lines.append(f"|angle - 90| {label:<9s} mean {dev.mean():.2f}  max {dev.max():.2f} deg")
        lines.append(f"{self.method}: {self.status}, {self.trials} trials, {self.accepted} accepted, "
                     f"{self.seconds:.3f} s; crossings {self.diagnostics['crossings']}, "
                     f"hairpins {self.diagnostics['hairpins']}, kinks {self.diagnostics['kinks']}, "
                     f"u-turns {self.diagnostics['uturns']}")
        return "\n".join(lines)

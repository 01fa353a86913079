"""Minimise C_t over the free points of a topology: one call into the C++ kernel per run."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from .. import _core
from ..constants import (PROCESS_CONV_REL, PROCESS_D_SCALE, PROCESS_LBFGS_TOL, PROCESS_LBFGS_WINDOW,
                         PROCESS_PROGRESS_SECONDS, PROCESS_SMOOTH_EPS)
from ..errors import ProcessingError, TopologyError
from ._arrays import kernel_arrays
from ._slide import rebuild, slide_arrays
from .cost import cost, prepared_arrays
from .result import Result
from .weights import Weights

__all__ = ["optimise", "diagnostics", "METHODS"]

#: Optimisers: L-BFGS on the smoothed cost (default), the paper's random iterative
#: improvement, and simulated annealing with the same moves.
METHODS = {"lbfgs": 0, "random": 1, "anneal": 2}

#: Default trials per interior curve for the stochastic methods (the paper's N, §2.5).
DEFAULT_TRIALS_PER_CURVE = 15_000

Progress = Callable[[int, int, float], Any]


def diagnostics(topology: Any) -> dict[str, float]:
    """Crossings, hairpins, kinks, u-turns and the smallest block and sub-quad areas of a topology.

    A hairpin is a joint of any curve whose segments have a negative dot product; a kink a
    joint of an interior curve turning more than 45 deg; a u-turn an interior curve not
    monotone along its chord (the optimisers add none of them).

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> d = diagnostics(two_block_shape(p=10))
    >>> d["crossings"], d["hairpins"], d["kinks"], d["uturns"], d["min_block_area"] > 0
    (0, 0, 0, 0, True)
    """
    r = _core.process_diagnostics(kernel_arrays(topology))
    return {k: (float(v) if k.startswith("min_") and k.endswith("area") else int(v)) for k, v in r.items()}


def _check_start(topology: Any) -> None:
    """Refuse a start the validity guards could never leave (they keep a valid state valid)."""
    d = diagnostics(topology)
    if d["crossings"]:
        raise TopologyError(f"cannot process: the initial topology has {d['crossings']} crossing segment pair(s)")
    if not d["min_block_area"] > 0:
        raise TopologyError(f"cannot process: block {d['min_block']} has signed area {d['min_block_area']:.3g} "
                            "(corners must be counter-clockwise)")
    if not d["min_subquad_area"] > 0:
        b, s = d["min_subquad_block"], d["min_subquad_side"]
        raise TopologyError(f"cannot process: block {b} has a folded sub-quad (area {d['min_subquad_area']:.3g}) "
                            f"between sides {s} and {s + 2}: a curve crosses the line joining "
                            "corresponding points of its opposite side")


def _int_arg(name: str, v: Any, lo: int) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
        raise ProcessingError(f"{name} must be an integer >= {lo}, got {v!r}")
    return int(v)


def optimise(topology: Any, weights: Weights | None = None, method: str = "lbfgs", *, seed: int = 0,
             trials_per_curve: int | None = None, progress: Progress | None = None,
             slide_boundary: bool = False, refresh_every: int = 100, respace: bool = True,
             early_stop: bool = True, outer_iterations: int = 10, inner_iterations: int = 400,
             smooth_eps: float = PROCESS_SMOOTH_EPS, lbfgs_scaled: bool = True) -> Result:
    """Process a topology: minimise C_t = k_v C_v + k_s C_s + k_e C_e (paper §2.4).

    Parameters
    ----------
    topology : Topology
        The initial topology. Exterior curves and fixed vertices never move (unless
        ``slide_boundary=True``).
    weights : Weights, optional
        Defaults to ``Weights()`` (the paper's k_v = k_e = 0.001, k_s = 1, radians).
    method : {"lbfgs", "random", "anneal"}
        ``"lbfgs"``: L-BFGS on the smoothed cost, a-bar and b-bar frozen per outer iteration.
        ``"random"``: the paper's iterative improvement (random point, section and vertex moves
        kept only if C_t falls). ``"anneal"``: simulated annealing with the same moves,
        finished by greedy descent.
    seed : int
        Seed of the kernel's own PRNG (xoshiro256**): a run is reproducible for a seed.
    trials_per_curve : int, optional
        N of the paper: random/anneal make N times (number of interior curves) trials.
        Default 15,000. Ignored by lbfgs.
    progress : callable, optional
        ``progress(trials, accepted, cost)`` called about every 0.25 s; returning ``False``
        stops the run. Ctrl-C also stops it; either way the state reached is returned with
        ``status == "interrupted"``.
    slide_boundary : bool
        ``True``: vertices on the walls and the far field (except features such as trailing
        edges, see :func:`mbtopo.process._slide.sliding_vertices`) slide along their loop's
        original polyline; the wall curves at them are re-sampled from the loop, so exterior
        points stay exactly on the geometry. ``False`` (default): the paper's fixed boundary.
    refresh_every : int
        Accepted moves between refreshes of a-bar, b-bar (and re-spacing); the paper's 100.
    respace : bool
        Re-space interior curves by arclength at each refresh (the tangential rule).
    early_stop : bool
        Stop once C_t has converged to about three significant figures. random: C_t changed by
        less than ``PROCESS_CONV_REL`` over two consecutive windows of trials. lbfgs: an inner
        loop stops once the smoothed cost fell by less than ``PROCESS_LBFGS_TOL`` of itself over
        the last ``PROCESS_LBFGS_WINDOW`` steps, and the run once C_t after a refresh changed by
        less than ``PROCESS_CONV_REL`` (``False``: only at a standstill, 1e-11 per step three
        times in a row and 1e-9 between refreshes, or at the iteration caps).
    outer_iterations, inner_iterations : int
        lbfgs: refreshes of a-bar/b-bar, and iterations between them.
    smooth_eps : float
        lbfgs: smoothing of ``|x|^1.1`` at ``x = 0``, radians.
    lbfgs_scaled : bool
        lbfgs: run in the degrees of freedom divided by their curve's spacing (a diagonal
        preconditioner, docs/cost-function.md "Scaled L-BFGS"; the default). On an automatic
        topology, whose curves span lengths in a ratio of thousands, unscaled L-BFGS hardly
        moves the far field: on the automatic 30P-30N the scaled run all but reaches in 100
        iterations the C_t the unscaled one ends at after 2850, and ends 33 % lower.
        ``False``: the unscaled runs of sessions before 9, bit for bit.

    Returns
    -------
    Result

    Raises
    ------
    ProcessingError
        An unknown method or a bad parameter.
    TopologyError
        A topology the kernel cannot process (see :func:`mbtopo.process.cost`), or a start that
        is not valid: crossing curves, a non-positive block area or a folded sub-quad.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> r = optimise(two_block_shape(p=10), Weights(kv=1e-3, ke=0.0))
    >>> r.final.total < r.initial.total, r.diagnostics["crossings"]
    (True, 0)
    """
    w = weights if weights is not None else Weights()
    if not isinstance(w, Weights):
        raise ProcessingError(f"weights must be a mbtopo.process.Weights, got {type(w).__name__}")
    if method not in METHODS:
        raise ProcessingError(f"unknown method {method!r}; choose one of {', '.join(METHODS)}")
    if not isinstance(slide_boundary, (bool, np.bool_)):
        raise ProcessingError(f"slide_boundary must be True or False, got {slide_boundary!r}")
    n_per = DEFAULT_TRIALS_PER_CURVE if trials_per_curve is None else _int_arg("trials_per_curve", trials_per_curve, 0)
    refresh_every = _int_arg("refresh_every", refresh_every, 1)
    outer_iterations = _int_arg("outer_iterations", outer_iterations, 1)
    inner_iterations = _int_arg("inner_iterations", inner_iterations, 1)
    seed = _int_arg("seed", seed, 0)
    if not (np.isfinite(smooth_eps) and smooth_eps > 0):
        raise ProcessingError(f"smooth_eps must be a positive number, got {smooth_eps!r}")
    if progress is not None and not callable(progress):
        raise ProcessingError("progress must be callable or None")
    if not isinstance(lbfgs_scaled, (bool, np.bool_)):
        raise ProcessingError(f"lbfgs_scaled must be True or False, got {lbfgs_scaled!r}")
    arrays = prepared_arrays(topology, w)
    initial = cost(topology, w)
    _check_start(topology)
    if slide_boundary:
        arrays.update(slide_arrays(topology))
    n_interior = int(arrays["curve_interior"].sum())
    t0, c0 = time.perf_counter(), time.thread_time()
    r = _core.process_optimise(
        arrays, w.kv, w.ks_for(arrays["points"].shape[1]), w.ke, w.flags, METHODS[method], seed % (1 << 64), n_per * max(n_interior, 1),
        refresh_every, respace, early_stop, PROCESS_CONV_REL, float(smooth_eps), outer_iterations,
        inner_iterations, PROCESS_D_SCALE, PROCESS_PROGRESS_SECONDS, progress, PROCESS_LBFGS_WINDOW,
        PROCESS_LBFGS_TOL, bool(lbfgs_scaled))
    seconds, cpu_seconds = time.perf_counter() - t0, time.thread_time() - c0
    if slide_boundary:
        processed = rebuild(topology, np.asarray(r["points"]), np.asarray(r["vertex_s"]))
    else:
        processed = topology.with_points(r["points"])
    h = np.asarray(r["history"])
    history = {"trial": h[:, 0].astype(np.int64), "cv": h[:, 1], "cs": h[:, 2], "ce": h[:, 3], "total": h[:, 4]}
    return Result(topology=processed, initial=initial, final=cost(processed, w), history=history,
                  method=method, status=str(r["status"]), trials=int(r["trials"]),
                  accepted=int(r["accepted"]), refreshes=int(r["refreshes"]),
                  rejected_invalid=int(r["rejected_invalid"]), seconds=seconds, cpu_seconds=cpu_seconds,
                  diagnostics=diagnostics(processed))

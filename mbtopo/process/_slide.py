"""Kernel arrays for sliding boundary vertices (``optimise(slide_boundary=True)``), and the
processed topology rebuilt from the new vertex arclengths."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..constants import ON_LOOP_REL, PROCESS_SLIDE_MARGIN
from ..errors import ProcessingError

__all__ = ["slide_arrays", "sliding_vertices", "rebuild"]


def _curve_loops(topology: Any) -> list[tuple[int, float, float] | None]:
    return [topology.curve_loop(c) for c in range(int(topology.n_curves))]


def sliding_vertices(topology: Any) -> np.ndarray:
    """(nv,) bool: the vertices that slide along their loop with ``slide_boundary=True``.

    A vertex slides if it lies on a loop with at least one other vertex, is not at a feature
    of the loop (``Loop.features``: trailing edges, sharp corners, within ``ON_LOOP_REL`` times
    the domain diagonal) and exactly one exterior curve arrives at it and one leaves it.

    Examples
    --------
    >>> from mbtopo.topology.examples import o8_naca0012
    >>> t = o8_naca0012(p=10)
    >>> s = sliding_vertices(t)
    >>> int(s.sum()), bool(s[t.vertex_loop >= 0].any())
    (7, True)
    """
    dom = topology.domain
    vloop, vs = np.asarray(topology.vertex_loop), np.asarray(topology.vertex_s)
    nv = len(vloop)
    arrive, leave = np.zeros(nv, int), np.zeros(nv, int)
    for c, info in enumerate(_curve_loops(topology)):
        if info is None:
            continue
        a, b = topology.curve_ends(c)
        leave[a] += 1
        arrive[b] += 1
    tol = ON_LOOP_REL * dom.diagonal
    out = np.zeros(nv, dtype=bool)
    for v in range(nv):
        lp = int(vloop[v])
        if lp < 0 or int((vloop == lp).sum()) < 2 or arrive[v] != 1 or leave[v] != 1:
            continue
        loop = dom.loops[lp]
        fs = loop.arclength[loop.features]
        if fs.size:
            d = np.abs(fs - vs[v])
            if float(np.min(np.minimum(d, loop.length - d))) <= tol:
                continue
        out[v] = True
    return out


def slide_arrays(topology: Any) -> dict[str, np.ndarray]:
    """The optional kernel arrays that make boundary vertices slide (see cpp/include/mbtopo/cost.hpp).

    Examples
    --------
    >>> from mbtopo.topology.examples import o8_naca0012
    >>> a = slide_arrays(o8_naca0012(p=10))
    >>> a["loop_off"].tolist()[0], a["vertex_slide"].dtype.name
    (0, 'uint8')
    """
    dom = getattr(topology, "domain", None)
    if dom is None or not hasattr(topology, "vertex_s"):
        raise ProcessingError("slide_boundary=True needs a Topology with its geometry (domain, vertex_s)")
    loops = dom.loops
    off = np.concatenate([[0], np.cumsum([len(lp.points) for lp in loops])]).astype(np.int64)
    vloop = np.asarray(topology.vertex_loop, dtype=np.int64)
    vs = np.asarray(topology.vertex_s, dtype=np.float64)
    slide = sliding_vertices(topology)
    back = np.zeros(len(vloop))
    fwd = np.zeros(len(vloop))
    for v in np.flatnonzero(slide):
        loop = loops[int(vloop[v])]
        fs = loop.arclength[loop.features]
        if fs.size:
            ahead = np.mod(fs - vs[v], loop.length)
            fwd[v] = (1 - PROCESS_SLIDE_MARGIN) * float(ahead.min())
            back[v] = (1 - PROCESS_SLIDE_MARGIN) * float(np.mod(vs[v] - fs, loop.length).min())
        else:
            fwd[v] = back[v] = loop.length
    min_arc = np.zeros(int(topology.n_curves))
    for c, info in enumerate(_curve_loops(topology)):
        if info is not None:
            lp, s0, s1 = info
            min_arc[c] = PROCESS_SLIDE_MARGIN * loops[lp].arc_length(s0, s1)
    return {
        "vertex_slide": slide.astype(np.uint8),
        "vertex_loop": np.ascontiguousarray(vloop),
        "vertex_s": np.ascontiguousarray(vs),
        "slide_back": back, "slide_fwd": fwd, "curve_min_arc": min_arc,
        "loop_off": off,
        "loop_xy": np.ascontiguousarray(np.vstack([lp.points for lp in loops]), dtype=np.float64),
        "loop_s": np.ascontiguousarray(np.concatenate([lp.arclength for lp in loops]), dtype=np.float64),
    }


def rebuild(topology: Any, points: np.ndarray, vertex_s: np.ndarray) -> Any:
    """The topology with new curve points and vertex arclengths (boundary vertices slid).

    Vertex coordinates are read from the curve ends, exterior curves get ``(s0, s1)`` from
    their end vertices; the structure (curves, blocks, sides) is unchanged.
    """
    from ..topology import Topology

    k = topology.kernel_arrays()
    ends = k["curve_ends"]
    xy = np.array(k["vertex_xy"])
    xy[ends[:, 0]] = points[:, 0]
    xy[ends[:, 1]] = points[:, -1]
    vloop = np.asarray(topology.vertex_loop)
    vs = np.where(vloop >= 0, vertex_s, np.asarray(topology.vertex_s))
    cloop = np.full(len(ends), -1, dtype=np.int64)
    cs = np.full((len(ends), 2), np.nan)
    for c, info in enumerate(_curve_loops(topology)):
        if info is not None:
            cloop[c] = info[0]
            cs[c] = vs[ends[c, 0]], vs[ends[c, 1]]
    return Topology(topology.domain, xy, vloop, vs, points, ends, cloop, cs, k["block_corners"], k["block_sides"])

"""Topology reuse: carry a (processed) topology over to a slightly changed domain.

A sweep's variants differ by small geometry changes (a flap deflected, moved, a far field
re-centred). Instead of generating each topology from scratch, :func:`map_topology` moves an
existing topology onto the new domain, keeping its structure:

1. **Loop points.** Every loop of the old domain is paired with the loop of the same index in
   the new one (same names, same kinds). An on-loop vertex at arclength ``s`` goes to the
   corresponding point of the new loop: when the two loops have the same number of points
   (a moved, rotated or deformed copy of the same polyline, as :func:`mbtopo.geometry.deploy`
   and :func:`mbtopo.geometry.place` make) it keeps its segment and its fraction along that
   segment, otherwise its fraction of the perimeter. Exterior curves are re-sampled on the new
   loop between their mapped ends, as :func:`mbtopo.topology.from_blocks` samples them.
2. **Interior points.** Points along every loop (its vertices and ``_SOURCES_PER_LOOP`` equally
   spaced ones) are mapped as in 1; each loop's best rigid motion (least squares over them, old
   to new) is fitted; a free vertex or interior curve point ``x`` goes to a blend of those
   motions applied to ``x`` plus the residual displacements, both weighted by inverse distance
   to those points (``spacing / d**IDW_POWER``). At a wall point the
   blend is that point's own mapping, and a rigid motion of the whole domain is reproduced
   exactly (up to rounding).
3. **Checks.** The result must pass :meth:`Topology.errors` and the optimiser's start checks
   (no crossing, positive block and sub-quad areas).
4. **Repair** (:func:`repair_mapped`). A processed layout has curves in near contact (1e-6
   apart), and the blended displacement field moves two such curves by amounts that differ by
   more than that, so a small change can make them cross or fold a sub-quad. The curves the
   C++ validity check names (``invalid_curves``, the machinery L-BFGS uses to hold degrees of
   freedom), together with the other sides of their blocks, form a cluster; its interior
   curves are moved by one affine map instead, fitted (least squares, parent -> mapped) to the
   points of the cluster's wall curves, which do not move (so near a rigidly moved element the
   map is that motion), or to its vertices if it has no walls. An affine map with positive
   determinant keeps every signed area's sign and every non-crossing pair, so the cluster's
   inside is as valid as in the parent; its curves take the end positions of their
   neighbours outside the cluster through a correction blended linearly along each curve. If
   the result still fails, the cluster grows by one ring of blocks and the curves now named,
   and an interior curve named after an affine round is made straight between its ends; at
   most ``REPAIR_ROUNDS`` rounds, each recomputed from the mapping (deterministic). Otherwise
   :class:`TopologyError` says why, and the caller generates a topology from scratch instead
   (:func:`reuse_or_generate`).

Examples
--------
>>> from mbtopo.geometry import Domain, naca
>>> from mbtopo.topology import generate
>>> d0 = Domain.with_farfield([naca("0012", n=60)], "box:5")
>>> t0 = generate(d0, p=5)
>>> d1 = Domain(d0.outer, [d0.elements[0].transformed(angle_deg=-1.0, about=(0.25, 0.0))])
>>> t1 = map_topology(t0, d1)
>>> t1.n_blocks == t0.n_blocks, t1.errors()
(True, [])
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import TopologyError
from ..geometry.domain import Domain
from ..geometry.loop import Loop
from .model import Topology

__all__ = ["map_topology", "map_and_repair", "repair_mapped", "reuse_or_generate", "IDW_POWER", "REPAIR_ROUNDS"]

#: Exponent of the inverse-distance weights. Measured on the NLR 7301 + flap (p = 4, box:5,
#: steps of 0.1-0.2 deg deflection and 5e-4 gap): 2 kept the wake sliver behind the blunt main
#: trailing edge (2e-4 wide) valid in 6 of 7 steps, 3 in 4, 5 and 8 in fewer: a larger exponent
#: makes the displacement change faster across the slot between the elements.
IDW_POWER = 2.0

#: Equally spaced source points per loop, added to the loop's own vertices: the displacement
#: field must not be lumpy at the scale of the thinnest blocks (a blunt trailing edge's wake
#: sliver), which point sources as far apart as the curve points (p = 4) made it.
_SOURCES_PER_LOOP = 512

#: Rounds of the repair of a mapped topology that fails the checks (module notes, 4): round k
#: re-places the curves named invalid so far with k rings of their blocks by one affine map.
#: Measured on the NLR 7301 + flap (330 blocks, p = 4, 12 neighbours of the nominal case): 8
#: repaired with 4 rounds, and no more with 6.
REPAIR_ROUNDS = 4

#: Target points handled per block of the (targets x sources) weight matrix (memory bound).
_CHUNK = 2048


def _domain_loops_match(old: Domain, new: Domain) -> None:
    a, b = old.loops, new.loops
    if len(a) != len(b):
        raise TopologyError(f"cannot reuse the topology: its domain has {len(a)} loops, the new one {len(b)}")
    for k, (la, lb) in enumerate(zip(a, b)):
        if la.name != lb.name or la.kind != lb.kind:
            raise TopologyError(f"cannot reuse the topology: loop {k} is {la.kind} {la.name!r} in its domain "
                                f"but {lb.kind} {lb.name!r} in the new one")


def map_arclength(old: Loop, new: Loop, s: Any) -> np.ndarray:
    """Arclength on ``new`` of the point(s) at arclength ``s`` on ``old`` (see the module notes).

    Examples
    --------
    >>> sq = Loop("sq", [[0, 0], [1, 0], [1, 1], [0, 1]], kind="outer")
    >>> float(map_arclength(sq, sq.transformed(scale=2.0), 1.5))
    3.0
    """
    s = old.wrap(s)
    if len(old) == len(new):
        out = np.interp(s, old.arclength, new.arclength)
    else:
        out = s * (new.length / old.length)
    return np.where(out >= new.length, 0.0, out)


def _rigid_fit(x: np.ndarray, y: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weighted least-squares rotation R and translation t with y ~ x @ R.T + t (Kabsch, 2-D)."""
    ws = w / w.sum()
    cx, cy = ws @ x, ws @ y
    h = ((x - cx) * ws[:, None]).T @ (y - cy)
    ang = np.arctan2(h[0, 1] - h[1, 0], h[0, 0] + h[1, 1])
    c, s = np.cos(ang), np.sin(ang)
    r = np.array([[c, -s], [s, c]])
    return r, cy - cx @ r.T


def map_topology(topology: Topology, domain: Domain, repair: bool = True) -> Topology:
    """``topology`` (same blocks, curves and vertices) moved onto ``domain``; see the module notes.

    With ``repair`` (default) a mapping that fails the checks is repaired
    (:func:`repair_mapped`) before it is refused; :func:`map_and_repair` also says how many
    curves that re-placed.

    Raises
    ------
    TopologyError
        The domains' loops do not correspond (count, names, kinds), or the moved topology is not
        valid (the message gives the first problems found).
    """
    return map_and_repair(topology, domain, repair)[0]


def map_and_repair(topology: Topology, domain: Domain, repair: bool = True) -> tuple[Topology, int]:
    """(:func:`map_topology`, number of curves the repair re-placed: 0 if the mapping was valid)."""
    mapped = _moved(topology, domain)
    problems = _problems(mapped)
    if problems and repair:
        fixed = repair_mapped(topology, mapped)
        if fixed is not None:
            return fixed
    if problems:
        more = f" (and {len(problems) - 2} more)" if len(problems) > 2 else ""
        raise TopologyError(f"the reused topology is not valid on the new domain: {'; '.join(problems[:2])}{more}"
                            + (f"; not repaired in {REPAIR_ROUNDS} rounds" if repair else ""))
    return mapped, 0


def _problems(t: Topology) -> list[str]:
    """:meth:`Topology.errors`, then the optimiser's start checks: empty iff ``t`` can be processed."""
    problems = t.errors()
    if not problems:
        from ..process.optimise import _check_start

        try:
            _check_start(t)
        except TopologyError as exc:
            problems = [str(exc)]
    return problems


def _invalid_curves(t: Topology) -> np.ndarray:
    """The curves the kernel's validity check names (crossings, folded blocks and sub-quads)."""
    from .. import _core
    from ..process._arrays import kernel_arrays

    return np.unique(np.asarray(_core.process_invalid_curves(kernel_arrays(t)), dtype=np.int64))


def _affine_fit(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares M, b with y ~ x @ M.T + b; the rigid fit when that is singular or reflects."""
    if len(x) >= 3:
        a = np.hstack([x, np.ones((len(x), 1))])
        sol, _, rank, _ = np.linalg.lstsq(a, y, rcond=None)
        if rank == 3 and np.linalg.det(sol[:2].T) > 0:
            return sol[:2].T, sol[2]
    return _rigid_fit(x, y, np.ones(len(x)))


def _cluster_map(parent: Topology, mapped: Topology, cluster: np.ndarray, moving: np.ndarray,
                 ends: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The affine map of a repair cluster: fitted to the points of its wall curves, which cannot
    move (so the moved curves follow them exactly where a loop moved rigidly), else to its
    vertices."""
    fixed = cluster & ~moving
    if fixed.any():
        x, y = parent.curve_points[fixed].reshape(-1, 2), mapped.curve_points[fixed].reshape(-1, 2)
        a = np.hstack([x, np.ones((len(x), 1))])
        if np.linalg.matrix_rank(a) == 3:
            return _affine_fit(x, y)
    verts = np.unique(ends[moving])
    return _affine_fit(parent.vertices[verts], mapped.vertices[verts])


def repair_mapped(parent: Topology, mapped: Topology,
                  rounds: int = REPAIR_ROUNDS) -> tuple[Topology, int] | None:
    """``mapped`` (``parent`` moved by :func:`_moved`) made valid, or ``None``; module notes, 4.

    Returns ``(repaired topology, curves re-placed)``: the first round whose result passes
    :meth:`Topology.errors` and the optimiser's start checks. Deterministic: every round starts
    from ``mapped``.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> t = two_block_shape(p=6)
    >>> pts = t.kernel_arrays()["points"]
    >>> c = next(c for c in range(t.n_curves) if t.curve_loop(c) is None)
    >>> pts[c, 1:-1, 1] += 5.0  # the middle curve pushed through the top wall
    >>> bad = t.with_points(pts)
    >>> bad.errors() != []
    True
    >>> fixed, n = repair_mapped(t, bad)
    >>> fixed.errors(), n
    ([], 1)
    """
    p = mapped.p
    interior = np.array([mapped.curve_loop(c) is None for c in range(mapped.n_curves)])
    ends = np.array([mapped.curve_ends(c) for c in range(mapped.n_curves)], dtype=np.int64).reshape(-1, 2)
    sides = np.array([[c for c, _ in mapped.block_sides(b)] for b in range(mapped.n_blocks)], dtype=np.int64)
    old_pts, new_pts = parent.curve_points, mapped.curve_points
    old_xy, new_xy = parent.vertices, mapped.vertices
    f = (np.arange(p) / (p - 1))[:, None]
    cluster = np.zeros(mapped.n_curves, dtype=bool)
    straight = np.zeros(mapped.n_curves, dtype=bool)
    current = mapped
    for k in range(rounds):
        named = np.zeros(mapped.n_curves, dtype=bool)
        named[_invalid_curves(current)] = True
        if k > 0:  # still named after an affine round: its curves go straight between their ends
            straight |= named & interior
        cluster |= named
        cluster[sides[cluster[sides].any(axis=1)].ravel()] = True  # one more ring of blocks
        moving = cluster & interior
        if not moving.any():
            return None
        m, b = _cluster_map(parent, mapped, cluster, moving, ends)
        # a free vertex all of whose curves move goes with the map; the others stay as mapped
        inner = np.ones(mapped.n_vertices, dtype=bool)
        inner[ends[~moving].ravel()] = False
        inner &= ~mapped.vertex_fixed
        end_xy = np.where(inner[:, None], old_xy @ m.T + b, new_xy)
        pts = np.array(new_pts)
        for c in np.flatnonzero(moving):
            q = old_pts[c] @ m.T + b
            a, z = ends[c]
            if straight[c]:
                pts[c] = (1.0 - f) * end_xy[a] + f * end_xy[z]
            else:
                pts[c] = q + (1.0 - f) * (end_xy[a] - q[0]) + f * (end_xy[z] - q[-1])
        try:
            current = mapped.with_points(pts)
        except TopologyError:
            return None
        if not _problems(current):
            return current, int(moving.sum())
    return None


def _moved(topology: Topology, domain: Domain) -> Topology:
    """The mapping of :func:`map_topology` without its validity checks."""
    if not isinstance(topology, Topology):
        raise TopologyError(f"map_topology: expected a Topology, not {type(topology).__name__}")
    if not isinstance(domain, Domain):
        raise TopologyError(f"map_topology: domain must be a mbtopo.geometry.Domain, not {type(domain).__name__}")
    old_dom = topology.domain
    _domain_loops_match(old_dom, domain)
    vloop, vs = topology.vertex_loop, topology.vertex_s
    xy = np.array(topology.vertices)
    vs1 = np.full(len(vs), np.nan)
    for k, (lo, ln) in enumerate(zip(old_dom.loops, domain.loops)):
        on = vloop == k
        if on.any():
            vs1[on] = map_arclength(lo, ln, vs[on])
            xy[on] = ln.point_at(vs1[on])
    ends = np.array([topology.curve_ends(c) for c in range(topology.n_curves)], dtype=np.int64).reshape(-1, 2)
    cinfo = [topology.curve_loop(c) for c in range(topology.n_curves)]
    cloop = np.array([-1 if ci is None else ci[0] for ci in cinfo], dtype=np.int64)
    ext = np.flatnonzero(cloop >= 0)
    old_pts = topology.curve_points
    pts = np.array(old_pts)
    cs1 = np.full((topology.n_curves, 2), np.nan)
    for c in ext:
        a, z = ends[c]
        cs1[c] = (vs1[a], vs1[z])
        pts[c] = domain.loops[cloop[c]].sample(vs1[a], vs1[z], topology.p)
        pts[c, 0], pts[c, -1] = xy[a], xy[z]

    # sources: points along every loop, old position -> mapped position
    src_old, src_new, src_w, src_loop = [], [], [], []
    for k, (lo, ln) in enumerate(zip(old_dom.loops, domain.loops)):
        s = np.union1d(lo.arclength[:-1], np.linspace(0.0, lo.length, _SOURCES_PER_LOOP, endpoint=False))
        gaps = np.diff(np.append(s, lo.length))
        src_old.append(lo.point_at(s))
        src_new.append(ln.point_at(map_arclength(lo, ln, s)))
        src_w.append(0.5 * (gaps + np.roll(gaps, 1)))
        src_loop.append(np.full(len(s), k))
    src_old, src_new = np.vstack(src_old), np.vstack(src_new)
    src_w, src_loop = np.concatenate(src_w), np.concatenate(src_loop)
    motions = []
    resid = np.empty_like(src_old)
    loops_used = np.unique(src_loop)
    for k in loops_used:
        m = src_loop == k
        r, t = _rigid_fit(src_old[m], src_new[m], src_w[m])
        motions.append((r, t))
        resid[m] = src_new[m] - (src_old[m] @ r.T + t)
    lidx = np.searchsorted(loops_used, src_loop)

    def move(q: np.ndarray) -> np.ndarray:
        out = np.empty_like(q)
        for i in range(0, len(q), _CHUNK):
            x = q[i:i + _CHUNK]
            d2 = ((x[:, None, :] - src_old[None, :, :]) ** 2).sum(axis=2)
            hit = d2 == 0.0
            with np.errstate(divide="ignore"):
                w = src_w[None, :] / d2 ** (IDW_POWER / 2)
            rows = hit.any(axis=1)
            w[rows] = hit[rows] * 1.0  # a target exactly on a source takes that source's mapping
            w /= w.sum(axis=1, keepdims=True)
            res = w @ resid
            for j, (r, t) in enumerate(motions):
                wl = w[:, lidx == j].sum(axis=1)
                res += wl[:, None] * (x @ r.T + t)
            out[i:i + _CHUNK] = res
        return out

    free = np.flatnonzero(vloop < 0)
    interior = np.flatnonzero(cloop < 0)
    mid = old_pts[interior, 1:-1].reshape(-1, 2)
    moved = move(np.vstack([topology.vertices[free], mid]))
    xy[free] = moved[: len(free)]
    if len(interior):
        pts[interior, 1:-1] = moved[len(free):].reshape(len(interior), topology.p - 2, 2)
        pts[interior, 0] = xy[ends[interior, 0]]
        pts[interior, -1] = xy[ends[interior, 1]]
    sides = np.array([topology.block_sides(b) for b in range(topology.n_blocks)], dtype=np.int64)
    return Topology(domain, xy, vloop, vs1, pts, ends, cloop, cs1, topology.blocks, sides)


def reuse_or_generate(parent: Topology | None, domain: Domain, **generate_args: Any) -> tuple[Topology, str, str]:
    """The topology of ``domain``: ``parent`` mapped onto it, or a new one if that fails.

    Returns
    -------
    (topology, source, why)
        ``source`` is ``"reused"`` (the mapped parent), ``"repaired"`` (the mapped parent after
        :func:`repair_mapped`), ``"generated"`` (no parent given) or ``"fallback"`` (the mapping
        failed and could not be repaired; ``why`` says how, and the topology is generated).
    """
    from .generate import generate

    if parent is not None:
        try:
            mapped, repaired = map_and_repair(parent, domain)
            return mapped, ("repaired" if repaired else "reused"), ""
        except TopologyError as exc:
            return generate(domain, **generate_args), "fallback", str(exc)
    return generate(domain, **generate_args), "generated", ""

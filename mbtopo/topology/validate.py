"""Validity checks of a Topology and run diagnostics (crossings, hairpins, kinks, block areas).

The crossing search is one call into the C++ core (``_core.topology_contacts``: a two-level
uniform grid of the curve segments, the contact rules of :func:`find_crossings`), so that
validating the 702 blocks of the automatic 30P-30N at p = 20 costs about 30 ms.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .. import _core, constants

if TYPE_CHECKING:  # pragma: no cover
    from .model import Topology

__all__ = ["topology_errors", "diagnostics", "block_areas", "block_exact_areas", "find_crossings",
           "count_hairpins", "count_kinks", "count_uturns", "euler_sums"]

_MAX_LISTED = 5


def _cross_sum(pts: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """Half the sum of x_i y_{i+1} - x_{i+1} y_i along each polyline of ``pts`` (..., m, 2).

    Coordinates are taken about ``origin`` (the domain's centre): closed block polygons give
    the same area about any origin, and a near one keeps the digits of a domain far from (0, 0).
    """
    x, y = pts[..., 0] - origin[0], pts[..., 1] - origin[1]
    return 0.5 * (x[..., :-1] * y[..., 1:] - x[..., 1:] * y[..., :-1]).sum(axis=-1)


def _origin(topo: Topology) -> np.ndarray:
    x0, y0, x1, y1 = topo.domain.bbox
    return np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1)])


def _signed_side_sums(topo: Topology, per_curve: np.ndarray) -> np.ndarray:
    sides = topo._st.block_sides
    sign = np.where(sides[:, :, 1] == 1, -1.0, 1.0)
    return (per_curve[sides[:, :, 0]] * sign).sum(axis=1)


def block_areas(topo: Topology) -> np.ndarray:
    """(nb,) signed area of each block polygon (its four side polylines concatenated).

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> block_areas(two_block_shape(p=5, amp=0.0)).tolist()
    [1.0, 1.0]
    """
    return _signed_side_sums(topo, _cross_sum(topo.curve_points, _origin(topo)))


def block_exact_areas(topo: Topology) -> np.ndarray:
    """(nb,) signed block areas with exterior sides replaced by the original loop geometry.

    An exterior side contributes its loop arc with every original loop point, so the areas of a
    valid tiling sum to the domain area up to rounding, whatever ``p``.

    Examples
    --------
    >>> from mbtopo.topology.examples import o8_naca0012
    >>> t = o8_naca0012(p=6, n=30)
    >>> bool(abs(block_exact_areas(t).sum() - t.domain.area) < 1e-12 * t.domain.area)
    True
    """
    origin = _origin(topo)
    per_curve = _cross_sum(topo.curve_points, origin)
    ext = ~topo._st.curve_interior
    per_curve[ext] = _exterior_arc_sums(topo, origin)
    return _signed_side_sums(topo, per_curve)


def _exterior_arc_sums(topo: Topology, origin: np.ndarray) -> np.ndarray:
    """Cross sums of the exterior curves on their loop arcs, cached on the shared structure.

    Exterior curves and fixed vertices never change between topologies that share a
    structure (``with_points``), so the arcs are walked once per structure and domain.
    """
    st = topo._st
    cached = st.__dict__.get("_exterior_arc_sums")
    if cached is not None and cached[0] is topo.domain:
        return cached[1]
    out = []
    for c in np.flatnonzero(~st.curve_interior):
        li, s0, s1 = topo.curve_loop(int(c))  # type: ignore[misc]
        arc = topo.domain.loops[li].arc(s0, s1)
        v0, v1 = topo.curve_ends(int(c))
        arc[0], arc[-1] = topo.vertices[v0], topo.vertices[v1]
        out.append(_cross_sum(arc, origin))
    sums = np.array(out, dtype=np.float64)
    st.__dict__["_exterior_arc_sums"] = (topo.domain, sums)
    return sums


def find_crossings(topo: Topology) -> list[tuple[int, int, int, int, tuple[float, float]]]:
    """All pairs of curve segments that cross or touch where they should not.

    Segments may meet only where consecutive segments of one curve join and where curves end
    at a shared vertex (and even there they must not overlap along a line).

    Returns
    -------
    list of (curve_a, segment_a, curve_b, segment_b, (x, y))
        With ``(x, y)`` a point near the contact; at most ``constants.MAX_CROSSINGS_LISTED``
        pairs (the search stops there).

    Examples
    --------
    >>> from mbtopo.topology.examples import c3_naca0012
    >>> find_crossings(c3_naca0012(p=10, n=30))
    []
    """
    pts = np.ascontiguousarray(topo.curve_points, dtype=np.float64)
    nc, p = pts.shape[0], pts.shape[1]
    if nc * (p - 1) < 2:
        return []
    ends = topo._st.curve_ends
    closed = (ends[:, 0] == ends[:, 1]).astype(np.uint8)
    pairs = _core.topology_contacts(pts, closed, constants.MAX_CROSSINGS_LISTED)
    if not len(pairs):
        return []
    seg = np.stack([pts[:, :-1].reshape(-1, 2), pts[:, 1:].reshape(-1, 2)], axis=1)
    out = []
    for i, j in sorted(map(tuple, pairs.tolist())):
        where = 0.25 * (seg[i, 0] + seg[i, 1] + seg[j, 0] + seg[j, 1])
        out.append((i // (p - 1), i % (p - 1), j // (p - 1), j % (p - 1), (float(where[0]), float(where[1]))))
    return out


def _interior_points(topo: Topology) -> np.ndarray:
    """(n_interior, p, 2) points of the interior curves."""
    return topo.curve_points[np.asarray(topo._st.curve_interior, dtype=bool)]


def count_hairpins(topo: Topology) -> int:
    """Number of consecutive segment pairs, over all curves, whose directions have a negative dot product.

    Examples
    --------
    >>> from mbtopo.topology.examples import o8_naca0012
    >>> count_hairpins(o8_naca0012(p=10, n=30))
    0
    """
    d = np.diff(topo.curve_points, axis=1)
    return int(((d[:, :-1] * d[:, 1:]).sum(axis=2) < 0).sum())


def count_kinks(topo: Topology) -> int:
    """Number of joints of interior curves where the next segment turns more than 45 deg.

    The optimisers never add one (docs/cost-function.md, Validity): grid lines that follow a
    curve through kinks fold.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> t = two_block_shape(p=6, amp=0.0)
    >>> count_kinks(t)
    0
    >>> c = next(c for c in range(t.n_curves) if t.curve_loop(c) is None)
    >>> pts = t.kernel_arrays()["points"]
    >>> pts[c, 2, 0] += 0.3  # one point pushed sideways: three joints turn 56, 113 and 56 deg
    >>> count_kinks(t.with_points(pts))
    3
    """
    d = np.diff(_interior_points(topo), axis=1)
    dot = (d[:, :-1] * d[:, 1:]).sum(axis=2)
    n2 = (d[:, :-1] ** 2).sum(axis=2) * (d[:, 1:] ** 2).sum(axis=2)
    return int(((dot < 0) | (2.0 * dot * dot < n2)).sum())


def euler_sums(topo: Topology) -> dict[str, int]:
    """The two Euler counts of ALGORITHMS.md §4.6 and what they should equal.

    ``singularity`` is sum over free vertices of (4 - valence) plus sum over fixed (boundary)
    vertices of (2 - block corners there, with multiplicity); it must equal ``4 * chi``.
    ``v_e_f`` is V - E + F; it must equal ``chi = 1 - number of elements``.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> euler_sums(two_block_shape(p=4))
    {'singularity': 4, 'v_e_f': 1, 'chi': 1}
    """
    d, k, fixed = topo.vertex_valence, topo.vertex_corner_count, topo.vertex_fixed
    sing = int((4 - d[~fixed]).sum() + (2 - k[fixed]).sum())
    chi = 1 - len(topo.domain.elements)
    return {"singularity": sing, "v_e_f": topo.n_vertices - topo.n_curves + topo.n_blocks, "chi": chi}


def _corner_errors(topo: Topology) -> list[str]:
    errs = []
    closed_ext = [topo.curve_kind(c) == "exterior" and len(set(topo.curve_ends(c))) == 1
                  for c in range(topo.n_curves)]
    for b, corners in enumerate(topo.blocks.tolist()):
        sides = topo.block_sides(b)
        for m in range(4):
            for n in range(m + 1, 4):
                if corners[m] != corners[n]:
                    continue
                side = m if n == m + 1 else (3 if (m, n) == (0, 3) else None)
                if side is not None and closed_ext[sides[side][0]]:
                    continue
                why = ("corners that are not neighbours" if side is None else
                       f"and side {side} between them is not a closed exterior curve (a whole loop with "
                       f"only this vertex on it)")
                errs.append(f"block {b}: corner {m} and corner {n} are the same vertex {corners[m]}, {why}")
    return errs


def _usage_errors(topo: Topology) -> list[str]:
    errs = []
    for c in range(topo.n_curves):
        uses = topo.curve_blocks(c)
        kind = topo.curve_kind(c)
        want = 2 if kind == "interior" else 1
        if len(uses) != want:
            v0, v1 = topo.curve_ends(c)
            listed = ", ".join(f"block {b} side {s}" for b, s in uses)
            hint = " (a gap: the blocks do not close round it)" if kind == "interior" and len(uses) == 1 else ""
            errs.append(f"{kind} curve {c} (vertices {v0} -> {v1}) lies in {len(uses)} block sides ({listed}); "
                        f"an {kind} curve must lie in exactly {want}{hint}")
    return errs


def topology_errors(topo: Topology) -> list[str]:
    """Every validity problem of a topology, as messages naming blocks, curves and vertices.

    Checks, in this order: repeated corners (allowed only across a closed exterior side),
    curve use counts (interior 2, exterior 1), positive block polygon areas, crossings and
    self-crossings of curves, tiling (block areas on the original geometry sum to the domain
    area within ``constants.AREA_SUM_REL``), every loop carrying a vertex, and the Euler
    identities (:func:`euler_sums`).

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> topology_errors(two_block_shape())
    []
    """
    errs = _corner_errors(topo) + _usage_errors(topo)
    for b, a in enumerate(block_areas(topo)):
        if not a > 0:
            errs.append(f"block {b} has signed area {a:.6g} <= 0: its corners are not counter-clockwise or "
                        f"its sides fold over")
    crossings = find_crossings(topo)
    for ca, ka, cb, kb, (x, y) in crossings[:_MAX_LISTED]:
        what = f"curve {ca} crosses itself" if ca == cb else f"curves {ca} and {cb} cross"
        errs.append(f"{what} (segments {ka} and {kb}) near ({x:.6g}, {y:.6g})")
    if len(crossings) > _MAX_LISTED:
        errs.append(f"... {len(crossings) - _MAX_LISTED} more crossing segment pairs")
    total, dom = float(block_exact_areas(topo).sum()), topo.domain.area
    rel = abs(total - dom) / dom
    if not rel <= constants.AREA_SUM_REL:
        errs.append(f"blocks do not tile the domain: block areas sum to {total:.12g}, the domain area is "
                    f"{dom:.12g} (relative difference {rel:.3g} > {constants.AREA_SUM_REL:g})")
    for li, lp in enumerate(topo.domain.loops):
        if not (topo.vertex_loop == li).any():
            errs.append(f"loop {lp.name!r} has no topology vertex on it; every loop needs at least one")
    e = euler_sums(topo)
    unused = np.flatnonzero(topo.vertex_corner_count == 0).tolist()
    hint = f" (vertices {unused} are corners of no block)" if unused else ""
    if e["singularity"] != 4 * e["chi"]:
        errs.append(f"Euler identity fails: sum of (4 - valence) over interior vertices plus (2 - blocks) over "
                    f"boundary vertices is {e['singularity']}, expected 4*chi = {4 * e['chi']}{hint}")
    if e["v_e_f"] != e["chi"]:
        errs.append(f"Euler characteristic fails: V - E + F = {topo.n_vertices} - {topo.n_curves} + "
                    f"{topo.n_blocks} = {e['v_e_f']}, expected chi = {e['chi']}{hint}")
    return errs


def count_uturns(topo: Topology) -> int:
    """Number of interior curves that are not monotone along their chord.

    A curve is monotone along its chord when every segment advances along the line from its
    first point to its last (a positive dot product with it); one that turns back (a u-turn)
    makes the grid lines that follow it fold. The optimisers never make a monotone curve
    non-monotone (docs/cost-function.md, Validity).

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> t = two_block_shape(p=6, amp=0.0)
    >>> count_uturns(t)
    0
    >>> c = next(c for c in range(t.n_curves) if t.curve_loop(c) is None)
    >>> pts = t.kernel_arrays()["points"]
    >>> pts[c, 1] = pts[c, 3] + (0.1, 0.0)  # the second point beyond the fourth: the curve turns back
    >>> count_uturns(t.with_points(pts))
    1
    """
    q = _interior_points(topo)
    chord = q[:, -1] - q[:, 0]
    adv = (np.diff(q, axis=1) * chord[:, None, :]).sum(axis=2)
    return int((~(adv > 0)).any(axis=1).sum())


def diagnostics(topo: Topology) -> dict[str, float | int]:
    """Run diagnostics: crossings, hairpins, block areas.

    Returns
    -------
    dict
        ``crossings`` (segment pairs that cross, saturating at
        ``constants.MAX_CROSSINGS_LISTED``), ``hairpins`` (consecutive segments with a
        negative dot product), ``kinks`` (joints of interior curves turning more than 45 deg,
        :func:`count_kinks`), ``uturns`` (interior curves not monotone along their chord,
        :func:`count_uturns`), ``min_block_area`` and ``min_area_block`` (signed polyline
        areas), ``negative_blocks`` (blocks with area <= 0).

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> d = diagnostics(two_block_shape(p=5, amp=0.0))
    >>> d["crossings"], d["hairpins"], d["min_block_area"]
    (0, 0, 1.0)
    """
    areas = block_areas(topo)
    return {
        "crossings": len(find_crossings(topo)),
        "hairpins": count_hairpins(topo),
        "kinks": count_kinks(topo),
        "uturns": count_uturns(topo),
        "min_block_area": float(areas.min()),
        "min_area_block": int(areas.argmin()),
        "negative_blocks": int((areas <= 0).sum()),
    }

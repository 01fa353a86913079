"""The O-layer option: one body-fitted layer of blocks between each element's wall and an offset ring.

Each wall vertex of an element gets a ring point offset into the domain along the bisector of
the normals of its two wall sides, so that the two "normal" sides of every layer block (wall
vertex to ring point) are within half the turn of the wall at that vertex of the wall normal.
At a vertex a wake leaves (a sharp trailing edge, domain angle >= ``AUTOTOPO_SHARP_TE_DEG``)
the vertex gets two ring points, one along the normal of each of its wall sides, and the ring
wraps the trailing edge through three more points one offset downstream along the wake: the
two ring points moved downstream, and the ring's trailing-edge point on the wake between them.
The two "wedge" blocks between the normal sides and the wake (no wall side; their common side
is the wake's first edge, from the trailing edge to the ring's trailing-edge point, where the
wake cut leaves the ring) make four blocks of about 90 deg meet at the trailing edge, as in a
C grid. (With the ring point on the bisector, the two layer blocks there would have corners of
about 180 deg at the wall; with the ring cut by the wake through the wall vertex, a
triangle of the fill next to a normal side took a chord through it and pulled the side's
midpoint off the normal, 56 deg on RAE2822.) A blunt trailing edge has no wake: its base is a
wall side like any other and the ring wraps it.

The offset of a vertex is ``AUTOTOPO_OLAYER_THICKNESS`` times the mean length of its two wall
sides (the shorter one made 4-cell slivers at the short base of a blunt trailing edge, whose
1e-5 grid folded; docs/automatic-topology.md), raised to at least every other vertex's offset
less ``AUTOTOPO_OLAYER_SLOPE`` times its arclength from this one (the midpoint of NLR 7301's
blunt base, between two short sides, was 16 times closer to the wall than the base corners),
at most ``AUTOTOPO_OLAYER_GAP_FRACTION``
times the distance to every other loop and every wake not leaving this element (two facing
rings then leave at least the rest of a gap to the blocks between them), halved (up to 3 times)
while the ring crosses a loop, an earlier ring or a wake.

The triangulation then fills the domain outside the rings (the ring polygons are its holes and
their sides constraint edges); :func:`attach_layers` adds the layer blocks, splitting a wall
side where the triangulation split its ring side, so the blocks conform.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ... import constants
from ...errors import TopologyError
from ...geometry.domain import Domain
from ...geometry.validate import find_intersections

__all__ = ["Layer", "o_layer_rings", "wakes_through_rings", "attach_layers", "segment_distance"]


@dataclass
class Layer:
    """The ring of one element.

    ``polygon`` is the ring polygon (the hole of the triangulation, the element's direction);
    ``inner[k]`` and ``outer[k]`` are the indices in ``polygon`` of the ring points of wall
    vertex ``k`` on its incoming and outgoing wall side (equal unless a wake leaves it);
    ``cut[k]`` is the index of the ring's trailing-edge point on the wake of wall vertex ``k``
    (else -1), between ``inner[k] + 1`` and ``outer[k] - 1``.
    """

    loop: int
    s: np.ndarray
    polygon: np.ndarray
    inner: np.ndarray
    outer: np.ndarray
    cut: np.ndarray


def segment_distance(q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from each point of ``q`` to the nearest of the segments ``a[j]-b[j]``.

    Examples
    --------
    >>> segment_distance(np.array([[0.5, 1.0], [2.0, 0.0]]), np.array([[0.0, 0.0]]), np.array([[1.0, 0.0]])).tolist()
    [1.0, 1.0]
    """
    if len(a) == 0:
        return np.full(len(q), np.inf)
    e = b - a
    ee = np.maximum((e * e).sum(axis=1), 1e-300)
    out = np.full(len(q), np.inf)
    for i0 in range(0, len(q), 256):
        qq = q[i0:i0 + 256]
        t = ((qq[:, None, :] - a[None]) * e[None]).sum(axis=2) / ee[None]
        t = np.clip(t, 0.0, 1.0)
        c = a[None] + t[:, :, None] * e[None]
        out[i0:i0 + 256] = np.hypot(qq[:, None, 0] - c[:, :, 0], qq[:, None, 1] - c[:, :, 1]).min(axis=1)
    return out


def _crosses(pa: np.ndarray, pb: np.ndarray, wa: np.ndarray, wb: np.ndarray) -> bool:
    """Whether any segment ``pa-pb`` properly crosses any segment ``wa-wb``."""
    if len(wa) == 0 or len(pa) == 0:
        return False

    def orient(o: np.ndarray, p: np.ndarray, q: np.ndarray) -> np.ndarray:
        return (p[..., 0] - o[..., 0]) * (q[..., 1] - o[..., 1]) - (p[..., 1] - o[..., 1]) * (q[..., 0] - o[..., 0])

    A, B = pa[:, None], pb[:, None]
    C, D = wa[None], wb[None]
    d1, d2 = orient(C, D, A), orient(C, D, B)
    d3, d4 = orient(A, B, C), orient(A, B, D)
    return bool(((d1 * d2 < 0) & (d3 * d4 < 0)).any())


def o_layer_rings(domain: Domain, loop_s: list[np.ndarray], wakes: list[tuple[int, float, np.ndarray, np.ndarray]],
                  scale: float = 1.0) -> list[Layer]:
    """The ring of every element (module docstring).

    ``wakes`` holds ``(loop, arclength of its wall vertex, start, end)`` of every wake; the ring
    wraps those wall vertices with wedge blocks. ``scale`` multiplies every offset (``generate``
    retries with thinner rings when no layout is valid).

    Raises
    ------
    TopologyError
        A ring crosses itself, a loop, another ring or a wake even at an eighth of its offset.

    Examples
    --------
    A regular 16-gon of radius 1 gets a concentric ring, offset by half its side:

    >>> from mbtopo.geometry import Loop
    >>> t = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    >>> d = Domain.with_farfield([Loop("c", np.column_stack([np.cos(t), -np.sin(t)]))], "box:10")
    >>> (ring,) = o_layer_rings(d, [lp.arclength[:-1] for lp in d.loops], [])
    >>> r = np.hypot(*ring.polygon.T)
    >>> len(r), bool(np.ptp(r) < 1e-12), bool(abs(r[0] - 1 - np.sin(np.pi / 16)) < 1e-12)
    (16, True, True)
    """
    layers: list[Layer] = []
    la, lb = [], []
    for lp in domain.loops:
        la.append(lp.points)
        lb.append(np.roll(lp.points, -1, axis=0))
    for li in range(1, len(domain.loops)):
        lp = domain.loops[li]
        ss = np.asarray(loop_s[li], dtype=np.float64)
        q = lp.point_at(ss)
        n = len(q)
        t_in = q - np.roll(q, 1, axis=0)
        t_out = np.roll(q, -1, axis=0) - q
        l_in, l_out = np.hypot(*t_in.T), np.hypot(*t_out.T)
        # the domain is left of the loop: the left normal of each side points into it
        n1 = np.column_stack([-t_in[:, 1], t_in[:, 0]]) / l_in[:, None]
        n2 = np.column_stack([-t_out[:, 1], t_out[:, 0]]) / l_out[:, None]
        nb = n1 + n2
        nn = np.hypot(*nb.T)
        small = nn < 1e-6
        nb[small] = t_in[small] / l_in[small, None] - t_out[small] / l_out[small, None]
        nb /= np.hypot(*nb.T)[:, None]
        cut = np.zeros(n, dtype=bool)
        tw = np.zeros((n, 2))
        other_w, own = [], []
        for wl, ws, w0, w1 in wakes:
            if wl == li:
                k = int(np.argmin(np.abs(np.mod(ss - ws + 0.5 * lp.length, lp.length) - 0.5 * lp.length)))
                cut[k] = True
                tw[k] = (w1 - w0) / np.hypot(*(w1 - w0))
                own.append((k, w1))
            else:
                other_w.append((w0, w1))
        oa = [la[j] for j in range(len(domain.loops)) if j != li] + [w[0][None] for w in other_w]
        ob = [lb[j] for j in range(len(domain.loops)) if j != li] + [w[1][None] for w in other_w]
        for L in layers:
            oa.append(L.polygon)
            ob.append(np.roll(L.polygon, -1, axis=0))
        gap = segment_distance(q, np.vstack(oa), np.vstack(ob))
        d = scale * np.minimum(_raised(constants.AUTOTOPO_OLAYER_THICKNESS * 0.5 * (l_in + l_out), ss, lp.length),
                               constants.AUTOTOPO_OLAYER_GAP_FRACTION * gap)
        wa0 = np.array([w[0] for w in other_w]).reshape(-1, 2)
        wb = np.array([w[1] for w in other_w] + [w1 for _, w1 in own]).reshape(-1, 2)
        for _ in range(4):
            layer = _ring(li, ss, q, d, n1, n2, nb, cut, tw)
            loops = [lp2.points for lp2 in domain.loops] + [L.polygon for L in layers] + [layer.polygon]
            try:
                bad = bool(find_intersections(loops))
            except Exception:  # noqa: BLE001 - a failed check is a crossing
                bad = True
            if not bad:  # its own wakes from the ring's trailing-edge points (they leave the ring there)
                wa = np.vstack([wa0] + [layer.polygon[layer.cut[k]][None] for k, _ in own])
                bad = _crosses(layer.polygon, np.roll(layer.polygon, -1, axis=0), wa, wb)
            if not bad:
                break
            d = 0.5 * d
        else:
            raise TopologyError(f"generate: the O-layer round element {lp.name!r} crosses itself, another "
                                f"loop, ring or wake even at 1/8 of its offset")
        layers.append(layer)
    return layers


def _raised(d: np.ndarray, s: np.ndarray, length: float) -> np.ndarray:
    """Each offset ``d`` raised to the largest of the others less ``AUTOTOPO_OLAYER_SLOPE``
    times their arclength from it round the loop (``s`` the vertices' arclengths).

    Examples
    --------
    >>> _raised(np.array([1.0, 0.1, 1.0, 1.0]), np.array([0.0, 0.5, 1.0, 2.0]), 3.0).tolist()
    [1.0, 0.75, 1.0, 1.0]
    """
    gap = np.abs(s[:, None] - s[None, :])
    gap = np.minimum(gap, length - gap)
    return np.max(d[None, :] - constants.AUTOTOPO_OLAYER_SLOPE * gap, axis=1)


def _ring(li: int, ss: np.ndarray, q: np.ndarray, d: np.ndarray, n1: np.ndarray, n2: np.ndarray,
          nb: np.ndarray, cut: np.ndarray, tw: np.ndarray) -> Layer:
    pts: list[np.ndarray] = []
    n = len(q)
    inner, outer, at = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64), np.full(n, -1, dtype=np.int64)
    for k in range(n):
        if cut[k]:  # round the trailing edge, one offset downstream along the wake
            a, b = q[k] + d[k] * n1[k], q[k] + d[k] * n2[k]
            inner[k] = len(pts)
            at[k] = len(pts) + 2
            outer[k] = len(pts) + 4
            pts.extend([a, a + d[k] * tw[k], q[k] + d[k] * tw[k], b + d[k] * tw[k], b])
        else:
            inner[k] = outer[k] = len(pts)
            pts.append(q[k] + d[k] * nb[k])
    return Layer(li, ss, np.array(pts), inner, outer, at)


def wakes_through_rings(layers: list[Layer], chains: list[np.ndarray], ends: list[tuple]) -> list[np.ndarray]:
    """The wake chains with their first edge ending at the ring's trailing-edge point.

    A wake from wall vertex ``k`` of a ring's element is given as its wall vertex, the ring's
    trailing-edge point (the same coordinates, so the triangulation takes them as one vertex)
    and then its points more than twice the offset downstream (the end is always kept).
    """
    at = {}
    for L in layers:
        for k in np.flatnonzero(L.cut >= 0):
            at[(L.loop, float(L.s[k]))] = L.polygon[L.cut[k]]
    out = []
    for c, (e0, _) in zip(chains, ends):
        p = at.get((e0[0], float(e0[1]))) if e0 is not None else None
        if p is None:
            out.append(c)
            continue
        d = float(np.hypot(*(p - c[0])))
        far = np.hypot(*(c - c[0]).T) > 2.0 * d
        far[-1] = True
        out.append(np.vstack([c[:1], p[None], c[far]]))
    return out


def attach_layers(domain: Domain, layers: list[Layer], xy: np.ndarray, vl: np.ndarray, vs: np.ndarray,
                  loop_s: list[np.ndarray], faces: list[list[int]], cset: set[tuple[int, int]]
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[list[int]], set[tuple[int, int]]]:
    """Add the layer blocks to the faces of the triangulated domain outside the rings.

    The ring points are found in ``xy`` (the triangulation may have put midpoints on ring
    sides); the wall side under a ring side split into ``m`` pieces is split into ``m`` arcs,
    each new wall vertex at the foot of its ring point on the wall (so the new normal side is
    normal to the wall), or where that is not in order on the arc, at the ring point's length
    fraction of the arc. Wall vertices the triangulation put on the wall inside the layer are
    dropped. ``loop_s`` is updated in place. Returns ``xy, vl, vs, faces, cset`` with unused
    vertices removed and the normal sides added to ``cset`` (so that they are kept).
    """
    from scipy.spatial import cKDTree

    tree = cKDTree(xy)
    tol = 1e-12 * domain.diagonal
    xy_l, vl_l, vs_l = list(xy), list(vl), list(vs)
    faces = [list(f) for f in faces]
    cset = set(cset)
    for L in layers:
        lp = domain.loops[L.loop]
        wall = [_vertex(vl, vs, L.loop, s) for s in L.s]
        ring_ids = [int(i) for i in tree.query(L.polygon)[1]]
        if np.hypot(*(xy[ring_ids] - L.polygon).T).max() > tol:
            raise TopologyError(f"generate: a ring point of the O-layer of {lp.name!r} is missing from the triangulation")
        n = len(L.s)
        new_s = []
        for k in range(n):
            k2 = (k + 1) % n
            r0, r1 = L.polygon[L.outer[k]], L.polygon[L.inner[k2]]
            between = _points_on_segment(xy, r0, r1, tol)
            chain = [ring_ids[L.outer[k]]] + between + [ring_ids[L.inner[k2]]]
            rp = xy[chain]
            frac = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(rp, axis=0).T))])
            frac /= frac[-1]
            s0, ds = float(L.s[k]), float(lp.arc_length(L.s[k], L.s[k2]))
            wk = [wall[k]]
            u_prev = 0.0
            for f, r in zip(frac[1:-1], rp[1:-1]):
                # the foot of the ring point on the wall (a normal side), if it lies in order on
                # this wall side; else the same length fraction of the arc as of the ring side
                u = float(lp.arc_length(s0, lp.project(r)[0]))
                if not u_prev + 1e-6 * ds < u < ds * (1 - 1e-6):
                    u = max(f * ds, u_prev + 1e-6 * ds)
                u_prev = u
                s = float(np.mod(s0 + u, lp.length))
                new_s.append(s)
                wk.append(len(xy_l))
                xy_l.append(lp.point_at(s))
                vl_l.append(L.loop)
                vs_l.append(s)
            wk.append(wall[k2])
            for j in range(len(chain) - 1):
                faces.append([wk[j], wk[j + 1], chain[j + 1], chain[j]])
            for u, v in zip(wk, chain):
                cset.add((min(u, v), max(u, v)))
        for k in np.flatnonzero(L.cut >= 0):
            # the two wedge blocks round the trailing edge, between the normal sides and the wake
            i0 = int(L.inner[k])
            a, cu, pw, cl, b = (ring_ids[i] for i in range(i0, i0 + 5))
            for i in range(i0, i0 + 4):
                if _points_on_segment(xy, L.polygon[i], L.polygon[i + 1], tol):
                    raise TopologyError(f"generate: the triangulation split the O-layer of {lp.name!r} round its "
                                        f"trailing edge at {L.polygon[i].round(6).tolist()}; try another density")
            faces.append([a, wall[k], pw, cu])
            faces.append([pw, wall[k], b, cl])
        loop_s[L.loop] = np.unique(np.concatenate([np.asarray(L.s, dtype=np.float64), new_s]))
    xy2, vl2, vs2 = np.array(xy_l), np.array(vl_l), np.array(vs_l)
    # wall vertices inside the layers that the triangulation added are no longer used
    ref = np.zeros(len(xy2), dtype=bool)
    for f in faces:
        ref[f] = True
    new = np.cumsum(ref) - 1
    faces = [[int(new[v]) for v in f] for f in faces]
    cset = {(int(min(new[a], new[b])), int(max(new[a], new[b]))) for a, b in cset if ref[a] and ref[b]}
    return xy2[ref], vl2[ref], vs2[ref], faces, cset


def _vertex(vl: np.ndarray, vs: np.ndarray, li: int, s: float) -> int:
    hit = np.flatnonzero((vl == li) & (vs == s))
    if len(hit) == 0:
        raise TopologyError(f"generate: the wall vertex at arclength {s:.9g} of loop {li} is missing")
    return int(hit[0])


def _points_on_segment(xy: np.ndarray, a: np.ndarray, b: np.ndarray, tol: float) -> list[int]:
    """Indices of the points of ``xy`` strictly inside segment a-b (within ``tol``), from a to b."""
    e = b - a
    L2 = float((e * e).sum())
    t = ((xy - a) * e).sum(axis=1) / L2
    off = np.abs((xy[:, 0] - a[0]) * e[1] - (xy[:, 1] - a[1]) * e[0]) / np.sqrt(L2)
    ok = (t > 1e-9) & (t < 1 - 1e-9) & (off <= max(tol, 1e-9 * np.sqrt(L2)))
    idx = np.flatnonzero(ok)
    return [int(i) for i in idx[np.argsort(t[idx])]]

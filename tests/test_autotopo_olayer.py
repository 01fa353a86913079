"""The O-layer option of the automatic topology (issue 5): ``generate(domain, o_layer=True)``.

Validity on every case of ``test_autotopo_generate.CASES`` (the multi-element ones with
``-m slow``), one wall side per layer block, normal sides within the bound the construction
gives (mbtopo/topology/generate/olayer.py), the ring wrapping sharp trailing edges (with wedge
blocks either side of the wake) and blunt bases, the ring thickness in a narrow gap.
"""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo import constants
from mbtopo.geometry import Domain, Loop, naca
from mbtopo.topology import generate
from mbtopo.topology.generate.olayer import segment_distance
from mbtopo.topology.generate.wake import cast_wakes
from mbtopo.topology.validate import euler_sums

from test_autotopo_generate import CASES

SLOW_CASES = ("nlr7301", "williams", "30p30n")
O_LAYER_CASES = [n if n not in SLOW_CASES else pytest.param(n, marks=pytest.mark.slow) for n in sorted(CASES)]


def _turn(u: np.ndarray, v: np.ndarray) -> float:
    """Unsigned angle (degrees) from direction u to direction v."""
    return float(np.degrees(abs(np.arctan2(u[0] * v[1] - u[1] * v[0], u @ v))))


def _wall_neighbours(topo) -> tuple[dict[int, int], dict[int, int]]:
    """Next and previous vertex along the element walls (exterior curves of loops >= 1)."""
    nxt, prv = {}, {}
    for c in range(topo.n_curves):
        cl = topo.curve_loop(c)
        if cl is not None and cl[0] >= 1:
            a, b = topo.curve_ends(c)
            nxt[a], prv[b] = b, a
    return nxt, prv


def ring_blocks(topo) -> list[tuple[int, int, list[tuple[int, int, float]]]]:
    """Every block with a side on an element wall: ``(block, number of wall sides, normal sides)``.

    For a block with one wall side from corner ``a`` to ``b``, the normal sides are the sides
    from ``a`` and from ``b`` to the far corners; each is given as ``(wall vertex, far vertex,
    deviation)``, the deviation being its angle (degrees) to the inward normal of the block's
    wall chord.
    """
    V = topo.vertices
    out = []
    for bi in range(topo.n_blocks):
        sides = topo.block_sides(bi)
        wall = [s for s, (c, _) in enumerate(sides) if (topo.curve_loop(c) or (0,))[0] >= 1]
        if not wall:
            continue
        normals = []
        if len(wall) == 1:
            s = wall[0]
            blk = topo.blocks[bi]
            a, b = int(blk[s]), int(blk[(s + 1) % 4])
            ch = V[b] - V[a]
            n_in = np.array([-ch[1], ch[0]]) / np.hypot(*ch)  # the block lies left of its side
            for v, o in ((a, int(blk[(s + 3) % 4])), (b, int(blk[(s + 2) % 4]))):
                normals.append((v, o, _turn(n_in, V[o] - V[v])))
        out.append((bi, len(wall), normals))
    return out


def _half_turn(topo, v: int, nxt: dict[int, int], prv: dict[int, int]) -> float:
    V = topo.vertices
    return 0.5 * _turn(V[v] - V[prv[v]], V[nxt[v]] - V[v])


def check_ring(topo) -> None:
    """One wall side per block on a wall, and normal sides within the construction's bound.

    The bound: a ring point is put on the bisector of the normals of the two wall chords at
    its vertex, so its normal side is within half the wall's turn there of each chord normal.
    A vertex added later on a wall side (under a ring side split by the triangulation or by a
    chord) gets a normal side between those at the ends of the wall side, and its new wall
    chords turn from the old one by at most half that side's arc, itself at most
    ``AUTOTOPO_MAX_TURN`` (the sizing rule). So each normal side at vertex ``v`` is within
    the largest half-turn at ``v`` and its two wall neighbours, plus half of
    ``AUTOTOPO_MAX_TURN``. At a sharp trailing edge the half-turn is about 90 deg and the bound
    says little there; test_ring_wraps_sharp_te checks those sides.
    """
    nxt, prv = _wall_neighbours(topo)
    rings = ring_blocks(topo)
    assert rings
    several = [bi for bi, nw, _ in rings if nw != 1]
    assert not several, f"blocks with more than one wall side: {several}"
    slack = 0.5 * np.degrees(constants.AUTOTOPO_MAX_TURN)
    for bi, _, normals in rings:
        for v, o, dev in normals:
            bound = max(_half_turn(topo, u, nxt, prv) for u in (v, nxt[v], prv[v])) + slack
            assert dev <= bound, (f"block {bi}: the normal side {v}->{o} at {topo.vertices[v].round(5).tolist()} "
                                  f"is {dev:.2f} deg off the wall normal (bound {bound:.2f})")


@pytest.mark.parametrize("name", O_LAYER_CASES)
def test_o_layer_valid(name: str) -> None:
    dom = CASES[name]()
    topo = generate(dom, p=4, o_layer=True)
    assert topo.errors() == []
    e = euler_sums(topo)
    assert e["chi"] == 1 - len(dom.elements) and e["singularity"] == 4 * e["chi"], e
    if dom.elements:
        check_ring(topo)


@pytest.mark.parametrize("name", ["naca0012", "rae2822", "nozzle"])
def test_ring_wraps_sharp_te(name: str) -> None:
    # at a sharp trailing edge four blocks meet: two layer blocks whose normal sides there are
    # along their own wall chord's normal, and two wedge blocks with no wall side whose common
    # side is the wake's first edge, to the ring's trailing-edge point on the wake
    dom = CASES[name]()
    topo = generate(dom, p=4, o_layer=True)
    V = topo.vertices
    rings = ring_blocks(topo)
    layer = {bi for bi, _, _ in rings}
    for w in cast_wakes(dom):
        v = int(np.argmin(np.hypot(*(V - w.start).T)))
        assert np.hypot(*(V[v] - w.start)) < 1e-9
        at = set(np.flatnonzero((topo.blocks == v).any(axis=1)).tolist())
        assert len(at) == 4 and len(at & layer) == 2, at
        at_te = [d for _, _, ns in rings for u, _, d in ns if u == v]
        assert len(at_te) == 2
        # the chord there is the placed one unless split (then it turns by at most half its arc)
        assert max(at_te) <= 0.5 * np.degrees(constants.AUTOTOPO_MAX_TURN), at_te
        wedges = [topo.blocks[b] for b in at - layer]
        common = (set(wedges[0].tolist()) & set(wedges[1].tolist())) - {v}
        assert len(common) == 1
        p = V[common.pop()]
        u = (w.end - w.start) / np.hypot(*(w.end - w.start))
        assert abs(u[0] * (p - V[v])[1] - u[1] * (p - V[v])[0]) < 1e-9 and u @ (p - V[v]) > 0
        # the wake is made of block edges from there
        assert np.hypot(*(V - w.end).T).min() < 1e-6


def test_ring_wraps_blunt_base() -> None:
    dom = Domain.with_farfield([naca("0012", n=100, sharp_te=False)], "box:20")
    assert cast_wakes(dom) == []
    topo = generate(dom, p=4, o_layer=True)
    assert topo.errors() == []
    check_ring(topo)
    # the ring wraps each base corner: two blocks meet there, both layer blocks sharing the
    # corner's normal side (a cut ring would give four)
    lp = dom.elements[0]
    V = topo.vertices
    layer = {bi for bi, nw, _ in ring_blocks(topo) if nw == 1}
    for c in lp.points[lp.features]:
        v = int(np.argmin(np.hypot(*(V - c).T)))
        assert np.hypot(*(V[v] - c)) < 1e-12
        at = set(np.flatnonzero((topo.blocks == v).any(axis=1)).tolist())
        assert len(at) == 2 and at <= layer, at


def test_o_layer_narrow_gap_thickness() -> None:
    # two cylinders 0.1 apart: each ring point stays within AUTOTOPO_OLAYER_GAP_FRACTION of the
    # distance from its wall vertex to the other cylinder, so the rings leave half the gap
    t = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    c1 = Loop("c1", np.column_stack([-0.55 + 0.5 * np.cos(t), 0.5 * np.sin(t)])[::-1])
    c2 = Loop("c2", np.column_stack([0.55 + 0.5 * np.cos(t), 0.5 * np.sin(t)])[::-1])
    dom = Domain.with_farfield([c1, c2], "box:10")
    topo = generate(dom, p=3, o_layer=True)
    assert topo.errors() == []
    check_ring(topo)
    V = topo.vertices
    checked = 0
    for _, _, ns in ring_blocks(topo):
        for v, o, _ in ns:
            other = dom.loops[2 if topo.vertex_loop[v] == 1 else 1].points
            gap = float(segment_distance(V[v][None], other, np.roll(other, -1, axis=0))[0])
            thick = float(np.hypot(*(V[o] - V[v])))
            assert thick <= constants.AUTOTOPO_OLAYER_GAP_FRACTION * gap * (1 + 1e-9), (V[v], thick, gap)
            checked += gap < 0.2
    assert checked >= 4  # the vertices facing the gap were among them


def test_ring_is_not_pinched_behind_nlr7301_blunt_bases() -> None:
    """NLR 7301 (both elements with blunt bases, two wall sides of about 0.00045 each) at the
    default p: the ring point behind the middle of each base was 0.00022-0.00029 off the base
    (half the base sides' mean length) against 0.0035-0.004 at the base corners, and the
    wall-normal lines there, in a chord class of 38-43 cells, could not start with a 1e-5 cell
    (0.52-0.60 of it). With the offsets raised to their neighbours' less
    ``AUTOTOPO_OLAYER_SLOPE`` times the arclength, every normal side of the ring is at least
    0.001 long (0.0016 measured) and the 8000-cell grid keeps every first cell within 5 % of
    1e-5."""
    from mbtopo.grid import generate as grid
    from mbtopo.grid.quality import first_layer_heights

    topo = generate(CASES["nlr7301"](), o_layer=True)
    V = topo.vertices
    thick = [float(np.hypot(*(V[o] - V[v]))) for _, _, ns in ring_blocks(topo) for v, o, _ in ns]
    assert min(thick) >= 0.001, min(thick)
    h = first_layer_heights(grid(topo, wall_spacing=1e-5, max_cells=8000)) / 1e-5
    assert h.min() >= 0.95 and h.max() <= 1.05, (h.min(), h.max())

"""The hand-made 30P-30N start of the gallery's high-lift case (Figs. 17-18): about 80 blocks.

Built, like :func:`mbtopo.gallery.shapes.williams`, from named features of the loops
(:mod:`mbtopo.gallery.loopfeatures`), with :func:`mbtopo.topology.from_blocks`; interior curves
start straight.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..errors import TopologyError
from ..geometry import Domain
from ..geometry.loop import Loop
from ..topology import Topology, from_blocks
from .loopfeatures import arc_index, bisect_cw, facing, into_fluid, sharpest, side_normal, unit

__all__ = ["high_lift_30p30n", "high_lift_files"]


#: Level distances of the 30P-30N start, in main-element chords, along each line leaving a wall:
#: slat lines (near layer, middle ring); main upper (slat-wake layer, near layer, middle ring);
#: flap upper (main-wake layer, then the main's three); lower lines (near layer, middle ring).
_HL_SLAT, _HL_MAIN, _HL_FLAP, _HL_LOW = (0.06, 0.35), (0.04, 0.12, 0.4), (0.025, 0.06, 0.14, 0.42), (0.1, 0.4)
#: Stations of the lines leaving the main upper surface: fractions of its arclength from the point
#: nearest the slat trailing edge to the main trailing edge.
_HL_UPPER = (0.08, 0.3, 0.52, 0.75)
#: First level below the flap-cove corner c_lo (main chords): deeper than the main's near layer, so
#: that the nose block's side from the flap lower surface leaves it less obliquely.
_HL_COVE = 0.15
#: Near wake: how far (main chords) the wake station lies behind the flap trailing edge, along the
#: flap chord; far field: how much the ray positions are spread out about the centre on the box.
_HL_WAKE, _HL_FAN = 0.3, 6.0
#: Where the flap-gap vertex sits: this fraction of the flap-nose arclength from the leading edge
#: to the point nearest the main trailing edge.
_HL_FLAP_GAP = 0.7
#: A loop point is a corner (the slat cove cusp, the flap-cove corners) if the loop turns there by
#: at least this many degrees; the smooth surfaces of the section turn by under 15 at a point.
_HL_CORNER_DEG = 45.0
#: The middle ring above and below the configuration: how far (main chords) beyond its extreme y.
_HL_RING = 0.3


def _columns(lines: list[tuple[str, ...]], below: bool = False) -> list[str]:
    """Blocks, as corner names, between consecutive lines given west to east as (wall, level 1, ...).

    Examples
    --------
    >>> _columns([("a", "a1"), ("b", "b1")]), _columns([("a", "a1"), ("b", "b1")], below=True)
    (['a b b1 a1'], ['a1 b1 b a'])
    """
    out = []
    for w, e in zip(lines, lines[1:]):
        for j in range(len(w) - 1):
            out.append(f"{w[j + 1]} {e[j + 1]} {e[j]} {w[j]}" if below else f"{w[j]} {e[j]} {e[j + 1]} {w[j + 1]}")
    return out


def high_lift_files() -> list[Path]:
    """The bundled 30P-30N element files (slat, main, flap).

    Examples
    --------
    >>> [p.name.split("-")[2] for p in high_lift_files()]
    ['Slat', 'Main', 'Flap']
    """
    from ..demo import bundled_30p30n

    return bundled_30p30n()


def high_lift_30p30n(p: int = 30, chords: float = 20.0,
                     files: Sequence[str | os.PathLike[str]] | None = None) -> Topology:
    """A hand-made coarse C/H-type topology of about 80 blocks round the 30P-30N section (Figs. 17-18).

    Built from named features of the three loops, never from tabulated coordinates: on the slat
    its trailing edge (``s_te``, rightmost point), cove cusp (``s_k``, the sharpest corner after
    the trailing edge), leading edge (``s_le``, leftmost), the arclength midpoints of its upper
    and lower surfaces, and the cove point ``s_c`` seen from the main leading edge most nearly
    along its normal; on the main element its leading and trailing edges (extreme x), the
    flap-cove corners (``c_hi``, ``c_lo``: the two sharpest corners after the trailing edge), the
    point nearest the slat trailing edge (``m_g``) and arclength stations; on the flap its leading
    edge, the two corners of its blunt trailing edge (``f_tu``, ``f_tl``), a nose point ``f_g``
    most of the way from the leading edge to the point nearest the main trailing edge, and
    arclength stations. The far field is the box of
    :func:`mbtopo.geometry.box` (``chords`` overall chords). ``files`` (slat, main, flap) replaces
    the bundled files; all offsets scale with the main chord, so a scaled and shifted copy of the
    section gives the same layout scaled and shifted.

    Layout, west to east. A C-cut runs from the slat leading edge to the west far field. Above the
    configuration, lines leave the walls along their normals (two on the slat, five on the main,
    two on the flap) and cross a near layer and a middle ring of free vertices to the top; the
    slat and main trailing edges each get four blocks (upper normal, wake, gap line, cove wall):
    the slat wake lands on the main's first layer, the slat-gap block lies between it and the
    main nose, and the gap line ``s_te``-``m_g`` closes the slat cove, which the main's own C-cut
    (from its leading edge to the slat cove) splits in two above the cusp line ``s_k``-main lower
    surface. The main wake lands on the flap's first layer over the flap-gap block; the flap cove
    is one block (shelf, cove wall, the cove curve ``c_lo``-``f_g``, the gap line ``m_te``-``f_g``)
    above a nose block that wraps the flap leading edge. Below, lines leave the slat (two), the
    main lower surface (three and the cove corner ``c_lo``) and the flap lower surface (two and
    ``f_tl``) down to the bottom. Behind the blunt flap trailing edge, a base block and a wake
    station (behind the trailing edge along the flap chord, turning towards the vertical) lead to
    the east side. Each far-field corner is the corner of one block: the slat's upper and lower
    middle-ring vertices send one ray west and one to the top (bottom), so they are vertices of
    five blocks.

    The result is not validated (as :func:`mbtopo.topology.from_blocks`): on other geometry, call
    :meth:`Topology.validate`.

    Raises
    ------
    TopologyError
        Not three element files, ``p`` below 2, or a slat without a cove cusp, a main element
        without two flap-cove corners or a flap without a blunt trailing edge (the missing
        feature is named).

    Examples
    --------
    >>> t = high_lift_30p30n(p=6).validate()
    >>> 70 <= t.n_blocks <= 90, t.errors()
    (True, [])
    """
    from ..geometry import box

    files = high_lift_files() if files is None else list(files)
    if len(files) != 3:
        raise TopologyError(f"high_lift_30p30n: need three element files (slat, main, flap), got {len(files)}")
    dom = Domain.from_files(files, farfield=box(chords=chords), names=["slat", "main", "flap"])
    slat, main, flap = dom.elements
    P: dict[str, np.ndarray] = {}
    # --- features ---------------------------------------------------------------------------------
    i_ste = int(np.argmax(slat.points[:, 0]))
    def away(lp: Loop, i: int, j: int) -> bool:  # points i and j more than two loop points apart
        return min((i - j) % len(lp.points), (j - i) % len(lp.points)) > 2

    i_sk = next((i for i in sharpest(slat, 4, _HL_CORNER_DEG) if away(slat, i, i_ste)), None)
    i_sle = int(np.argmin(slat.points[:, 0]))
    i_mte, i_mle = int(np.argmax(main.points[:, 0])), int(np.argmin(main.points[:, 0]))
    cove = [i for i in sharpest(main, 6, _HL_CORNER_DEG) if away(main, i, i_mte)][:2]
    base = sharpest(flap, 2, _HL_CORNER_DEG)
    for missing, what in ((i_sk is None, "slat: no cove cusp away from its trailing edge"),
                          (len(cove) < 2, "main: fewer than two flap-cove corners away from its trailing edge"),
                          (len(base) < 2, "flap: its blunt trailing edge needs two corners")):
        if missing:
            raise TopologyError(f"high_lift_30p30n: {what} (loop points turning by {_HL_CORNER_DEG:g} deg or more)")
    i_chi, i_clo = sorted(cove, key=lambda i: -main.points[i, 1])
    i_fle = int(np.argmin(flap.points[:, 0]))
    i_ftu, i_ftl = sorted(base, key=lambda i: -flap.points[i, 1])
    cm = float(main.points[i_mte, 0] - main.points[i_mle, 0])
    i_mg = int(np.argmin(np.hypot(*(main.points - slat.points[i_ste]).T)))
    # the flap-gap vertex: on the flap nose, most of the way from the leading edge to the point
    # nearest the main trailing edge (there the gap line would run along the wall normal and leave
    # the cove curve a sliver of the nose)
    i_near = int(np.argmin(np.hypot(*(flap.points - main.points[i_mte]).T)))
    i_fg = arc_index(flap, i_fle, i_near, _HL_FLAP_GAP)
    wall = {  # name: (loop, index)
        "s_te": (slat, i_ste), "s_k": (slat, i_sk), "s_le": (slat, i_sle),
        "s_c": (slat, facing(slat, i_ste, i_sk, main.points[i_mle], into_fluid(main, main.points[i_mle]))),
        "s_b": (slat, arc_index(slat, i_sk, i_sle, 0.5)),
        "s_u": (slat, arc_index(slat, i_sle, i_ste, 0.5)),
        "m_te": (main, i_mte), "m_le": (main, i_mle), "c_hi": (main, i_chi), "c_lo": (main, i_clo),
        "m_g": (main, i_mg), "m_k": (main, arc_index(main, i_clo, i_mle, 0.95)),
        "m_l2": (main, arc_index(main, i_clo, i_mle, 0.6)), "m_l3": (main, arc_index(main, i_clo, i_mle, 0.3)),
        "f_g": (flap, i_fg), "f_tu": (flap, i_ftu), "f_tl": (flap, i_ftl),
        "f_u1": (flap, arc_index(flap, i_fg, i_ftu, 0.3)),
        "f_l1": (flap, arc_index(flap, i_ftl, i_fle, 0.7)), "f_l2": (flap, arc_index(flap, i_ftl, i_fle, 0.45)),
    }
    for k, f in enumerate(_HL_UPPER):
        wall[f"m_u{k + 1}"] = (main, arc_index(main, i_mg, i_mte, f))
    for n, (lp, i) in wall.items():
        P[n] = lp.points[i].copy()

    def normal(n: str, before: bool | None = None) -> np.ndarray:
        lp, i = wall[n]
        if before is None:
            return unit(side_normal(lp, i, True) + side_normal(lp, i, False))
        return side_normal(lp, i, before)

    y_hi = max(float(lp.points[:, 1].max()) for lp in dom.elements) + _HL_RING * cm
    y_lo = min(float(lp.points[:, 1].min()) for lp in dom.elements) - _HL_RING * cm

    def line(base: str, d: np.ndarray, names: list[str], dist: tuple[float, ...], up: float = 0.0,
             first_y: float | None = None) -> None:
        # the first level along d (down or up to y = first_y if given); further levels turn halfway
        # towards +y (up = 1) or -y (up = -1), and the last of those ends on the middle ring y_hi / y_lo
        far = unit(d + np.array([0.0, up])) if up else d
        for k, (n, h) in enumerate(zip(names, dist)):
            P[n] = P[base] + h * cm * d if k == 0 else P[names[0]] + (h - dist[0]) * cm * far
        if first_y is not None:
            P[names[0]] = P[base] + (first_y - P[base][1]) / d[1] * d
        if up:
            y_ring, src, dd = (y_hi if up > 0 else y_lo), P[names[-2]] if len(names) > 1 else P[base], \
                (far if len(names) > 1 else d)
            P[names[-1]] = src + (y_ring - src[1]) / dd[1] * dd

    # --- lines from the walls (free vertices) ------------------------------------------------------
    line("s_le", normal("s_le"), ["a0", "b0"], _HL_SLAT)
    line("s_u", normal("s_u"), ["a1", "b1"], _HL_SLAT)
    line("s_te", normal("s_te", before=True), ["a2", "b2"], _HL_SLAT)
    for k, n in ((3, "m_u1"), (4, "m_u2"), (5, "m_u3"), (6, "m_u4")):
        line(n, normal(n), [f"w{k}", f"a{k}", f"b{k}"], _HL_MAIN, up=1.0)
    line("m_te", normal("m_te", before=True), ["wt", "at", "bt"], _HL_MAIN, up=1.0)
    line("f_u1", normal("f_u1"), ["v7", "w7", "a7", "b7"], _HL_FLAP, up=1.0)
    n8 = normal("f_tu", before=True)
    line("f_tu", n8, ["v8", "w8", "a8", "b8"], _HL_FLAP, up=1.0)
    line("s_b", unit(normal("s_b") + unit(np.array([-1.0, -1.0]))), ["cb", "db"], _HL_LOW)
    line("s_k", normal("s_k", before=False), ["c1", "d1"], _HL_LOW, up=-1.0)
    line("m_k", unit(normal("m_k") + np.array([0.0, -1.0])), ["c2", "d2"], _HL_LOW, up=-1.0, first_y=P["c1"][1])
    line("m_l2", normal("m_l2"), ["c3", "d3"], _HL_LOW, up=-1.0)
    line("m_l3", normal("m_l3"), ["cm", "dm"], _HL_LOW, up=-1.0)
    lp, i = wall["c_lo"]
    d4 = bisect_cw(unit(P["f_g"] - P["c_lo"]), unit(lp.points[(i + 1) % len(lp.points)] - P["c_lo"]))
    line("c_lo", d4, ["c4", "d4"], (_HL_COVE, _HL_LOW[1]), up=-1.0)
    line("f_l1", normal("f_l1"), ["g5"], _HL_LOW[1:], up=-1.0)
    line("f_l2", normal("f_l2"), ["g6"], _HL_LOW[1:], up=-1.0)
    n8l = normal("f_tl", before=False)
    line("f_tl", n8l, ["g8"], _HL_LOW[1:], up=-1.0)
    # near wake: a station behind the flap trailing edge along the flap chord, its vertices as far
    # from it as those of the trailing-edge lines, along those lines turned halfway to the vertical
    # (so that its blocks turn from the flap's incidence towards the east side)
    chord = unit(0.5 * (P["f_tu"] + P["f_tl"]) - flap.points[i_fle])
    for te, d, names in (("f_tu", n8, ("v8", "w8", "a8", "b8")), ("f_tl", n8l, ("g8",))):
        z0 = P[te] + _HL_WAKE * cm * chord
        P["z" + te[-1]] = z0
        turn = unit(d + np.array([0.0, np.sign(d[1])]))
        for a in names:
            P["z" + a[0]] = z0 + np.hypot(*(P[a] - P[te])) * turn
    # --- far field: rays spread about the centre onto the box ---------------------------------------
    x0, y0, x1, y1 = dom.outer.bbox
    xc, yc = 0.5 * (P["s_le"] + P["f_tu"])
    fan = _HL_FAN

    def on(side: str, src: str, name: str) -> None:
        x, y = P[src]
        P[name] = np.array({"N": (xc + fan * (x - xc), y1), "S": (xc + fan * (x - xc), y0),
                            "E": (x1, yc + fan * (y - yc)), "W": (x0, yc + fan * (y - yc))}[side])

    on("W", "b0", "W")
    for k in (2, 3, 4, 5, 6, "t", 7, 8):
        on("N", f"b{k}", f"N{k}")
    on("N", "zb", "Nz")
    for z in ("zb", "za", "zw", "zv", "zu", "zl", "zg"):
        on("E", z, "E" + z[1])
    for src, name in (("d1", "S1"), ("d2", "S2"), ("d3", "S3"), ("dm", "Sm"), ("d4", "S4"), ("g5", "S5"), ("g6", "S6"),
                      ("g8", "S8"), ("zg", "Sz")):
        on("S", src, name)
    for name, xy in (("NW", (x0, y1)), ("SW", (x0, y0)), ("NE", (x1, y1)), ("SE", (x1, y0))):
        P[name] = np.array(xy)
    # the west corners: the slat's upper (b1) and lower (db) ring vertices each send a ray west and
    # one to the top (bottom), so that each far-field corner is the corner of one block (b1 and db
    # are vertices of five blocks)
    on("W", "b1", "W1")
    on("W", "db", "W2")
    on("N", "b1", "N1")
    on("S", "db", "S0")
    corners = [
        # C-cut to the slat's upper line (to NW) and on to the slat trailing edge
        "s_le s_u a1 a0", "a0 a1 b1 b0", "b0 b1 W1 W", "b1 N1 NW W1",
        "s_u s_te a2 a1", "a1 a2 b2 b1", "b1 b2 N2 N1",
        # slat cove (split by the main C-cut m_le-s_c) and the slat gap under the slat wake
        "s_c m_le m_g s_te", "s_k m_k m_le s_c", "m_g m_u1 w3 s_te",
        "s_te w3 a3 a2", "a2 a3 b3 b2", "b2 b3 N3 N2",
        # main upper surface, four layers
        *_columns([("m_u1", "w3", "a3", "b3", "N3"), ("m_u2", "w4", "a4", "b4", "N4"), ("m_u3", "w5", "a5", "b5", "N5"),
                   ("m_u4", "w6", "a6", "b6", "N6"), ("m_te", "wt", "at", "bt", "Nt")]),
        # flap cove, flap gap under the main wake, flap upper surface
        "c_hi c_lo f_g m_te", "f_g f_u1 v7 m_te",
        "m_te v7 w7 wt", "wt w7 a7 at", "at a7 b7 bt", "bt b7 N7 Nt",
        "f_u1 f_tu v8 v7", "v7 v8 w8 w7", "w7 w8 a8 a7", "a7 a8 b8 b7", "b7 b8 N8 N7",
        # near wake above the base, the base block, below; then out to the east side
        "f_tu zu zv v8", "v8 zv zw w8", "w8 zw za a8", "a8 za zb b8", "b8 zb Nz N8",
        "f_tl zl zu f_tu", "g8 zg zl f_tl", "S8 Sz zg g8",
        "zu Eu Ev zv", "zv Ev Ew zw", "zw Ew Ea za", "za Ea Eb zb", "zb Eb NE Nz",
        "zl El Eu zu", "zg Eg El zl", "Sz SE Eg zg",
        # below: slat (C-cut to the lower line to SW, then to the cusp)
        "cb s_b s_le a0", "db cb a0 b0", "W2 db b0 W", "SW S0 db W2",
        "cb c1 s_k s_b", "db d1 c1 cb", "S0 S1 d1 db",
        # main lower surface and the flap-cove corner
        "c1 c2 m_k s_k", "d1 d2 c2 c1", "S1 S2 d2 d1",
        *_columns([("m_k", "c2", "d2", "S2"), ("m_l2", "c3", "d3", "S3"), ("m_l3", "cm", "dm", "Sm"),
                   ("c_lo", "c4", "d4", "S4")], below=True),
        # flap nose and lower surface
        "c4 f_l1 f_g c_lo", "d4 g5 f_l1 c4", "S4 S5 g5 d4",
        "g5 g6 f_l2 f_l1", "S5 S6 g6 g5",
        "g6 g8 f_tl f_l2", "S6 S8 g8 g6",
    ]
    names = list(P)
    v = {n: i for i, n in enumerate(names)}
    blocks = [[v[n] for n in c.split()] for c in corners]
    return from_blocks(dom, [P[n] for n in names], blocks, p)

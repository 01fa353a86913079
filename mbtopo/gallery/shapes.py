"""Hand-made initial topologies of the gallery cases that :mod:`mbtopo.topology.examples` lacks.

Every topology is built from its parameters (geometry, then vertex positions, then blocks given
by four counter-clockwise corners) with :func:`mbtopo.topology.from_blocks`; nothing is
tabulated from a result. Interior curves start straight (a *coarse straight-sided* start).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidGeometryError, TopologyError
from ..geometry import Domain, read_airfoil
from ..geometry.loop import Loop
from ..topology import Topology, from_blocks
from ..topology.examples import square_farfield

__all__ = ["two_block_at", "nozzle_plume", "cavity", "marine_hull", "williams", "williams_files", "high_lift_30p30n",
           "high_lift_files"]


def two_block_at(x0: float, p: int = 10, amp: float = 0.4, n_wall: int = 65) -> Topology:
    """The §5.6 two-block case with the common edge started straight at ``x = x0``.

    Domain ``[0, 2] x [0, 1]`` with the right wall ``x = 2 + amp sin(pi y)`` (the curved wall)
    and the left wall ``x = 0`` (the straight wall); ``0 < x0 < 2``.

    Examples
    --------
    >>> t = two_block_at(0.5, p=8).validate()
    >>> t.n_blocks, float(t.vertices[1, 0])
    (2, 0.5)
    """
    if not 0.0 < x0 < 2.0:
        raise TopologyError(f"two_block_at: x0 = {x0!r} must lie strictly between 0 and 2")
    y = np.linspace(0.0, 1.0, n_wall)
    wall = np.column_stack([2.0 + amp * np.sin(np.pi * y), y])
    wall[0], wall[-1] = (2.0, 0.0), (2.0, 1.0)
    outer = Loop("walls", np.vstack([[[0.0, 0.0]], wall, [[0.0, 1.0]]]), kind="outer")
    xy = [[0, 0], [x0, 0], [2, 0], [2, 1], [x0, 1], [0, 1]]
    return from_blocks(Domain(outer), xy, [[0, 1, 4, 5], [1, 2, 3, 4]], p)


def nozzle_plume(p: int = 10, length: float = 8.0, height: float = 4.0) -> Topology:
    """A convergent axisymmetric-style nozzle (upper half, axis at ``y = 0``) and its plume.

    The outer loop runs along the axis to the outflow ``x = length``, up to the top
    ``y = height``, back to the inflow plane ``x = -1``, then along the outer nozzle surface
    from (-1, 1.3) to the lip (1, 0.7), across the lip base to (1, 0.6) and back along the
    convergent inner wall to the inlet (-1, 1.0). Five blocks: the nozzle interior, the plume
    core (axis to the lip line ``y = 0.6``), the lip's wake, the outer flow above it and the
    flow over the nozzle. All vertices lie on the boundary, so processing shapes the curves:
    the exit plane, the plume boundary and the lines from the lip.

    Examples
    --------
    >>> nozzle_plume(p=6).validate().n_blocks
    5
    """
    L, H = float(length), float(height)
    if not (L > 2.0 and H > 2.0):
        raise TopologyError(f"nozzle_plume: length {L!r} and height {H!r} must exceed 2")
    outer = Loop("nozzle", [[-1, 0], [L, 0], [L, H], [-1, H], [-1, 1.3], [1, 0.7], [1, 0.6], [-1, 1.0]],
                 kind="outer")
    # 0 inlet axis, 1 exit axis, 2 outflow axis, 3 outflow at lip height, 4 outflow above the
    # lip, 5 top-right, 6 top above the lip, 7 top-left, 8 outer nozzle start, 9 lip outer,
    # 10 lip inner, 11 inlet top.
    xy = [[-1, 0], [1, 0], [L, 0], [L, 0.6], [L, 1.0], [L, H], [1, H], [-1, H], [-1, 1.3], [1, 0.7],
          [1, 0.6], [-1, 1.0]]
    blocks = [[0, 1, 10, 11], [1, 2, 3, 10], [10, 3, 4, 9], [9, 4, 5, 6], [8, 9, 6, 7]]
    return from_blocks(Domain(outer), xy, blocks, p)


def cavity(p: int = 10, radius: float = 0.3, n_arc: int = 17) -> Topology:
    """An open cavity in a floor: right-angled leading edge, radiused trailing edge (Fig. 16).

    Floor ``y = 0`` from x = 0 to 6, a cavity 2 long and 1 deep from x = 1, whose downstream
    corner with the floor is a quarter circle of ``radius``; the top ``y = 2``. Six blocks: two
    in the cavity, split by a line from the cavity floor to a free vertex in the mouth, and four
    above. The free vertex and all interior curves are processed.

    Examples
    --------
    >>> t = cavity(p=6).validate()
    >>> t.n_blocks, int((~t.vertex_fixed).sum())
    (6, 1)
    """
    r = float(radius)
    if not 0.0 < r < 1.0:
        raise TopologyError(f"cavity: radius {r!r} must lie in (0, 1)")
    t = np.linspace(np.pi, np.pi / 2, n_arc)
    arc = np.column_stack([3.0 + r + r * np.cos(t), -r + r * np.sin(t)])
    pts = np.vstack([[[0, 0], [1, 0], [1, -1], [2, -1], [3, -1]], arc, [[6, 0], [6, 2], [3.0 + r, 2], [0, 2]]])
    outer = Loop("cavity", pts, kind="outer")
    xm = 0.5 * (1.0 + 3.0 + r)
    # 0 (0,0) 1 LE (1,0) 2 (1,-1) 3 (2,-1) 4 (3,-1) 5 TE (3+r,0) 6 (6,0) 7 (6,2)
    # 8 (3+r,2) 9 (xm,2) 10 (1,2) 11 (0,2) 12 free, mid mouth
    xy = [[0, 0], [1, 0], [1, -1], [2, -1], [3, -1], [3 + r, 0], [6, 0], [6, 2], [3 + r, 2], [xm, 2],
          [1, 2], [0, 2], [xm, 0.0]]
    blocks = [[2, 3, 12, 1], [3, 4, 5, 12], [0, 1, 10, 11], [1, 12, 9, 10], [12, 5, 8, 9], [5, 6, 7, 8]]
    return from_blocks(Domain(outer), xy, blocks, p)


def _hull(beam: float, draft: float, bilge: float, n: int) -> np.ndarray:
    """Starboard-to-port hull section below the waterline, from (beam/2, 0) to (-beam/2, 0)."""
    b, d, r = beam / 2.0, float(draft), float(bilge)
    side = np.column_stack([np.full(4, b), np.linspace(0.0, -(d - r), 4)])
    t = np.linspace(0.0, -np.pi / 2, n)
    turn = np.column_stack([b - r + r * np.cos(t), -(d - r) + r * np.sin(t)])
    keel = np.column_stack([np.linspace(b - r, 0.0, 4), np.full(4, -d)])
    half = np.vstack([side, turn[1:], keel[1:]])
    mirror = half[::-1][1:] * [-1.0, 1.0]
    return np.vstack([half, mirror])


def marine_hull(p: int = 10, beam: float = 2.0, draft: float = 0.8, bilge: float = 0.4,
                half: float = 5.0, depth: float = 4.0) -> Topology:
    """A ship-like hull section piercing a free surface, in a box whose top is the free surface.

    The outer loop is the box ``[-half, half] x [-depth, 0]`` with the hull (waterline beam
    ``beam``, ``draft``, bilge radius ``bilge``) cut out of its top edge. Six coarse
    straight-sided blocks, mirror-symmetric, with three free vertices: two beside the bilges
    and one below the keel.

    Examples
    --------
    >>> t = marine_hull(p=6).validate()
    >>> t.n_blocks, int((~t.vertex_fixed).sum())
    (6, 3)
    """
    if not (0 < bilge < draft < depth and 0 < beam / 2 < half and bilge < beam / 2):
        raise TopologyError(f"marine_hull: need 0 < bilge < draft < depth and bilge < beam/2 < half, got "
                            f"beam {beam!r}, draft {draft!r}, bilge {bilge!r}, half {half!r}, depth {depth!r}")
    hull = _hull(beam, draft, bilge, 9)
    box = [[-half, 0.0], [-half, -depth], [half, -depth], [half, 0.0]]
    outer = Loop("sea", np.vstack([hull[::-1][:0], box, hull]), kind="outer")
    b = beam / 2.0
    # 0 H1 (b,0), 1 keel (0,-draft), 2 H2 (-b,0), 3 TR, 4 BR, 5 bottom below keel, 6 BL, 7 TL,
    # 8 free starboard, 9 free below keel, 10 free port
    xy = [[b, 0], [0, -draft], [-b, 0], [half, 0], [half, -depth], [0, -depth], [-half, -depth], [-half, 0],
          [1.6 * b, -2.2 * draft], [0.0, -2.5 * draft], [-1.6 * b, -2.2 * draft]]
    blocks = [[0, 1, 9, 8], [1, 2, 10, 9], [8, 9, 5, 4], [10, 6, 5, 9], [0, 8, 4, 3], [7, 6, 10, 2]]
    return from_blocks(Domain(outer), xy, blocks, p)


_WILLIAMS_DATA = Path(__file__).resolve().parents[1] / "data" / "williams"


def williams_files() -> list[Path]:
    """The Williams two-element files (main, flap) shipped in ``mbtopo/data/williams``.

    Set ``MBTOPO_WILLIAMS_DIR`` to read them from elsewhere.

    Examples
    --------
    >>> [p.name for p in williams_files()]
    ['williams_main.dat', 'williams_flap.dat']
    """
    base = Path(os.environ.get("MBTOPO_WILLIAMS_DIR", _WILLIAMS_DATA))
    return [base / "williams_main.dat", base / "williams_flap.dat"]


def _nearest(lp: Loop, target: Any) -> np.ndarray:
    """The point of ``lp`` nearest to ``target`` (a loop point, so the vertex is on the loop)."""
    return lp.points[int(np.argmin(np.hypot(*(lp.points - np.asarray(target, dtype=float)).T)))].copy()


def _into_fluid(lp: Loop, q: np.ndarray) -> np.ndarray:
    """Unit normal of ``lp`` at its point ``q``, pointing into the domain (left of the loop direction)."""
    pts = lp.points
    i = int(np.argmin(np.hypot(*(pts - q).T)))
    d = pts[(i + 1) % len(pts)] - pts[i - 1]
    d = d / np.hypot(*d)
    return np.array([-d[1], d[0]])


def _bridge(a: np.ndarray, na: np.ndarray, b: np.ndarray, nb: np.ndarray, reach: float) -> np.ndarray:
    """Cubic Bezier from ``a`` to ``b`` leaving ``a`` along ``na`` and arriving at ``b`` along ``-nb``."""
    s = np.linspace(0.0, 1.0, 41)[:, None]
    c = (a, a + reach * na, b + reach * nb, b)
    return (1 - s) ** 3 * c[0] + 3 * (1 - s) ** 2 * s * c[1] + 3 * (1 - s) * s ** 2 * c[2] + s ** 3 * c[3]


#: Where the two Williams starts differ: far-field vertices (x of the top ones above the main LE,
#: from the main TE and from the free vertex P; x of the bottom ones below the main LE, from M,
#: from F_l and from the flap TE; y of the east ones for the flap and main wakes), P, and whether
#: the slot-inlet curve M-F_l is bent to leave both walls along their normals (A) or straight (B).
_WILLIAMS_STARTS: dict[str, dict[str, Any]] = {
    "A": {"top": (0.0, 0.9, 2.2), "bot": (-3.2, -1.8, 1.6, 3.0), "east": (-2.5, -0.6), "P": (1.42, -0.05),
          "bent": True},
    "B": {"top": (-0.6, 1.2, 2.6), "bot": (-3.6, -2.4, 1.2, 2.6), "east": (-3.0, -0.3), "P": (1.5, -0.02),
          "bent": False},
}

#: Williams slot-inlet vertices: M on the main lower surface and F_l on the flap lower surface
#: (the loop points nearest these targets), and how far (chords) the bent inlet curve of start A
#: runs along each wall normal before turning (the Bezier control distance).
_WILLIAMS_M, _WILLIAMS_FL, _WILLIAMS_REACH = (0.6, -0.05), (1.18, -0.108), 0.12


def williams(variant: str = "A", p: int = 10, half: float = 5.0) -> Topology:
    """A coarse 12-block H-type topology round the Williams main + flap (Figs. 21-24).

    The flap sits under the main element's sharp trailing edge (slot gap about 0.022 chord).
    The main TE gets four blocks (the k = 4 treatment of a sharp edge): its upper normal runs to
    the top of the far field, its lower normal ``c`` crosses the slot to ``F_u``, the flap point
    nearest the main TE, and its wake line runs above the flap to a free vertex ``P`` above the
    flap TE. Between ``c`` and the wake line, a strip block covers the flap's upper surface
    (the slot exit). The slot-inlet block is bounded by the main lower surface from ``M``
    (x about 0.6) to the TE, ``c``, the flap nose from ``F_u`` round the leading edge to
    ``F_l`` on the flap lower surface, and the inlet curve ``M``-``F_l``. The flap TE gets the
    same four-block treatment (upper normal to ``P``, wake, lower line). ``P`` is the only free
    vertex; lines run from the walls to a square far field of half-width ``half`` about (0.65, 0).

    ``variant`` "A" and "B" share this connectivity. A has well-placed block corners: the
    inlet curve leaves the main and arrives at the flap along their normals (a cubic Bezier,
    its only curved start). B is straight-sided throughout, so its slot-inlet block is the
    paper's "irregularly shaped block at the leading edge of the flap" (corners of about 14 and
    20 degrees at ``M`` and ``F_l``); its far-field vertices and ``P`` also start elsewhere.

    Raises
    ------
    InvalidGeometryError
        The data files are missing.
    TopologyError
        An unknown variant.

    Examples
    --------
    >>> t = williams("A", p=6).validate()
    >>> t.n_blocks, int((~t.vertex_fixed).sum())
    (12, 1)
    """
    if variant not in _WILLIAMS_STARTS:
        raise TopologyError(f"williams: variant must be 'A' or 'B', got {variant!r}")
    return _williams_layout(_WILLIAMS_STARTS[variant], p, half)


def _williams_layout(start: dict[str, Any], p: int, half: float) -> Topology:
    files = williams_files()
    for f in files:
        if not f.is_file():
            raise InvalidGeometryError(f"williams: data file {f} not found (set MBTOPO_WILLIAMS_DIR)")
    main, flap = read_airfoil(files[0], name="main"), read_airfoil(files[1], name="flap")
    ff = square_farfield(half, centre=(0.65, 0.0))
    x0, y0, x1, y1 = ff.bbox
    le_m = main.points[int(np.argmin(main.points[:, 0]))].copy()
    te_m = main.points[int(np.argmax(main.points[:, 0]))].copy()
    te_f = flap.points[int(np.argmax(flap.points[:, 0]))].copy()
    m, f_l, f_u = _nearest(main, _WILLIAMS_M), _nearest(flap, _WILLIAMS_FL), _nearest(flap, te_m)
    top, bot, (y_ef, y_ep) = start["top"], start["bot"], start["east"]
    names = ["SW", "S0", "S1", "S2", "S3", "SE", "Ef", "Ep", "NE", "N2", "N1", "N0", "NW", "W",
             "LEm", "TEm", "M", "Fl", "Fu", "TEf", "P"]
    xy = [[x0, y0], [bot[0], y0], [bot[1], y0], [bot[2], y0], [bot[3], y0], [x1, y0], [x1, y_ef], [x1, y_ep],
          [x1, y1], [top[2], y1], [top[1], y1], [top[0], y1], [x0, y1], [x0, float(le_m[1])],
          le_m, te_m, m, f_l, f_u, te_f, start["P"]]
    v = {n: i for i, n in enumerate(names)}
    corners = ["W LEm N0 NW", "LEm TEm N1 N0", "TEm P N2 N1", "P Ep NE N2", "Fu TEf P TEm", "TEf Ef Ep P",
               "M Fl Fu TEm", "SW S0 LEm W", "S0 S1 M LEm", "S1 S2 Fl M", "S2 S3 TEf Fl", "S3 SE Ef TEf"]
    blocks = [[v[n] for n in c.split()] for c in corners]
    shaped = None
    if start["bent"]:
        shaped = {(v["M"], v["Fl"]): _bridge(m, _into_fluid(main, m), f_l, _into_fluid(flap, f_l), _WILLIAMS_REACH)}
    return from_blocks(Domain(ff, [main, flap]), xy, blocks, p, interior_points=shaped)


def _arc_index(lp: Loop, i: int, j: int, frac: float) -> int:
    """Index of the point of ``lp`` at fraction ``frac`` of the arclength from point ``i`` forward to ``j``."""
    n = len(lp.points)
    idx = [(i + k) % n for k in range((j - i) % n + 1)]
    seg = np.hypot(*np.diff(lp.points[idx], axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    return idx[int(np.argmin(np.abs(s - frac * s[-1])))]


def _side_normal(lp: Loop, i: int, before: bool, k: int = 3) -> np.ndarray:
    """Unit normal into the domain of the ``k`` loop segments arriving at (``before``) or leaving point ``i``."""
    n = len(lp.points)
    a, b = ((i - k) % n, i) if before else (i, (i + k) % n)
    d = lp.points[b] - lp.points[a]
    d = d / np.hypot(*d)
    return np.array([-d[1], d[0]])


def _turns(lp: Loop) -> np.ndarray:
    """Turning angle (degrees, left positive) of the loop direction at each point of ``lp``."""
    pts = lp.points
    d1, d2 = pts - np.roll(pts, 1, axis=0), np.roll(pts, -1, axis=0) - pts
    return np.degrees(np.arctan2(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0], (d1 * d2).sum(axis=1)))


def _sharpest(lp: Loop, k: int) -> list[int]:
    """Indices of the ``k`` loop points with the largest turning angle (the corners), sharpest first."""
    return [int(i) for i in np.argsort(-np.abs(_turns(lp)))[:k]]


def _facing(lp: Loop, i: int, j: int, q: np.ndarray, d: np.ndarray) -> int:
    """Index of the point of ``lp`` between ``i`` and ``j`` (forward) seen from ``q`` most nearly along ``d``."""
    n = len(lp.points)
    idx = np.array([(i + k) % n for k in range((j - i) % n + 1)])
    r = lp.points[idx] - q
    return int(idx[np.argmax(r @ d / np.hypot(*r.T))])


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.hypot(*v)


def _bisect_cw(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Unit direction halfway clockwise from direction ``u`` to direction ``v``."""
    a, b = np.arctan2(u[1], u[0]), np.arctan2(v[1], v[0])
    sweep = (a - b) % (2.0 * np.pi)
    t = a - 0.5 * sweep
    return np.array([np.cos(t), np.sin(t)])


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


def high_lift_30p30n(p: int = 30, chords: float = 20.0, files: Sequence[str | os.PathLike[str]] | None = None) -> Topology:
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

    Raises
    ------
    TopologyError
        ``p`` below 2 or a geometry whose features do not give a valid layout.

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
    P = {}
    # --- features ---------------------------------------------------------------------------------
    i_ste = int(np.argmax(slat.points[:, 0]))
    i_sk = next(i for i in _sharpest(slat, 4) if abs(i - i_ste) > 2 and abs(i - i_ste) < len(slat.points) - 2)
    i_sle = int(np.argmin(slat.points[:, 0]))
    i_mte, i_mle = int(np.argmax(main.points[:, 0])), int(np.argmin(main.points[:, 0]))
    cove = [i for i in _sharpest(main, 6) if min(abs(i - i_mte), len(main.points) - abs(i - i_mte)) > 2][:2]
    i_chi, i_clo = sorted(cove, key=lambda i: -main.points[i, 1])
    i_fle = int(np.argmin(flap.points[:, 0]))
    i_ftu, i_ftl = sorted(_sharpest(flap, 2), key=lambda i: -flap.points[i, 1])
    cm = float(main.points[i_mte, 0] - main.points[i_mle, 0])
    i_mg = int(np.argmin(np.hypot(*(main.points - slat.points[i_ste]).T)))
    # the flap-gap vertex: on the flap nose, most of the way from the leading edge to the point
    # nearest the main trailing edge (there the gap line would run along the wall normal and leave
    # the cove curve a sliver of the nose)
    i_near = int(np.argmin(np.hypot(*(flap.points - main.points[i_mte]).T)))
    i_fg = _arc_index(flap, i_fle, i_near, _HL_FLAP_GAP)
    wall = {  # name: (loop, index)
        "s_te": (slat, i_ste), "s_k": (slat, i_sk), "s_le": (slat, i_sle),
        "s_c": (slat, _facing(slat, i_ste, i_sk, main.points[i_mle], _into_fluid(main, main.points[i_mle]))), "s_b": (slat, _arc_index(slat, i_sk, i_sle, 0.5)),
        "s_u": (slat, _arc_index(slat, i_sle, i_ste, 0.5)),
        "m_te": (main, i_mte), "m_le": (main, i_mle), "c_hi": (main, i_chi), "c_lo": (main, i_clo),
        "m_g": (main, i_mg), "m_k": (main, _arc_index(main, i_clo, i_mle, 0.95)),
        "m_l2": (main, _arc_index(main, i_clo, i_mle, 0.6)), "m_l3": (main, _arc_index(main, i_clo, i_mle, 0.3)),
        "f_g": (flap, i_fg), "f_tu": (flap, i_ftu), "f_tl": (flap, i_ftl),
        "f_u1": (flap, _arc_index(flap, i_fg, i_ftu, 0.3)),
        "f_l1": (flap, _arc_index(flap, i_ftl, i_fle, 0.7)), "f_l2": (flap, _arc_index(flap, i_ftl, i_fle, 0.45)),
    }
    for k, f in enumerate(_HL_UPPER):
        wall[f"m_u{k + 1}"] = (main, _arc_index(main, i_mg, i_mte, f))
    for n, (lp, i) in wall.items():
        P[n] = lp.points[i].copy()

    def normal(n: str, before: bool | None = None) -> np.ndarray:
        lp, i = wall[n]
        if before is None:
            return _unit(_side_normal(lp, i, True) + _side_normal(lp, i, False))
        return _side_normal(lp, i, before)

    y_hi = max(float(lp.points[:, 1].max()) for lp in dom.elements) + _HL_RING * cm
    y_lo = min(float(lp.points[:, 1].min()) for lp in dom.elements) - _HL_RING * cm

    def line(base: str, d: np.ndarray, names: list[str], dist: tuple[float, ...], up: float = 0.0,
             first_y: float | None = None) -> None:
        # the first level along d (down or up to y = first_y if given); further levels turn halfway
        # towards +y (up = 1) or -y (up = -1), and the last of those ends on the middle ring y_hi / y_lo
        far = _unit(d + np.array([0.0, up])) if up else d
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
    line("s_b", _unit(normal("s_b") + _unit(np.array([-1.0, -1.0]))), ["cb", "db"], _HL_LOW)
    line("s_k", normal("s_k", before=False), ["c1", "d1"], _HL_LOW, up=-1.0)
    line("m_k", _unit(normal("m_k") + np.array([0.0, -1.0])), ["c2", "d2"], _HL_LOW, up=-1.0, first_y=P["c1"][1])
    line("m_l2", normal("m_l2"), ["c3", "d3"], _HL_LOW, up=-1.0)
    line("m_l3", normal("m_l3"), ["cm", "dm"], _HL_LOW, up=-1.0)
    lp, i = wall["c_lo"]
    d4 = _bisect_cw(_unit(P["f_g"] - P["c_lo"]), _unit(lp.points[(i + 1) % len(lp.points)] - P["c_lo"]))
    line("c_lo", d4, ["c4", "d4"], (_HL_COVE, _HL_LOW[1]), up=-1.0)
    line("f_l1", normal("f_l1"), ["g5"], _HL_LOW[1:], up=-1.0)
    line("f_l2", normal("f_l2"), ["g6"], _HL_LOW[1:], up=-1.0)
    n8l = normal("f_tl", before=False)
    line("f_tl", n8l, ["g8"], _HL_LOW[1:], up=-1.0)
    # near wake: a station behind the flap trailing edge along the flap chord, its vertices as far
    # from it as those of the trailing-edge lines, along those lines turned halfway to the vertical
    # (so that its blocks turn from the flap's incidence towards the east side)
    chord = _unit(0.5 * (P["f_tu"] + P["f_tl"]) - flap.points[i_fle])
    for te, d, names in (("f_tu", n8, ("v8", "w8", "a8", "b8")), ("f_tl", n8l, ("g8",))):
        z0 = P[te] + _HL_WAKE * cm * chord
        P["z" + te[-1]] = z0
        turn = _unit(d + np.array([0.0, np.sign(d[1])]))
        for a in names:
            P["z" + a[0]] = z0 + np.hypot(*(P[a] - P[te])) * turn
    # --- far field: rays spread about the centre onto the box ---------------------------------------
    x0, y0, x1, y1 = dom.outer.bbox
    xc, yc = 0.5 * (P["s_le"] + P["f_tu"])
    fan = _HL_FAN

    def on(side: str, src: str, name: str) -> None:
        x, y = P[src]
        P[name] = {"N": (xc + fan * (x - xc), y1), "S": (xc + fan * (x - xc), y0),
                   "E": (x1, yc + fan * (y - yc)), "W": (x0, yc + fan * (y - yc))}[side]

    on("W", "b0", "W")
    for k in (2, 3, 4, 5, 6, "t", 7, 8):
        on("N", f"b{k}", f"N{k}")
    on("N", "zb", "Nz")
    for z in ("zb", "za", "zw", "zv", "zu", "zl", "zg"):
        on("E", z, "E" + z[1])
    for src, name in (("d1", "S1"), ("d2", "S2"), ("d3", "S3"), ("dm", "Sm"), ("d4", "S4"), ("g5", "S5"), ("g6", "S6"),
                      ("g8", "S8"), ("zg", "Sz")):
        on("S", src, name)
    P["NW"], P["SW"], P["NE"], P["SE"] = (x0, y1), (x0, y0), (x1, y1), (x1, y0)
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

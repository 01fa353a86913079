"""Hand-made initial topologies of the gallery cases that :mod:`mbtopo.topology.examples` lacks.

Every topology is built from its parameters (geometry, then vertex positions, then blocks given
by four counter-clockwise corners) with :func:`mbtopo.topology.from_blocks`; nothing is
tabulated from a result. Interior curves start straight (a *coarse straight-sided* start).
The 30P-30N start lives in :mod:`mbtopo.gallery.highlift` and is re-exported here.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidGeometryError, TopologyError
from ..geometry import Domain, read_airfoil
from ..geometry.loop import Loop
from ..topology import Topology, from_blocks
from ..topology.examples import square_farfield
from .highlift import high_lift_30p30n, high_lift_files
from .loopfeatures import bridge, into_fluid, nearest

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
    m, f_l, f_u = nearest(main, _WILLIAMS_M), nearest(flap, _WILLIAMS_FL), nearest(flap, te_m)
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
        shaped = {(v["M"], v["Fl"]): bridge(m, into_fluid(main, m), f_l, into_fluid(flap, f_l), _WILLIAMS_REACH)}
    return from_blocks(Domain(ff, [main, flap]), xy, blocks, p, interior_points=shaped)

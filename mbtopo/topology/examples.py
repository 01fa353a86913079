"""Hand-made topologies used as test cases and in the paper's gallery (ALGORITHMS.md §5.6, §13).

Each function builds the geometry and the topology from its parameters; nothing is tabulated.
"""

from __future__ import annotations

import numpy as np

from ..errors import TopologyError
from ..geometry.domain import Domain
from ..geometry.loop import Loop
from ..geometry.naca import naca
from .build import from_blocks
from .model import Topology

__all__ = ["two_block_shape", "o8_naca0012", "c3_naca0012", "block_grid", "square_farfield", "loop_point_at_x"]


def square_farfield(half: float, centre: tuple[float, float] = (0.5, 0.0), name: str = "farfield") -> Loop:
    """A square outer loop of half-width ``half`` about ``centre``.

    Examples
    --------
    >>> square_farfield(5.0).bbox
    (-4.5, -5.0, 5.5, 5.0)
    """
    if not half > 0:
        raise TopologyError(f"far-field half-width must be positive, got {half!r}")
    cx, cy = centre
    return Loop(name, [[cx - half, cy - half], [cx + half, cy - half], [cx + half, cy + half],
                       [cx - half, cy + half]], kind="outer")


def loop_point_at_x(loop: Loop, x: float, upper: bool) -> np.ndarray:
    """The point of ``loop`` (an aerofoil) at abscissa ``x`` on the upper or lower surface.

    Interpolated on the loop's own segments, so the point lies exactly on the polyline.

    Examples
    --------
    >>> from mbtopo.geometry import naca
    >>> q = loop_point_at_x(naca("0012", n=40), 0.3, upper=True)
    >>> float(q[0]), bool(q[1] > 0.05)
    (0.3, True)
    """
    a = loop.points
    b = np.roll(a, -1, axis=0)
    hits = []
    for k in np.flatnonzero((a[:, 0] - x) * (b[:, 0] - x) <= 0):
        if a[k, 0] == b[k, 0]:
            continue
        t = (x - a[k, 0]) / (b[k, 0] - a[k, 0])
        hits.append(a[k] + t * (b[k] - a[k]))
    if not hits:
        raise TopologyError(f"loop {loop.name!r} does not reach x = {x}")
    ys = [h[1] for h in hits]
    q = hits[int(np.argmax(ys) if upper else np.argmin(ys))]
    return np.array([x, q[1]])


def two_block_shape(p: int = 10, amp: float = 0.4, n_wall: int = 65) -> Topology:
    """Two blocks side by side, the right wall bulging: the §5.6 shape-following case.

    Domain ``[0, 2] x [0, 1]`` with right wall ``x = 2 + amp sin(pi y)``; all four walls are
    one outer loop. Vertices ``0..5`` = (0,0), (1,0), (2,0), (2,1), (1,1), (0,1); blocks
    ``[0,1,4,5]`` and ``[1,2,3,4]``; the shared curve starts straight at ``x = 1``.

    Parameters
    ----------
    p : int
        Points per curve.
    amp : float
        Bulge of the right wall (0 gives a rectangle).
    n_wall : int
        Points of the right wall's polyline.

    Examples
    --------
    >>> t = two_block_shape(p=10, amp=0.0)
    >>> t.validate().domain.area
    2.0
    """
    y = np.linspace(0.0, 1.0, n_wall)
    wall = np.column_stack([2.0 + amp * np.sin(np.pi * y), y])
    wall[0], wall[-1] = (2.0, 0.0), (2.0, 1.0)
    outer = Loop("walls", np.vstack([[[0.0, 0.0]], wall, [[0.0, 1.0]]]), kind="outer")
    xy = [[0, 0], [1, 0], [2, 0], [2, 1], [1, 1], [0, 1]]
    return from_blocks(Domain(outer), xy, [[0, 1, 4, 5], [1, 2, 3, 4]], p)


def o8_naca0012(p: int = 20, half: float = 5.0, n: int = 60) -> Topology:
    """Eight blocks in two rings of four round a closed-trailing-edge NACA 0012 (§13 "O8").

    The aerofoil (chord 1, leading edge at the origin) is split at the trailing edge, the
    upper and lower surface at ``x = 0.3`` and the leading edge (vertices 0-3,
    counter-clockwise). Radial spokes join them to a middle ring (vertices 4-7) and on to the
    midpoints of the far-field square's sides (vertices 8-11; the square has half-width
    ``half`` about mid-chord (0.5, 0)). The middle ring is a circle about mid-chord at radius
    ``sqrt(0.5 * half)``, the geometric mean of the half-chord and the far-field half-width,
    so the inner and outer rings grow by similar ratios; its vertices are at 0, 90, 180 and 270
    degrees and its four curves start as circular arcs. Blocks 0-3 are the inner ring
    ``[A(k+1), A(k), M(k), M(k+1)]``, blocks 4-7 the outer ring ``[M(k+1), M(k), F(k), F(k+1)]``.

    Examples
    --------
    >>> t = o8_naca0012(p=10, n=30).validate()
    >>> t.n_blocks, t.n_curves, t.n_vertices
    (8, 20, 12)
    """
    af = naca("0012", n=n)
    ff = square_farfield(half)
    c = np.array([0.5, 0.0])
    aero = [af.points[np.argmax(af.points[:, 0])], loop_point_at_x(af, 0.3, True),
            af.points[np.argmin(af.points[:, 0])], loop_point_at_x(af, 0.3, False)]
    r = float(np.sqrt(0.5 * half))
    ang = np.radians([0.0, 90.0, 180.0, 270.0])
    ring = c + r * np.column_stack([np.cos(ang), np.sin(ang)])
    far = c + half * np.column_stack([np.cos(ang), np.sin(ang)])
    xy = np.vstack([aero, ring, far])
    blocks = [[(k + 1) % 4, k, 4 + k, 4 + (k + 1) % 4] for k in range(4)]
    blocks += [[4 + (k + 1) % 4, 4 + k, 8 + k, 8 + (k + 1) % 4] for k in range(4)]
    arcs = {}
    for k in range(4):
        t = np.linspace(ang[k], ang[k] + np.pi / 2, 33)
        arcs[(4 + k, 4 + (k + 1) % 4)] = c + r * np.column_stack([np.cos(t), np.sin(t)])
    return from_blocks(Domain(ff, [af]), xy, blocks, p, interior_points=arcs)


def c3_naca0012(p: int = 40, half: float = 5.0, lean_deg: float = 0.0, n: int = 80) -> Topology:
    """The paper's 3-block C-type topology round a closed-trailing-edge NACA 0012 (Figs. 13-14).

    Vertices: 0 trailing edge (1, 0); 1 and 2 where the upper and lower trailing-edge lines
    meet the top and bottom of the far-field square (half-width ``half`` about (0.5, 0)),
    leaning ``lean_deg`` aft; 3, 4, 5 the top-right corner, the right side at ``y = 0`` (end
    of the wake cut) and the bottom-right corner. Block 0 is the C-block ``[0, 0, 1, 2]``: its
    two trailing-edge corners are one vertex and its side 0 is the whole aerofoil loop. Blocks
    1 ``[0, 4, 3, 1]`` and 2 ``[0, 2, 5, 4]`` are the upper and lower wake blocks.

    Examples
    --------
    >>> t = c3_naca0012(p=10, n=30, lean_deg=17.0).validate()
    >>> t.blocks.tolist()[0], t.curve_ends(t.block_sides(0)[0][0])
    ([0, 0, 1, 2], (0, 0))
    """
    af = naca("0012", n=n)
    ff = square_farfield(half)
    x_te = 1.0 + half * float(np.tan(np.radians(lean_deg)))
    x0, _, x1, _ = ff.bbox
    if not (abs(lean_deg) < 90.0 and x0 < x_te < x1):
        raise TopologyError(f"c3_naca0012: lean_deg = {lean_deg!r} puts the trailing-edge lines outside the far "
                            f"field (they meet its top at x = {x_te:.6g}, outside ({x0:.6g}, {x1:.6g}))")
    xy = [[1.0, 0.0], [x_te, half], [x_te, -half], [x1, half], [x1, 0.0], [x1, -half]]
    blocks = [[0, 0, 1, 2], [0, 4, 3, 1], [0, 2, 5, 4]]
    return from_blocks(Domain(ff, [af]), xy, blocks, p)


def block_grid(nx: int, ny: int, p: int = 10, jitter: float = 0.0, seed: int = 0) -> Topology:
    """An ``nx`` by ``ny`` lattice of unit blocks filling the rectangle ``[0, nx] x [0, ny]``.

    Interior lattice vertices are moved by up to ``jitter`` (uniform, per coordinate, seeded);
    interior curves start straight. Used to time validation on many blocks.

    Examples
    --------
    >>> t = block_grid(3, 2, p=4)
    >>> t.n_blocks, t.n_curves, t.n_vertices, len(t.validate().domain.outer)
    (6, 17, 12, 4)
    """
    if nx < 1 or ny < 1:
        raise TopologyError(f"block_grid needs nx, ny >= 1, got {nx}, {ny}")
    outer = Loop("box", [[0, 0], [nx, 0], [nx, ny], [0, ny]], kind="outer")
    gx, gy = np.meshgrid(np.arange(nx + 1, dtype=float), np.arange(ny + 1, dtype=float), indexing="ij")
    xy = np.column_stack([gx.ravel(), gy.ravel()])
    inner = ((gx > 0) & (gx < nx) & (gy > 0) & (gy < ny)).ravel()
    rng = np.random.default_rng(seed)
    xy[inner] += rng.uniform(-jitter, jitter, size=(int(inner.sum()), 2))

    def vid(i: int, j: int) -> int:
        return i * (ny + 1) + j

    blocks = [[vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)] for i in range(nx) for j in range(ny)]
    return from_blocks(Domain(outer), xy, blocks, p)

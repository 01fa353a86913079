"""Figures of domains and block topologies (matplotlib, Agg backend, no pyplot state).

Every function draws on the axes it is given, or on a new :class:`matplotlib.figure.Figure`
that is not registered with pyplot, and returns the figure. :func:`save` writes PNG or SVG
atomically.
"""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from ._atomic import atomic_write_bytes
from .errors import ExportError
from .geometry.domain import Domain
from .topology.model import Topology
from .topology.report import corner_angles, oriented_sides

__all__ = ["domain", "topology", "overlay", "save", "elements_window"]

_EXTERIOR = "#1a1a1a"
_INTERIOR = "#1f5fbf"
_FREE = "#d62728"
_SHADES = ["#fde0c5", "#c9e4f6", "#d5efcf", "#f1d3ec", "#fff2b3", "#dcd6f7", "#cdeee9", "#f7d6d0"]


def _axes(ax: Axes | None, size: tuple[float, float] = (7.0, 6.0)) -> Axes:
    if ax is not None:
        return ax
    fig = Figure(figsize=size, dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ax.set_aspect("equal")
    return ax


def _closed(pts: np.ndarray) -> np.ndarray:
    return np.vstack([pts, pts[:1]])


def domain(dom: Domain, ax: Axes | None = None) -> Figure:
    """Draw a domain: the outer loop as a line, the elements filled.

    Examples
    --------
    >>> from mbtopo.geometry import Domain, Loop, naca
    >>> box = Loop("ff", [[-1, -1], [2, -1], [2, 1], [-1, 1]], kind="outer")
    >>> fig = domain(Domain(box, [naca("0012", n=30)]))
    >>> len(fig.axes)
    1
    """
    ax = _axes(ax)
    o = _closed(dom.outer.points)
    ax.plot(o[:, 0], o[:, 1], color=_EXTERIOR, lw=1.0)
    for e in dom.elements:
        ax.add_patch(Polygon(e.points, closed=True, facecolor="#9a9a9a", edgecolor=_EXTERIOR, lw=0.8, zorder=3))
    x0, y0, x1, y1 = dom.bbox
    pad = 0.02 * max(x1 - x0, y1 - y0)
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal")
    return ax.figure  # type: ignore[return-value]


def _draw_topology(topo: Topology, ax: Axes, shade: bool, style: str = "-", alpha: float = 1.0,
                   monochrome: str | None = None) -> None:
    # one collection per kind of artist: a 700-block topology drew 4 400 Line2D (1.4 s a figure)
    if shade:
        P = oriented_sides(topo)
        polys = [P[b, :, :-1].reshape(-1, 2) for b in range(topo.n_blocks)]
        shades = [_SHADES[b % len(_SHADES)] for b in range(topo.n_blocks)]
        ax.add_collection(PolyCollection(polys, facecolors=shades, edgecolors="none", alpha=0.9 * alpha, zorder=1))
    ext = np.array([topo.curve_kind(c) == "exterior" for c in range(topo.n_curves)], dtype=bool)
    for mask, color, lw in ((ext, _EXTERIOR, 1.6), (~ext, _INTERIOR, 1.2)):
        if mask.any():
            curves = [topo.points_of(int(c)) for c in np.flatnonzero(mask)]
            ax.add_collection(LineCollection(curves, colors=monochrome or color, linewidths=lw, linestyles=style,
                                             alpha=alpha, zorder=4))
    fixed = topo.vertex_fixed
    xy = topo.vertices
    ax.plot(xy[fixed, 0], xy[fixed, 1], "s", color=monochrome or _EXTERIOR, ms=4, alpha=alpha, zorder=5)
    ax.plot(xy[~fixed, 0], xy[~fixed, 1], "o", color=monochrome or _FREE, ms=4, alpha=alpha, zorder=5)


def elements_window(dom: Domain, margin: float = 0.15) -> tuple[float, float, float, float]:
    """The elements' bounding box, widened by ``margin`` of its larger side each way: the view
    a far-field domain's figures need besides the whole of it.

    Examples
    --------
    >>> from mbtopo.geometry import Domain, naca
    >>> [round(v, 2) for v in elements_window(Domain.with_farfield([naca("0012", n=30)], "box:20"))]
    [-0.15, -0.21, 1.15, 0.21]
    """
    pts = np.vstack([e.points for e in dom.elements]) if dom.elements else dom.outer.points
    (x0, y0), (x1, y1) = pts.min(axis=0), pts.max(axis=0)
    pad = margin * max(x1 - x0, y1 - y0)
    return float(x0 - pad), float(y0 - pad), float(x1 + pad), float(y1 + pad)


def _window_size(window: tuple[float, float, float, float] | None) -> tuple[float, float]:
    """A figure size for a window: 10 inches wide, as tall as its aspect asks (3 to 10 inches)."""
    if window is None:
        return (7.0, 6.0)
    x0, y0, x1, y1 = window
    aspect = (y1 - y0) / (x1 - x0) if x1 > x0 else 1.0
    return (10.0, float(min(10.0, max(3.0, 10.0 * aspect + 0.6))))


def _window(ax: Axes, window: tuple[float, float, float, float] | None) -> None:
    if window is not None:
        x0, y0, x1, y1 = window
        if not (x1 > x0 and y1 > y0):
            raise ExportError(f"figure window must be (x0, y0, x1, y1) with x1 > x0 and y1 > y0, got {window!r}")
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)


def topology(topo: Topology, ax: Axes | None = None, show_angles: bool = False, shade: bool = True,
             labels: bool = False, window: tuple[float, float, float, float] | None = None) -> Figure:
    """Draw a block topology.

    Parameters
    ----------
    topo : Topology
    ax : matplotlib Axes, optional
        Draw here instead of on a new figure.
    show_angles : bool
        Label every block corner with its interior angle (degrees).
    shade : bool
        Fill each block with a light colour.
    labels : bool
        Write block ids (bold, at the block centre), vertex ids and curve ids.
    window : (x0, y0, x1, y1), optional
        Show only this part of the domain (e.g. :func:`elements_window`); default the whole.

    Returns
    -------
    matplotlib.figure.Figure
        Exterior curves are black, interior curves blue, fixed vertices black squares and
        free vertices red dots.

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> fig = topology(two_block_shape(), show_angles=True, labels=True)
    >>> len(fig.axes[0].texts) > 8
    True
    """
    ax = _axes(ax, _window_size(window))
    domain(topo.domain, ax)
    _draw_topology(topo, ax, shade)
    _window(ax, window)
    P = oriented_sides(topo)
    if show_angles:
        ang = corner_angles(topo)
        for b in range(topo.n_blocks):
            size = 0.12 * np.sqrt(abs(_polygon_area(P[b, :, :-1].reshape(-1, 2))))
            for k in range(4):
                corner = P[b, k, 0]
                out = P[b, k, 1] - corner
                theta = np.arctan2(out[1], out[0]) + np.radians(ang[b, k]) / 2.0
                step = min(size, 0.4 * float(np.hypot(*out)) + 0.05 * size)
                pos = corner + step * np.array([np.cos(theta), np.sin(theta)])
                ax.text(pos[0], pos[1], f"{ang[b, k]:.0f}\u00b0", fontsize=6, ha="center", va="center", zorder=6, clip_on=True)
    if labels:
        for b in range(topo.n_blocks):
            poly = P[b, :, :-1].reshape(-1, 2)
            cx, cy = poly.mean(axis=0)
            ax.text(cx, cy, str(b), fontsize=9, weight="bold", ha="center", va="center", zorder=6, clip_on=True)
        for c in range(topo.n_curves):
            q = topo.points_of(c)[topo.p // 2]
            ax.text(q[0], q[1], f"c{c}", fontsize=6, color=_INTERIOR, zorder=6, clip_on=True)
        for v, (x, y) in enumerate(topo.vertices):
            ax.text(x, y, f"v{v}", fontsize=6, color=_FREE, ha="right", va="bottom", zorder=6, clip_on=True)
    return ax.figure  # type: ignore[return-value]


def _polygon_area(pts: np.ndarray) -> float:
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def overlay(before: Topology, after: Topology, ax: Axes | None = None,
            window: tuple[float, float, float, float] | None = None) -> Figure:
    """Draw two topologies on one axes: ``before`` dashed grey, ``after`` in colour
    (``window`` as in :func:`topology`).

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> t = two_block_shape(p=5)
    >>> ax = overlay(t, t, window=(0.0, -0.5, 1.0, 0.5)).axes[0]
    >>> sum(len(c.get_segments()) for c in ax.collections if hasattr(c, "get_segments")) == 2 * t.n_curves
    True
    >>> tuple(map(float, ax.get_xlim()))
    (0.0, 1.0)
    """
    ax = _axes(ax, _window_size(window))
    domain(after.domain, ax)
    _draw_topology(before, ax, shade=False, style="--", alpha=0.8, monochrome="#8c8c8c")
    _draw_topology(after, ax, shade=True)
    _window(ax, window)
    return ax.figure  # type: ignore[return-value]


def save(fig: Figure, path: str | os.PathLike[str]) -> Path:
    """Write a figure as PNG or SVG (chosen by the suffix), atomically, then close it.

    Raises
    ------
    ExportError
        Another suffix, or the folder cannot be written.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from mbtopo.topology.examples import two_block_shape
    >>> with tempfile.TemporaryDirectory() as d:
    ...     out = save(topology(two_block_shape()), pathlib.Path(d) / "t.svg")
    ...     out.stat().st_size > 1000
    True
    """
    target = Path(path)
    fmt = target.suffix.lower().lstrip(".")
    if fmt not in ("png", "svg"):
        raise ExportError(f"{target}: figure format must be .png or .svg, not {target.suffix or 'no suffix'!r}")
    buf = io.BytesIO()
    meta = {"Date": None} if fmt == "svg" else {}
    fig.savefig(buf, format=fmt, bbox_inches="tight", metadata=meta)
    atomic_write_bytes(target, buf.getvalue())
    if getattr(fig.canvas, "manager", None) is not None:  # a pyplot figure: release it
        import matplotlib.pyplot as plt

        plt.close(fig)
    return target

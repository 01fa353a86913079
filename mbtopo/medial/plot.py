"""Figures of a medial axis: the domain, the axis coloured by radius, branch points and spokes."""

from __future__ import annotations

import io
import os
from typing import Any

import numpy as np

from .._atomic import atomic_write_bytes
from ..errors import ExportError
from ..geometry import Domain
from .graph import MedialGraph

__all__ = ["plot", "save_plot"]


def plot(graph: MedialGraph, domain: Domain, ax: Any = None, *, spokes: bool = True, normals: bool = False,
         pruned: bool = False, cmap: str = "viridis") -> Any:
    """Draw the domain with its medial axis coloured by the radius of the maximal disc.

    Parameters
    ----------
    graph : MedialGraph
        From :func:`mbtopo.medial.medial_axis`.
    domain : Domain
        The domain it was computed for.
    ax : matplotlib Axes, optional
        Axes to draw into; default a new figure (Agg, no display needed).
    spokes : bool
        Draw the spokes from every branch point to its touching points.
    normals : bool
        Draw the normals at reflex boundary vertices.
    pruned : bool
        Also draw the pruned chains, dashed grey.
    cmap : str
        Colour map of the radius.

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> from mbtopo.geometry import Domain, Loop
    >>> from mbtopo.medial import medial_axis
    >>> dom = Domain(Loop("box", [[0, 0], [2, 0], [2, 1], [0, 1]], kind="outer"))
    >>> ax = plot(medial_axis(dom), dom)
    >>> len(ax.collections) >= 2
    True
    """
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure

    if ax is None:
        ax = Figure(figsize=(8, 6)).add_subplot()
    for lp in domain.loops:
        p = np.vstack([lp.points, lp.points[:1]])
        ax.plot(p[:, 0], p[:, 1], "-", color="black", lw=0.8)
    segs, rad = [], []
    for c in range(graph.n_chains):
        x, r = graph.chain(c)
        segs.append(np.stack([x[:-1], x[1:]], axis=1))
        rad.append(0.5 * (r[:-1] + r[1:]))
    if segs:
        lc = LineCollection(np.concatenate(segs), array=np.concatenate(rad), cmap=cmap, linewidths=1.5)
        ax.add_collection(lc)
        ax.figure.colorbar(lc, ax=ax, label="radius (distance to the boundary)")
    if pruned and len(graph.pruned):
        p = graph.pruned
        ps = [p.sample_xy[p.sample_offsets[i]:p.sample_offsets[i + 1]] for i in range(len(p))]
        ax.add_collection(LineCollection(ps, colors="0.6", linestyles="dashed", linewidths=0.7))
    if normals and len(graph.normal_xy):
        ax.add_collection(LineCollection(graph.normal_xy, colors="tab:orange", linewidths=0.6))
    bp = graph.branch_points
    if spokes and len(bp):
        sp = []
        for i in bp:
            t, _ = graph.touching(int(i))
            sp += [[graph.node_xy[i], q] for q in t]
        ax.add_collection(LineCollection(np.array(sp), colors="tab:red", linewidths=0.5, alpha=0.7))
    ax.plot(graph.node_xy[bp, 0], graph.node_xy[bp, 1], "o", color="tab:red", ms=3, label="branch points")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_title(f"medial axis: {graph.n_chains} chains, {len(bp)} branch points, {len(graph.pruned)} pruned")
    return ax


def save_plot(graph: MedialGraph, domain: Domain, path: str | os.PathLike[str], *, dpi: int = 150,
              overwrite: bool = True, **kwargs: Any) -> None:
    """Draw with :func:`plot` and write a PNG (or SVG/PDF by suffix) atomically.

    Raises
    ------
    ExportError
        The file exists and ``overwrite`` is false, or it cannot be written.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from mbtopo.geometry import Domain, Loop
    >>> from mbtopo.medial import medial_axis
    >>> dom = Domain(Loop("box", [[0, 0], [2, 0], [2, 1], [0, 1]], kind="outer"))
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "ma.png"
    >>> save_plot(medial_axis(dom), dom, out)
    >>> out.read_bytes()[:4] == b"\\x89PNG"
    True
    """
    fmt = os.path.splitext(os.fspath(path))[1].lstrip(".").lower() or "png"
    if fmt not in ("png", "svg", "pdf"):
        raise ExportError(f"{path}: cannot save a plot as {fmt!r}; use .png, .svg or .pdf")
    ax = plot(graph, domain, **kwargs)
    buf = io.BytesIO()
    ax.figure.savefig(buf, format=fmt, dpi=dpi, bbox_inches="tight")
    atomic_write_bytes(path, buf.getvalue(), overwrite=overwrite)

"""Figures of a MultiBlockGrid: the grid itself and histograms of its quality metrics."""

from __future__ import annotations

import io
import os
from typing import TYPE_CHECKING

import numpy as np

from .._atomic import atomic_write_bytes
from .multiblock import MultiBlockGrid
from .quality import cell_metrics, face_metrics

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_grid", "plot_quality", "save_figure"]


def plot_grid(grid: MultiBlockGrid, *, view: tuple[float, float, float, float] | None = None,
              every: int = 1) -> Figure:
    """Draw the grid lines, one colour per block.

    Parameters
    ----------
    grid : MultiBlockGrid
    view : (x0, y0, x1, y1), optional
        Axes limits.
    every : int
        Draw every ``every``-th grid line (block edges always).

    Examples
    --------
    >>> from mbtopo.grid import generate
    >>> from mbtopo.topology.examples import two_block_shape
    >>> fig = plot_grid(generate(two_block_shape(p=5), None, max_cells=100))
    >>> len(fig.axes)
    1
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 6))
    ax = fig.add_subplot(1, 1, 1)
    for k, b in enumerate(grid.blocks):
        col = f"C{k % 10}"
        ni, nj = b.shape[:2]
        for i in sorted(set(range(0, ni, every)) | {ni - 1}):
            ax.plot(b[i, :, 0], b[i, :, 1], color=col, lw=0.4)
        for j in sorted(set(range(0, nj, every)) | {nj - 1}):
            ax.plot(b[:, j, 0], b[:, j, 1], color=col, lw=0.4)
    ax.set_aspect("equal")
    if view is not None:
        ax.set_xlim(view[0], view[2])
        ax.set_ylim(view[1], view[3])
    ax.set_title(f"{grid.n_blocks} blocks, {grid.n_cells} cells")
    return fig


def plot_quality(grid: MultiBlockGrid) -> Figure:
    """Histograms of scaled Jacobian, OpenFOAM non-orthogonality, skewness and expansion ratio.

    Examples
    --------
    >>> from mbtopo.grid import generate
    >>> from mbtopo.topology.examples import two_block_shape
    >>> len(plot_quality(generate(two_block_shape(p=5), None, max_cells=100)).axes)
    4
    """
    from matplotlib.figure import Figure

    cm = [cell_metrics(b) for b in grid.blocks]
    fm = face_metrics(grid)
    data = {
        "scaled Jacobian (cell min)": np.concatenate([m["scaled_jacobian"].ravel() for m in cm]),
        "non-orthogonality (deg)": fm["non_orthogonality"],
        "skewness (OpenFOAM)": fm["skewness"],
        "expansion ratio": np.concatenate([np.concatenate([m["expansion_i"].ravel(), m["expansion_j"].ravel()])
                                           for m in cm]),
    }
    fig = Figure(figsize=(9, 6))
    for k, (name, v) in enumerate(data.items()):
        ax = fig.add_subplot(2, 2, k + 1)
        v = v[np.isfinite(v)]
        ax.hist(v, bins=50, log=True)
        ax.set_title(name, fontsize=9)
    fig.tight_layout()
    return fig


def save_figure(fig: Figure, path: str | os.PathLike[str], dpi: int = 150) -> None:
    """Save a figure atomically (format from the suffix: .png, .svg, .pdf).

    Raises
    ------
    ExportError
        The folder does not exist or cannot be written.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from matplotlib.figure import Figure
    >>> with tempfile.TemporaryDirectory() as d:
    ...     save_figure(Figure(), pathlib.Path(d) / "f.png")
    ...     (pathlib.Path(d) / "f.png").stat().st_size > 0
    True
    """
    fmt = os.fspath(path).rsplit(".", 1)[-1].lower()
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi)
    atomic_write_bytes(path, buf.getvalue())

"""docs/figures/untangle_williams_a.png: the Williams A flap nose at 20 000 cells, 1e-5 wall spacing.

Left: both smoothing runs of ``smooth_grid`` without the local untangler (folded cells filled
red); right: ``mbtopo.grid.generate`` (smoothing, then the local untangler). The same topology,
counts and TFI grid. Run with ``python benchmarks/untangle_figure.py`` (never by the tests).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mbtopo import plot  # noqa: E402
from mbtopo.gallery import shapes  # noqa: E402
from mbtopo.grid import algebraic_grid, assign_intervals, generate  # noqa: E402
from mbtopo.grid import smooth as smooth_mod  # noqa: E402
from mbtopo.grid.quality import corner_jacobians  # noqa: E402
from mbtopo.grid.walllayer import enforce_wall_spacing  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
VIEW = (0.9905, 0.9945, -0.0172, -0.0150)


def _draw(ax, g, title: str) -> None:
    for x in g.blocks:
        ax.plot(x[..., 0], x[..., 1], "k-", lw=0.3)
        ax.plot(x[..., 0].T, x[..., 1].T, "k-", lw=0.3)
        bad = corner_jacobians(x)[0].min(-1) <= 0
        for i, j in zip(*np.nonzero(bad)):
            q = np.array([x[i, j], x[i + 1, j], x[i + 1, j + 1], x[i, j + 1]])
            ax.fill(q[:, 0], q[:, 1], color="red", alpha=0.6)
    n_bad = sum(int((corner_jacobians(x)[0].min(-1) <= 0).sum()) for x in g.blocks)
    ax.set_title(f"{title}: {n_bad} folded cells")
    ax.set_xlim(VIEW[0], VIEW[1])
    ax.set_ylim(VIEW[2], VIEW[3])
    ax.set_aspect("equal")


def main() -> None:
    topo = shapes.williams("A")
    counts = assign_intervals(topo, max_cells=20_000, wall_spacing=1e-5)
    tfi = enforce_wall_spacing(algebraic_grid(topo, counts, 1e-5), 1e-5)
    keep = smooth_mod._untangled
    smooth_mod._untangled = lambda grid, out, rep, *a: (out, rep)  # the untangler switched off
    try:
        before, _ = smooth_mod.smooth_grid(tfi)
    finally:
        smooth_mod._untangled = keep
    after = generate(topo, wall_spacing=1e-5, max_cells=20_000)
    fig, axs = plt.subplots(1, 2, figsize=(13, 6))
    _draw(axs[0], before, "smoothing only")
    _draw(axs[1], after, "with the local untangler")
    fig.suptitle("Williams A at the flap nose, 20 000 cells, wall spacing 1e-5")
    out = plot.save(fig, ROOT / "docs" / "figures" / "untangle_williams_a.png")
    print(out)


if __name__ == "__main__":
    main()

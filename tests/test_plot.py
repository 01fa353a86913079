"""Figures: every drawing function writes a readable, non-empty PNG or SVG, with no pyplot state left."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from mbtopo import plot
from mbtopo.errors import ExportError
from mbtopo.topology import examples


@pytest.mark.parametrize("name", ["two_block", "o8", "c3"])
@pytest.mark.parametrize("suffix", [".png", ".svg"])
def test_topology_figures(name: str, suffix: str, tmp_path: Path) -> None:
    t = {"two_block": examples.two_block_shape, "o8": lambda: examples.o8_naca0012(p=10, n=30),
         "c3": lambda: examples.c3_naca0012(p=12, n=30)}[name]()
    out = plot.save(plot.topology(t, show_angles=True, labels=True), tmp_path / f"{name}{suffix}")
    assert out.stat().st_size > 5000
    assert [p.name for p in tmp_path.iterdir()] == [out.name]  # no temporary file left behind


def test_domain_overlay_and_axes_reuse(tmp_path: Path) -> None:
    from matplotlib.collections import PolyCollection
    from matplotlib.figure import Figure

    def shaded(ax) -> int:  # type: ignore[no-untyped-def]
        return sum(len(c.get_paths()) for c in ax.collections if isinstance(c, PolyCollection))

    t = examples.two_block_shape(p=6)
    moved = t.with_points(t.kernel_arrays()["points"])
    fig = Figure()
    ax1, ax2 = fig.subplots(1, 2)
    assert plot.domain(t.domain, ax1) is fig
    assert plot.overlay(t, moved, ax2) is fig
    assert shaded(plot.topology(t, shade=False).axes[0]) == 0
    assert shaded(plot.topology(t).axes[0]) == t.n_blocks
    assert plot.save(fig, tmp_path / "pair.png").stat().st_size > 5000


def test_no_pyplot_state(tmp_path: Path) -> None:
    plot.save(plot.topology(examples.two_block_shape(p=4)), tmp_path / "a.png")
    if "matplotlib.pyplot" in sys.modules:
        import matplotlib.pyplot as plt

        assert plt.get_fignums() == []


def test_bad_suffix(tmp_path: Path) -> None:
    with pytest.raises(ExportError, match=r"x.jpg: figure format must be .png or .svg, not '.jpg'"):
        plot.save(plot.domain(examples.two_block_shape().domain), tmp_path / "x.jpg")

"""The medial-axis figure: drawn with Agg, saved atomically."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_medial_cases import real_domain

from mbtopo.errors import ExportError
from mbtopo.medial import medial_axis, plot, save_plot


def test_plot_draws_axis_spokes_and_branch_points():
    dom = real_domain("nlr7301")
    g = medial_axis(dom)
    ax = plot(g, dom, pruned=True, normals=True)
    # loops, medial axis, pruned, normals, spokes
    assert len(ax.lines) >= len(dom.loops) + 1 and len(ax.collections) == 4
    assert "branch points" in [ln.get_label() for ln in ax.lines]


def test_save_plot_writes_png_and_refuses_to_overwrite(tmp_path: Path):
    dom = real_domain("williams")
    g = medial_axis(dom)
    out = tmp_path / "ma.png"
    save_plot(g, dom, out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ExportError, match="file exists"):
        save_plot(g, dom, out, overwrite=False)
    with pytest.raises(ExportError, match="cannot save a plot as 'bmp'"):
        save_plot(g, dom, tmp_path / "ma.bmp")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ma.png"]  # no temporary left

"""The build chain: the compiled core, CGAL inside it, the CLI entry point."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import mbtopo
from mbtopo import _core
from mbtopo.errors import InternalError


def test_build_info_names_cgal_and_compiler():
    info = mbtopo.build_info()
    assert info["version"] == mbtopo.__version__ == _core.core_version()
    major = int(info["cgal_version"].split(".")[0])
    assert major >= 5
    assert info["compiler"].split()[0] in {"GNU", "Clang", "AppleClang"}
    assert info["build_type"] in {"Release", "RelWithDebInfo", "Debug"}


def test_sdg_of_a_square_is_valid():
    xy = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    s = _core.sdg_summary(xy, np.array([0, 4]))
    assert s.valid
    # 4 point sites and 4 segment sites.
    assert s.n_sites == 8


def test_sdg_of_a_square_with_a_hole_has_more_voronoi_vertices():
    outer = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], dtype=float)
    hole = np.array([[1, 1], [1, 2], [2, 2], [2, 1]], dtype=float)
    one = _core.sdg_summary(outer, np.array([0, 4]))
    two = _core.sdg_summary(np.vstack([outer, hole]), np.array([0, 4, 8]))
    assert two.valid and two.n_sites == 16
    assert two.n_voronoi_vertices > one.n_voronoi_vertices


def test_bad_offsets_raise_internal_error_not_abort():
    xy = np.array([[0, 0], [1, 0], [1, 1]], dtype=float)
    with pytest.raises(InternalError, match="offsets must start at 0"):
        _core.sdg_summary(xy, np.array([1, 3]))


def test_cli_version():
    out = subprocess.run([sys.executable, "-m", "mbtopo", "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == f"mbtopo {mbtopo.__version__}"


def test_cli_info_json():
    out = subprocess.run([sys.executable, "-m", "mbtopo", "info", "--json"], capture_output=True, text=True,
                         check=True)
    assert '"cgal_version"' in out.stdout

"""CGNS export: validated by cgnscheck, read back by h5py, pyCGNS and the CGNS library."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import mbtopo as mt
from mbtopo.errors import ExportError
from mbtopo.io import read_cgns, write_cgns
from mbtopo.topology.examples import o8_naca0012

h5py = pytest.importorskip("h5py")
pytest.importorskip("CGNS.MAP")
needs_tools = pytest.mark.skipif(shutil.which("cgnscheck") is None,
                                 reason="CGNS tools (Debian package cgns-convert) not installed")


@pytest.fixture(scope="module")
def grid() -> mt.grid.MultiBlockGrid:
    return mt.grid.generate(o8_naca0012(), wall_spacing=1e-4, max_cells=2000)


@needs_tools
@pytest.mark.parametrize("three_d", [False, True])
def test_cgnscheck_clean(tmp_path: Path, grid, three_d: bool) -> None:
    p = write_cgns(grid, tmp_path / "g.cgns", three_d=three_d)
    r = subprocess.run(["cgnscheck", str(p)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
    bad = [ln for ln in (r.stdout + r.stderr).splitlines() if "ERROR" in ln.upper() or "WARNING" in ln.upper()]
    assert bad == []
    assert "checking complete" in r.stdout


def test_h5py_reads_identical_coordinates(tmp_path: Path, grid) -> None:
    p = write_cgns(grid, tmp_path / "g.cgns")
    with h5py.File(p, "r") as f:
        for k, b in enumerate(grid.blocks):
            gc = f[f"Base/block{k}/GridCoordinates"]
            # HDF5 holds the Fortran (i fastest) array, i.e. shape (nj, ni) in C order
            x = gc["CoordinateX/ data"][()].T
            y = gc["CoordinateY/ data"][()].T
            assert np.array_equal(x, b[..., 0]) and np.array_equal(y, b[..., 1])
            size = f[f"Base/block{k}/ data"][()].T
            assert size.tolist() == [[b.shape[0], b.shape[0] - 1, 0], [b.shape[1], b.shape[1] - 1, 0]]


@needs_tools
def test_cgns_library_reads_same_coordinates(tmp_path: Path, grid) -> None:
    """cgns_to_vtk (the CGNS C library; it reads 3-D files only) writes legacy VTK, float32 BE."""
    p = write_cgns(grid, tmp_path / "g.cgns", three_d=True)
    subprocess.run(["cgns_to_vtk", str(p)], cwd=tmp_path, check=True, capture_output=True, timeout=60)
    for k, b in enumerate(grid.blocks):
        raw = (tmp_path / f"block{k}.vtk").read_bytes()
        head, _, rest = raw.partition(b" float\n")
        dims = [int(v) for v in head.split(b"DIMENSIONS")[1].split(b"\n")[0].split()]
        assert dims == [b.shape[0], b.shape[1], 2]
        n = b.shape[0] * b.shape[1]
        xyz = np.frombuffer(rest[:12 * n], dtype=">f4").reshape(b.shape[1], b.shape[0], 3)
        np.testing.assert_allclose(xyz[..., :2].transpose(1, 0, 2), b, rtol=0, atol=6e-7 * 5.5)  # float32 rounding at |x| <= 5.5


@pytest.mark.parametrize("three_d", [False, True])
def test_round_trip_and_connectivity_maps_coincident_nodes(tmp_path: Path, grid, three_d: bool) -> None:
    h = read_cgns(write_cgns(grid, tmp_path / "g.cgns", three_d=three_d))
    assert h["cell_dim"] == (3 if three_d else 2)
    assert all(np.array_equal(a, b) for a, b in zip(h["zones"], grid.blocks))
    names = h["zone_names"]
    assert len(h["connectivity"]) == 2 * len(grid.interfaces)
    for zi, donor, rng, don, tr in h["connectivity"]:
        zd = names.index(donor)
        a, b = h["zones"][zi], h["zones"][zd]
        T = np.zeros((2, 2), dtype=int)
        for col in range(2):
            T[abs(int(tr[col])) - 1, col] = np.sign(tr[col])
        lo, hi = rng[:2, 0], rng[:2, 1]
        for i in range(lo[0], hi[0] + 1):
            for j in range(lo[1], hi[1] + 1):
                d = T @ (np.array([i, j]) - lo) + don[:2, 0]
                assert np.array_equal(a[i - 1, j - 1], b[d[0] - 1, d[1] - 1])
        assert np.array_equal(T @ (hi - lo) + don[:2, 0], don[:2, 1])
    kinds = {t for _, _, t, _ in h["bcs"]}
    assert {"BCWall", "BCFarfield"} <= kinds
    n_bc = sum(1 for _, _, t, _ in h["bcs"] if t in ("BCWall", "BCFarfield"))
    assert n_bc == len(grid.patches)


def test_cgns_overwrite_and_bad_paths(tmp_path: Path, grid) -> None:
    p = write_cgns(grid, tmp_path / "g.cgns")
    with pytest.raises(ExportError, match="file exists"):
        write_cgns(grid, p)
    write_cgns(grid, p, overwrite=True)
    with pytest.raises(ExportError, match="does not exist"):
        write_cgns(grid, tmp_path / "missing" / "g.cgns")
    with pytest.raises(ExportError, match="no such CGNS file"):
        read_cgns(tmp_path / "nothing.cgns")
    assert sorted(q.name for q in tmp_path.iterdir()) == ["g.cgns"]

"""SU2, VTK, Gmsh and Plot3D export: read back by independent readers and by our own."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mbtopo as mt
from mbtopo.cli import main
from mbtopo.errors import ExportError
from mbtopo.io import (read_nmf, read_plot3d, read_su2, read_vtk, write_cgns, write_gmsh,
                       write_plot3d, write_polymesh, write_su2, write_vtk)
from mbtopo.io.plot3d import SIDE_FACE
from mbtopo.topology.examples import o8_naca0012


@pytest.fixture(scope="module")
def grid() -> mt.grid.MultiBlockGrid:
    return mt.grid.generate(o8_naca0012(), wall_spacing=1e-4, max_cells=2000)


def test_su2_meshio_and_round_trip(tmp_path: Path, grid, capsys) -> None:
    meshio = pytest.importorskip("meshio")
    p = write_su2(grid, tmp_path / "g.su2")
    m = meshio.read(p)
    assert len(m.points) == grid.n_nodes
    np.testing.assert_allclose(m.points[:, :2], grid.nodes(), rtol=0, atol=1e-12)
    assert np.array_equal(m.cells_dict["quad"], grid.cells())
    r = read_su2(p)
    assert np.array_equal(r["points"], grid.nodes())
    assert np.array_equal(np.array(r["cells"]), grid.cells())
    assert sorted(r["markers"]) == ["farfield", "naca0012"]
    assert sum(len(v) for v in r["markers"].values()) == len(m.cells_dict["line"])


def test_su2_reader_names_bad_line(tmp_path: Path) -> None:
    (tmp_path / "b.su2").write_text("NDIME= 2\nNELEM= 1\n7 0 1 2 3 0\n")
    with pytest.raises(ExportError, match=r"b.su2:3: element type 7"):
        read_su2(tmp_path / "b.su2")


def test_vtk_library_and_round_trip(tmp_path: Path, grid) -> None:
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    p = write_vtk(grid, tmp_path / "g.vtm")
    r = vtk.vtkXMLMultiBlockDataReader()
    r.SetFileName(str(p))
    r.Update()
    mb = r.GetOutput()
    assert mb.GetNumberOfBlocks() == grid.n_blocks
    from mbtopo.grid.quality import cell_metrics

    sj = [cell_metrics(b)["scaled_jacobian"] for b in grid.blocks]
    for k, b in enumerate(grid.blocks):
        blk = mb.GetBlock(k)
        d = [0, 0, 0]
        blk.GetDimensions(d)
        xy = vtk_to_numpy(blk.GetPoints().GetData())[:, :2].reshape(d[1], d[0], 2).transpose(1, 0, 2)
        np.testing.assert_allclose(xy, b, rtol=0, atol=1e-12)
        ids = vtk_to_numpy(blk.GetCellData().GetArray("block_id"))
        assert np.all(ids == k)
        q = vtk_to_numpy(blk.GetCellData().GetArray("scaled_jacobian")).reshape(d[1] - 1, d[0] - 1).T
        assert np.array_equal(q, sj[k])
    back = read_vtk(p)
    assert all(np.array_equal(a["points"], b) for a, b in zip(back, grid.blocks))
    assert all(np.array_equal(a["cell_data"]["scaled_jacobian"], s) for a, s in zip(back, sj))


def test_gmsh_api_reads_it(tmp_path: Path, grid) -> None:
    gmsh = pytest.importorskip("gmsh")
    p = write_gmsh(grid, tmp_path / "g.msh")
    gmsh.initialize(["gmsh", "-noenv"], readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(p))
        tags, xyz, _ = gmsh.model.mesh.getNodes()
        assert len(tags) == grid.n_nodes
        xyz = xyz.reshape(-1, 3)[np.argsort(tags)]
        np.testing.assert_allclose(xyz[:, :2], grid.nodes(), rtol=0, atol=1e-12)
        types, _, nodes = gmsh.model.mesh.getElements(2)
        assert list(types) == [3]
        assert np.array_equal(nodes[0].reshape(-1, 4) - 1, grid.cells())
        groups = {gmsh.model.getPhysicalName(d, t): d for d, t in gmsh.model.getPhysicalGroups()}
        assert groups == {"fluid": 2, "naca0012": 1, "farfield": 1}
    finally:
        gmsh.finalize()


@pytest.mark.parametrize("binary", [False, True])
@pytest.mark.parametrize("three_d", [False, True])
def test_plot3d_round_trip(tmp_path: Path, grid, binary: bool, three_d: bool) -> None:
    xyz, nmf = write_plot3d(grid, tmp_path / "g.xyz", binary=binary, three_d=three_d, thickness=0.25)
    back = read_plot3d(xyz)
    for a, b in zip(back, grid.blocks):
        if three_d:
            assert a.shape == b.shape[:2] + (2, 3)
            assert np.array_equal(a[:, :, 0, :2], b) and np.array_equal(a[:, :, 1, :2], b)
            assert np.all(a[:, :, 1, 2] == 0.25)
        else:
            assert np.array_equal(a, b)


def _face_nodes(block: np.ndarray, face: int, r: list[int]) -> np.ndarray:
    """Nodes of an NMF face range (2-D grids, k range 1..nk ignored), in range order."""
    if face in (1, 2):  # (j, k)
        i = 0 if face == 1 else block.shape[0] - 1
        s, e = r[0], r[1]
        js = np.arange(s, e + 1) if e >= s else np.arange(s, e - 1, -1)
        return block[i, js - 1]
    j = 0 if face == 3 else block.shape[1] - 1
    s, e = r[2], r[3]
    iis = np.arange(s, e + 1) if e >= s else np.arange(s, e - 1, -1)
    return block[iis - 1, j]


def test_nmf_maps_coincident_nodes(tmp_path: Path, grid) -> None:
    _, nmf = write_plot3d(grid, tmp_path / "g.xyz")
    m = read_nmf(nmf)
    assert m["dims"] == [(b.shape[0], b.shape[1], 1) for b in grid.blocks]
    assert len(m["one_to_one"]) == len(grid.interfaces)
    for ba, fa, ra, bb, fb, rb, _ in m["one_to_one"]:
        a = _face_nodes(grid.blocks[ba - 1], fa, ra)
        b = _face_nodes(grid.blocks[bb - 1], fb, rb)
        assert np.array_equal(a, b)
    walls = [t for t in m["boundaries"] if t[0] == "WALL"]
    assert len(walls) == sum(p.kind == "wall" for p in grid.patches)
    for (_, blk, face, _, name), p in zip(m["boundaries"], grid.patches):
        assert (blk - 1, face, name) == (p.block, SIDE_FACE[p.side], p.name)


WRITERS = {
    "su2": lambda g, p, **kw: write_su2(g, p, **kw),
    "msh": lambda g, p, **kw: write_gmsh(g, p, **kw),
    "cgns": lambda g, p, **kw: write_cgns(g, p, **kw),
    "xyz": lambda g, p, **kw: write_plot3d(g, p, **kw)[0],
    "vtm": lambda g, p, **kw: write_vtk(g, p, **kw),
}


@pytest.mark.parametrize("ext", sorted(WRITERS))
def test_overwrite_unwritable_and_atomic(tmp_path: Path, grid, ext: str, monkeypatch) -> None:
    write = WRITERS[ext]
    p = write(grid, tmp_path / f"g.{ext}")
    before = p.read_bytes()
    with pytest.raises(ExportError, match="exists"):
        write(grid, p)
    assert p.read_bytes() == before
    write(grid, p, overwrite=True)
    before = p.read_bytes()  # two CGNS (HDF5) writes of one grid can differ (1 byte, measured)
    with pytest.raises(ExportError, match="does not exist"):
        write(grid, tmp_path / "missing" / f"g.{ext}")
    (tmp_path / "afile").write_text("x")
    with pytest.raises(ExportError):
        write(grid, tmp_path / "afile" / f"g.{ext}")
    # an interrupted write leaves the old file and no temporary files behind
    # a different, smaller grid (500 cells is below what matched spacings on O8 need)
    small = mt.grid.generate(o8_naca0012(p=10), wall_spacing=1e-4, max_cells=1000)

    def boom(*a, **k):
        raise KeyboardInterrupt

    if ext == "cgns":
        monkeypatch.setattr("CGNS.MAP.save", boom)
    else:  # fails after the data is written, before the rename
        monkeypatch.setattr("mbtopo._atomic.os.fsync", boom)
    with pytest.raises(KeyboardInterrupt):
        write(small, p, overwrite=True)
    monkeypatch.undo()
    assert p.read_bytes() == before
    leftovers = [q.name for q in tmp_path.iterdir() if q.name.startswith(".")]
    assert leftovers == []


def test_export_cli(tmp_path: Path, grid, capsys) -> None:
    src = grid.save(tmp_path / "g.npz")
    for fmt, out in [("su2", "g.su2"), ("gmsh", "g.msh"), ("vtk", "g.vtm"), ("cgns", "g.cgns"),
                     ("plot3d", "g.xyz"), ("openfoam", "case")]:
        assert main(["export", str(src), "--format", fmt, "--out", str(tmp_path / out)]) == 0
        assert main(["export", str(src), "--format", fmt, "--out", str(tmp_path / out)]) != 0
        assert "exists" in capsys.readouterr().err
        assert main(["export", str(src), "--format", fmt, "--out", str(tmp_path / out), "--force"]) == 0
    topo = o8_naca0012(p=10)
    topo.save(tmp_path / "t.json")
    assert main(["export", str(tmp_path / "t.json"), "--format", "openfoam", "--out", str(tmp_path / "bm"),
                 "--cells", "500"]) == 0
    assert (tmp_path / "bm" / "system" / "blockMeshDict").is_file()
    assert main(["export", str(tmp_path / "t.json"), "--format", "su2", "--out", str(tmp_path / "x.su2")]) != 0
    assert "exports only as --format openfoam" in capsys.readouterr().err


def test_polymesh_refuses_file_as_case(tmp_path: Path, grid) -> None:
    (tmp_path / "f").write_text("x")
    with pytest.raises(ExportError, match="not a folder"):
        write_polymesh(grid, tmp_path / "f")

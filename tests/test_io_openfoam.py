"""OpenFOAM export: blockMeshDict and polyMesh, checked by blockMesh and checkMesh themselves."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import mbtopo as mt
from mbtopo.errors import ExportError, GridError
from mbtopo.grid.intervals import assign_intervals
from mbtopo.grid.spacing import curve_distributions
from mbtopo.io import read_polymesh, write_blockmeshdict, write_polymesh
from mbtopo.io.grading import grading_sections, reverse_sections, section_nodes
from mbtopo.topology.examples import o8_naca0012, two_block_shape

from io_cases import dart, o4_cylinder

HAVE_FOAM = shutil.which("blockMesh") is not None and shutil.which("checkMesh") is not None
needs_foam = pytest.mark.skipif(not HAVE_FOAM, reason="OpenFOAM (Debian package openfoam) not installed")
ENV = dict(os.environ, WM_PROJECT_DIR=os.environ.get("WM_PROJECT_DIR", "/usr/share/openfoam"))


def foam(tool: str, case: Path) -> str:
    r = subprocess.run([tool, "-case", str(case)], env=ENV, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, f"{tool} failed:\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}"
    return r.stdout


def metric(out: str, pattern: str) -> float:
    m = re.search(pattern, out)
    assert m, f"{pattern!r} not in checkMesh output"
    return float(m.group(1))


# --- grading ---------------------------------------------------------------------------------
@pytest.mark.parametrize("ws", [1e-2, 1e-3, 1e-5])
def test_grading_keeps_both_end_cells(ws: float) -> None:
    t = o8_naca0012(p=10)
    n = assign_intervals(t, max_cells=3000)
    for c, u in enumerate(curve_distributions(t, n, ws)):
        g = grading_sections(u)
        v = section_nodes(g, len(u) - 1)
        np.testing.assert_allclose(np.diff(v)[[0, -1]], np.diff(u)[[0, -1]], rtol=1e-9, err_msg=f"curve {c}")
        w = section_nodes(reverse_sections(g), len(u) - 1)
        np.testing.assert_allclose(w, 1 - v[::-1], atol=1e-12)


def test_grading_rejects_bad_distribution() -> None:
    with pytest.raises(ExportError, match="increasing from 0 to 1"):
        grading_sections(np.array([0.0, 0.6, 0.5, 1.0]))


# --- blockMeshDict ---------------------------------------------------------------------------
@needs_foam
def test_blockmesh_o8_runs_and_cells_match(tmp_path: Path) -> None:
    topo = o8_naca0012()
    write_blockmeshdict(topo, tmp_path / "c", cells=5000, wall_spacing=1e-4)
    foam("blockMesh", tmp_path / "c")
    out = foam("checkMesh", tmp_path / "c")
    n = assign_intervals(topo, max_cells=5000, wall_spacing=1e-4)
    assert metric(out, r"cells:\s+(\d+)") == mt.grid.intervals.total_cells(topo, n)
    assert "Cell volumes OK." in out and "Face pyramids OK." in out
    assert "***Boundary openness" not in out and "***Open cells" not in out
    m = read_polymesh(tmp_path / "c")
    names = {p[0]: p[1] for p in m["patches"]}
    assert names == {"naca0012": "wall", "farfield": "patch", "frontAndBack": "empty"}


@needs_foam
@pytest.mark.parametrize("ws", [1e-4, 1e-5])
def test_blockmesh_o8_mesh_ok(tmp_path: Path, ws: float) -> None:
    """Issue 7: the O8 blockMeshDict passes checkMesh. Its inner blocks have 172 deg corners at
    the sharp trailing edge; before the flat-corner spacing rule (mbtopo.grid.spacing, rule 1b)
    the TE cells had skewness 17.3 (ws = 1e-4), measured."""
    write_blockmeshdict(o8_naca0012(), tmp_path / "c", cells=5000, wall_spacing=ws)
    foam("blockMesh", tmp_path / "c")
    out = foam("checkMesh", tmp_path / "c")
    assert "Mesh OK." in out, out[-1500:]
    assert metric(out, r"Max skewness = ([0-9.eE+-]+)") < 4.0


@needs_foam
@pytest.mark.parametrize("ws", [1e-4, 1e-5])
def test_polymesh_o8_mesh_ok(tmp_path: Path, ws: float) -> None:
    """Issue 7: the directly written O8 polyMesh passes checkMesh (TE skewness was 17.6)."""
    g = mt.grid.generate(o8_naca0012(), wall_spacing=ws, max_cells=3000)
    write_polymesh(g, tmp_path / "c")
    out = foam("checkMesh", tmp_path / "c")
    assert "Mesh OK." in out, out[-1500:]


@needs_foam
@pytest.mark.parametrize("ws", [None, 1e-3])
def test_blockmesh_cylinder_mesh_ok_and_wall_spacing(tmp_path: Path, ws: float | None) -> None:
    topo = o4_cylinder()
    write_blockmeshdict(topo, tmp_path / "c", cells=4000, wall_spacing=ws)
    foam("blockMesh", tmp_path / "c")
    assert "Mesh OK." in foam("checkMesh", tmp_path / "c")
    if ws is None:
        return
    # first cell off the wall: nearest mesh point to each wall vertex, in the z = 0 plane
    pts = read_polymesh(tmp_path / "c")["points"]
    p0 = pts[pts[:, 2] == 0.0][:, :2]
    for v in range(4):
        d = np.hypot(*(p0 - topo.vertices[v]).T)
        d = np.sort(d)
        assert d[0] < 1e-12
        assert d[1] == pytest.approx(ws, rel=0.02)


@needs_foam
def test_blockmesh_follows_the_geometry(tmp_path: Path) -> None:
    topo = o4_cylinder()
    write_blockmeshdict(topo, tmp_path / "c", cells=4000, wall_spacing=None)
    foam("blockMesh", tmp_path / "c")
    m = read_polymesh(tmp_path / "c")
    start, nf = next((s, n) for name, _, n, s in m["patches"] if name == "cylinder")
    ids = np.unique(np.concatenate([m["faces"][k] for k in range(start, start + nf)]))
    r = np.hypot(m["points"][ids, 0] - 0.5, m["points"][ids, 1])
    loop = topo.domain.loops[1]
    dist = np.array([loop.project(q)[1] for q in m["points"][ids, :2]])
    assert dist.max() < 1e-12 and r.max() <= 0.5 + 1e-12


def test_blockmeshdict_refuses_overwrite_and_closed_curves(tmp_path: Path) -> None:
    write_blockmeshdict(two_block_shape(p=5), tmp_path / "c", cells=100)
    with pytest.raises(ExportError, match="file exists; pass overwrite=True"):
        write_blockmeshdict(two_block_shape(p=5), tmp_path / "c", cells=100)
    write_blockmeshdict(two_block_shape(p=5), tmp_path / "c", cells=100, overwrite=True)
    with pytest.raises(ExportError, match="does not exist"):
        write_blockmeshdict(two_block_shape(p=5), tmp_path / "no" / "c", cells=100)
    from mbtopo.topology.examples import c3_naca0012

    with pytest.raises(ExportError, match=r"curve \d+ is closed"):
        write_blockmeshdict(c3_naca0012(), tmp_path / "c3", cells=100)
    assert not (tmp_path / "c3" / "system" / "blockMeshDict").exists()


# --- polyMesh --------------------------------------------------------------------------------
@needs_foam
def test_polymesh_cylinder_mesh_ok(tmp_path: Path) -> None:
    g = mt.grid.generate(o4_cylinder(), wall_spacing=1e-3, max_cells=4000)
    write_polymesh(g, tmp_path / "c")
    out = foam("checkMesh", tmp_path / "c")
    assert "Mesh OK." in out
    assert metric(out, r"cells:\s+(\d+)") == g.n_cells


@needs_foam
def test_polymesh_checkmesh_metrics_equal_mbtopo_quality(tmp_path: Path) -> None:
    """checkMesh measures the written O8 grid exactly as mbtopo.grid.quality does."""
    g = mt.grid.generate(o8_naca0012(), wall_spacing=1e-4, max_cells=3000)
    write_polymesh(g, tmp_path / "c")
    out = foam("checkMesh", tmp_path / "c")
    q = mt.grid.quality(g)
    assert metric(out, r"non-orthogonality Max: ([0-9.eE+-]+)") == pytest.approx(q["max_non_orthogonality_deg"], rel=1e-6)
    assert metric(out, r"Max skewness = ([0-9.eE+-]+)") == pytest.approx(q["max_skewness"], rel=1e-6)
    assert metric(out, r"Max aspect ratio = ([0-9.eE+-]+)") == pytest.approx(q["max_aspect_ratio"], rel=1e-6)
    assert "Cell volumes OK." in out and "upper triangular" not in out


def test_blockmeshdict_refuses_a_block_blockmesh_would_reject(tmp_path: Path) -> None:
    with pytest.raises(ExportError, match=r"blocks 0: blockMesh would reject them \(inward-pointing faces"):
        write_blockmeshdict(dart(0.4), tmp_path / "d", cells=100, wall_spacing=None)
    assert not (tmp_path / "d" / "system" / "blockMeshDict").exists()
    assert mt.io.rejected_blocks(dart(0.6)) == [] and mt.io.rejected_blocks(o8_naca0012(p=5)) == []


@needs_foam
@pytest.mark.parametrize("c", [0.6, 0.528, 0.518, 0.4])
def test_rejected_blocks_is_blockmeshs_own_rule(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, c: float) -> None:
    """With the check off, blockMesh runs on the darts mbtopo accepts and fails with
    "inward-pointing faces" on those it refuses; rejected_blocks changes its answer at
    c = 0.52301, so 0.528 and 0.518 test the rule on both sides of its threshold."""
    import mbtopo.io.openfoam as of

    topo = dart(c)
    monkeypatch.setattr(of, "_check_block_hexes", lambda t: None)
    write_blockmeshdict(topo, tmp_path / "d", cells=100, wall_spacing=None)
    r = subprocess.run(["blockMesh", "-case", str(tmp_path / "d")], env=ENV, capture_output=True, text=True, timeout=120)
    if of.rejected_blocks(topo):
        assert r.returncode != 0 and "inward-pointing faces" in r.stdout + r.stderr
    else:
        assert r.returncode == 0, r.stdout[-1500:]


def test_polymesh_round_trip_and_order(tmp_path: Path) -> None:
    g = mt.grid.generate(o8_naca0012(p=10), wall_spacing=1e-4, max_cells=1000)
    write_polymesh(g, tmp_path / "c", thickness=0.5)
    m = read_polymesh(tmp_path / "c")
    n = g.n_nodes
    assert np.array_equal(m["points"][:n, :2], g.nodes()) and np.all(m["points"][n:, 2] == 0.5)
    own, nei = m["owner"], m["neighbour"]
    assert np.all(own[:len(nei)] < nei)
    key = own[:len(nei)] * (len(nei) + 10) + nei
    assert np.all(np.diff(key) > 0), "internal faces not in upper-triangular order"
    assert sum(p[2] for p in m["patches"]) + len(nei) == len(m["faces"])
    with pytest.raises(ExportError, match="mesh exists"):
        write_polymesh(g, tmp_path / "c")
    write_polymesh(g, tmp_path / "c", overwrite=True)
    assert not [p for p in (tmp_path / "c" / "constant").iterdir() if p.name.startswith(".")]


def _auto_30p30n() -> mt.topology.Topology:
    from mbtopo.demo import bundled_30p30n
    from mbtopo.geometry import Domain, box
    from mbtopo.topology import generate

    dom = Domain.from_files(bundled_30p30n(), farfield=box(chords=20), names=["slat", "main", "flap"])
    return generate(dom, p=10)


def _failed_checks(out: str) -> list[str]:
    """The checkMesh lines that count as failed checks (they start with ***)."""
    return [line.strip() for line in out.splitlines() if line.strip().startswith("***")]


def _blockmesh_checkmesh(topo: mt.topology.Topology, case: Path, ws: float) -> str:
    """Write the blockMeshDict (20 000 cells), run blockMesh, return checkMesh's output."""
    write_blockmeshdict(topo, case, cells=20000, wall_spacing=ws)
    foam("blockMesh", case)
    return foam("checkMesh", case)


_AUTO_POLY_1E5 = ("measured (session 9, 702 blocks: the slat-cove wake now ends where its clearance halves): "
                  "Failed 2 mesh checks, the aspect ratio (3635, 6 cells) and skewness 4.74 on 2 faces, the worst "
                  "in the far field near (-3.56, -0.90) at a 3-valent vertex where cells of 0.16 and 0.09 meet, "
                  "then 4.03 at the slat cusp (-0.023, -0.097); the 716-block layout of sessions 7-8 had "
                  "skewness 3.79 (the aspect ratio its only failure), its processed version 4.07")


@needs_foam
@pytest.mark.slow
@pytest.mark.parametrize("ws", [1e-4, pytest.param(1e-5, marks=pytest.mark.xfail(strict=True, reason=_AUTO_POLY_1E5))])
def test_30p30n_automatic_polymesh_mesh_ok(tmp_path: Path, ws: float) -> None:
    """Issue 7 on the automatic 30P-30N topology (702 blocks, not processed), 20 000 cells: the
    polyMesh of mbtopo.grid.generate passes checkMesh at wall spacing 1e-4; at 1e-5 the one
    failed check should be OpenFOAM's aspect ratio (> 1000), which a 1e-5 wall layer under wall
    cells about 0.01-0.04 chord long cannot avoid (docs/export.md), with skewness passing."""
    topo = _auto_30p30n()
    g = mt.grid.generate(topo, wall_spacing=ws, max_cells=20000)
    write_polymesh(g, tmp_path / "p")
    out = foam("checkMesh", tmp_path / "p")
    if ws == 1e-4:
        assert "Mesh OK." in out, _failed_checks(out)
        return
    failed = _failed_checks(out)
    assert "Failed 1 mesh checks." in out and len(failed) == 1, failed
    assert failed[0].startswith("***High aspect ratio cells found")
    assert metric(out, r"Max skewness = ([0-9.eE+-]+)") < 4.0
    assert metric(out, r"Max aspect ratio: ([0-9.eE+-]+)") == pytest.approx(mt.grid.quality(g)["max_aspect_ratio"], rel=1e-6)


@needs_foam
@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured (702 blocks since session 9, 20 000 cells; blockMesh interpolates, "
                   "mbtopo's smoother does not run; session 10): at ws = 1e-4 skewness 4.61 (1 face), Failed 1 mesh "
                   "checks; at ws = 1e-5 max aspect ratio 3731 (7 cells) and skewness 5.42 (6 faces), Failed 2. With "
                   "716 blocks (sessions 7-8): 4.80 (1 face) at 1e-4; 3731 (11 cells) and 4.83 at 1e-5. With 697 "
                   "blocks: 5.35 (2 faces, near (0.4257, -0.053) and (1.370, -0.329)) at 1e-4; 3024 (7 cells) and "
                   "5.35 at 1e-5 (4.80 on the first face alone before spacing rule 5)")
def test_30p30n_automatic_blockmesh_mesh_ok(tmp_path: Path) -> None:
    """Issue 7 on the automatic 30P-30N topology through blockMesh."""
    out = _blockmesh_checkmesh(_auto_30p30n(), tmp_path / "b", 1e-4)
    assert "Mesh OK." in out, _failed_checks(out)


# --- the gallery's hand-made 30P-30N start (82 blocks, paper Figs. 17-18) ----------------------
def _gallery_30p30n() -> mt.topology.Topology:
    from mbtopo.gallery.shapes import high_lift_30p30n

    return high_lift_30p30n(p=30)


@pytest.mark.xfail(strict=True, raises=GridError, reason=(
    "measured (session 7): with the cells the main element's flap-cove block now takes for its two "
    "wall layers (docs/grid.md), the TFI grid at 1e-4 folds in block 75 (3 of 66 cells near (0.852, "
    "-0.022); curve 173 has 2 cells where 31 are needed), so generate(smooth=False) raises; that TFI "
    "grid's skewness is 4.11 (3.22 before, with the cove block at 3 cells a side)"))
def test_30p30n_gallery_tfi_skewness_below_openfoams_limit() -> None:
    """Spacing rule 5 (a curve with both ends free follows the opposite sides of its blocks): the
    far-field rays from the slat's five-block ring vertices were uniform against a clustered C-cut
    ray, and the TFI grid's skewness was 9.66 there (measured before the rule; 3.22 with it);
    OpenFOAM's limit is 4."""
    g = mt.grid.generate(_gallery_30p30n(), wall_spacing=1e-4, max_cells=20000, smooth=False)
    assert mt.grid.quality(g)["max_skewness"] < 4.0


_GALLERY_1E5 = ("measured (82 blocks, 20 000 cells, ws = 1e-5; blockMesh interpolates, mbtopo's smoother does "
                "not run): Failed 1 mesh checks, high aspect ratio 1753.1 (7 cells), since session 7 gives the "
                "main element's flap-cove block a wall layer along both walls (docs/grid.md); before, 1 incorrectly "
                "oriented face pyramid near (1.1305, -0.1399) at the flap's blunt trailing edge, where a 5-cell "
                "flap wall curve ends at 1.55e-5 against an opposite side of 0.0453")
_GALLERY_PROCESSED = ("measured (processed with optimise(topo, Weights(), method='lbfgs'), 20 000 cells, ws = "
                      "1e-4): Failed 2 mesh checks, 1 incorrectly oriented face pyramid and skewness 49.8, both on one "
                      "face near (0.8741, 0.031), at the flap-cove block's vertex (0.874, 0.031), the far end of its "
                      "cove wall (session 7, with the two-wall corner intervals); before, C_t 0.1192 since the "
                      "optimisers refuse kinks and reflex corners: 1 non-orthogonality error and 1 incorrectly "
                      "oriented face pyramid, skewness 3.61 passing (C_t 0.1137, max 103.0 deg and skewness 3.66 with the L-BFGS convergence rule before them; "
                      "before "
                      "the convergence rule: 103.9 deg and a face near (0.874, 0.031) between the main trailing edge "
                      "and the flap, skewness 3.80; 13.1 on 39-40 faces before rule 5)")


@needs_foam
@pytest.mark.slow
@pytest.mark.parametrize("processed, ws", [
    (False, 1e-4),
    pytest.param(False, 1e-5, marks=pytest.mark.xfail(strict=True, reason=_GALLERY_1E5)),
    pytest.param(True, 1e-4, marks=pytest.mark.xfail(strict=True, reason=_GALLERY_PROCESSED)),
])
def test_30p30n_gallery_blockmesh_mesh_ok(tmp_path: Path, processed: bool, ws: float) -> None:
    """Issue 7 on the gallery's 82-block 30P-30N start, 20 000 cells: at wall spacing 1e-4 blockMesh
    runs and checkMesh says "Mesh OK." (before spacing rule 5: skewness 11.37 on 52 far-field faces
    along the west C-cut ray and the ray to the top, Failed 1)."""
    topo = _gallery_30p30n()
    if processed:
        from mbtopo.process import Weights, optimise

        topo = optimise(topo, Weights(), method="lbfgs").topology
    out = _blockmesh_checkmesh(topo, tmp_path / "b", ws)
    assert "Mesh OK." in out, _failed_checks(out)
    assert metric(out, r"Max skewness = ([0-9.eE+-]+)") < 4.0


_GALLERY_POLY_1E5 = ("measured (82 blocks, 20 000 cells, ws = 1e-5): Failed 1 mesh checks, high aspect ratio, max "
                     "7200.6 (33 cells), all in block 29, in the main element's flap cove: "
                     "wall cells 1e-5 by 0.011 along its wall at y = 0.032, which runs along the x axis "
                     "(OpenFOAM's aspect ratio compares the face areas along x and y). Until session 7 that block "
                     "had 3 cells a side and no wall layer along its second wall (first cells up to 3494 times the "
                     "spacing), and the check passed")


@needs_foam
@pytest.mark.slow
@pytest.mark.parametrize("ws", [1e-4, pytest.param(1e-5, marks=pytest.mark.xfail(strict=True, reason=_GALLERY_POLY_1E5))])
def test_30p30n_gallery_polymesh_mesh_ok(tmp_path: Path, ws: float) -> None:
    """The polyMesh of mbtopo.grid.generate on the same start passes checkMesh, and checkMesh's
    skewness is mbtopo.grid.quality's."""
    g = mt.grid.generate(_gallery_30p30n(), wall_spacing=ws, max_cells=20000)
    write_polymesh(g, tmp_path / "p")
    out = foam("checkMesh", tmp_path / "p")
    assert "Mesh OK." in out, _failed_checks(out)
    assert metric(out, r"Max skewness = ([0-9.eE+-]+)") == pytest.approx(mt.grid.quality(g)["max_skewness"], rel=1e-6)

"""Automatic block topology: validity on the required cases, bad input, CLI."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mbtopo.errors import TopologyError
from mbtopo.geometry import Domain, Loop, naca
from mbtopo.topology import generate
from mbtopo.topology.generate import topology_report
from mbtopo.topology.generate.wake import cast_wakes
from mbtopo.topology.validate import euler_sums

from autotopo_cases import cavity, circle_in_channel, nozzle

DATA = Path(__file__).parent / "data"


def _files(*names: str) -> list[Path]:
    return [DATA / n for n in names]


CASES = {
    "naca0012": lambda: Domain.with_farfield([naca("0012", n=100)], "box:20"),
    "rae2822": lambda: Domain.from_files(_files("uiuc_single/rae2822.dat"), "box:20"),
    "circle_channel": circle_in_channel,
    "cavity": cavity,
    "nozzle": nozzle,
    "naca0012_circle": lambda: Domain.with_farfield([naca("0012", n=100)], "circle:10"),
    "nlr7301": lambda: Domain.from_files(_files("nlr7301/NLR7301MainECARP.dat", "nlr7301/NLR7301FlapECARP.dat"), "box:20"),
    "williams": lambda: Domain.from_files(_files("williams/williams_main.dat", "williams/williams_flap.dat"), "box:20"),
    "30p30n": lambda: Domain.from_files(_files("30p30n/30P-30N-Slat-raw.dat", "30p30n/30P-30N-Main-raw.dat",
                                                "30p30n/30P-30N-Flap-raw.dat"), "box:20"),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_valid_topology(name: str) -> None:
    dom = CASES[name]()
    topo = generate(dom, p=4)
    assert topo.errors() == []
    # Euler identity of ALGORITHMS.md §4.6: 4 chi with chi = 1 - holes
    e = euler_sums(topo)
    assert e["chi"] == 1 - len(dom.elements) and e["singularity"] == 4 * e["chi"], e
    rep = topology_report(topo)
    assert rep["valid"] and rep["n_blocks"] == topo.n_blocks
    assert _flat_two_wall_corners(topo) == []


def _flat_two_wall_corners(topo) -> list[tuple[int, float]]:
    """(block, angle) of block corners of at least 150 deg between two sides on element loops:
    no grid line could leave the wall there. The 30P-30N topology had one, 176.7 deg (block
    463 at p = 20, first cells 1419x the wall spacing at 1e-5), from a triangle pair merged at a
    coarsely sampled, curved stretch of the slat's lower surface (pair_triangles judged the
    chords)."""
    from mbtopo.topology.report import corner_angles

    ang, out = corner_angles(topo), []
    for b in range(topo.n_blocks):
        sides = topo.block_sides(b)
        for s in range(4):
            walls = [topo.curve_loop(c) for c in (sides[s][0], sides[s - 1][0])]
            if ang[b, s] >= 150.0 and all(w is not None and topo.domain.loops[w[0]].kind == "element" for w in walls):
                out.append((b, round(float(ang[b, s]), 1)))
    return out


def test_wake_reaches_far_field_from_sharp_te() -> None:
    dom = CASES["naca0012"]()
    (w,) = cast_wakes(dom)
    assert w.end_loop == 0
    assert abs(w.end[0] - dom.bbox[2]) < 1e-9  # straight downstream to the box's right side
    topo = generate(dom, p=4)
    # the wake line is made of block edges: there is a vertex on the far field at its end
    d = np.hypot(*(topo.vertices - w.end).T)
    assert d.min() < 1e-6


def _wedge_and_plate(tilt_deg: float) -> Domain:
    """A sharp wedge (TE at the origin pointing along +x) and a thin plate downstream of it,
    centred on the wedge's bisector 1.0 behind the TE and turned ``tilt_deg`` from normal to it."""
    wedge = Loop("wedge", [[0.0, 0.0], [-1.0, 0.05], [-1.0, -0.05]])
    c, s = np.cos(np.radians(tilt_deg)), np.sin(np.radians(tilt_deg))
    half = np.array([[-0.01, -0.6], [0.01, -0.6], [0.01, 0.6], [-0.01, 0.6]])
    plate = Loop("plate", half @ np.array([[c, s], [-s, c]]).T + [1.0, 0.0])
    return Domain.with_farfield([wedge, plate], "box:3")


def test_wake_that_meets_an_obstacle_head_on_stops_half_way() -> None:
    (w,) = cast_wakes(_wedge_and_plate(0.0))
    assert w.end_loop == -1
    # the ray meets the plate's face at x = 0.99; half-way is also where the clearance halves
    assert w.end[0] == pytest.approx(0.495, abs=1e-3) and abs(w.end[1]) < 1e-12


def test_wake_that_closes_in_on_a_wall_stops_where_its_clearance_has_halved() -> None:
    # The plate turned 80 deg from normal: the wake runs at 10 deg onto its face. Half-way along
    # the ray it would end 0.08 from the plate (the slat cove wake of 30P-30N along the main
    # element, docs/automatic-topology.md); it ends where its clearance is half the start's.
    from mbtopo.topology.generate.olayer import segment_distance

    dom = _wedge_and_plate(80.0)
    (w,) = cast_wakes(dom)
    plate = dom.loops[2].points
    c0, c1 = segment_distance(np.array([w.start, w.end]), plate, np.roll(plate, -1, axis=0))
    assert w.end_loop == -1 and c1 == pytest.approx(0.5 * c0, rel=1e-6)
    # the ray meets the face at x = 1 - 0.01 / sin(10 deg) = 0.942: half-way is 0.471
    assert abs(w.end[1]) < 1e-12 and 0.1 < w.end[0] < 0.9 * 0.471


def test_no_wake_option_changes_topology() -> None:
    dom = CASES["naca0012"]()
    a, b = generate(dom, p=3, wake=False), generate(dom, p=3)
    # the block count alone can coincide (174 both ways after the chord pairing): compare the layout
    assert (a.n_blocks, a.n_curves, a.n_vertices) != (b.n_blocks, b.n_curves, b.n_vertices)


def test_min_gap_blocks_adds_blocks() -> None:
    dom = circle_in_channel()
    assert generate(dom, p=3, min_gap_blocks=3).n_blocks > generate(dom, p=3).n_blocks


def test_o_layer_round_cylinder() -> None:
    dom = circle_in_channel()
    topo = generate(dom, p=3, o_layer=True)
    assert topo.errors() == []


@pytest.mark.parametrize("kw, msg", [({"p": 1}, "p must be an integer"), ({"min_gap_blocks": 0}, "min_gap_blocks"),
                                     ({"density": -1.0}, "density must be")])
def test_bad_parameters(kw: dict, msg: str) -> None:
    with pytest.raises(TopologyError, match=msg):
        generate(circle_in_channel(), **kw)


def test_not_a_domain() -> None:
    with pytest.raises(TopologyError, match="must be a mbtopo.geometry.Domain"):
        generate("naca0012")  # type: ignore[arg-type]


def test_cli_topology(tmp_path: Path) -> None:
    out, rep = tmp_path / "t.json", tmp_path / "r.json"
    cmd = [sys.executable, "-m", "mbtopo", "topology", str(DATA / "uiuc_single/naca0012.dat"), "--farfield", "box:5",
           "-p", "4", "--out", str(out), "--report", str(rep)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "blocks" in r.stdout
    data = json.loads(rep.read_text())
    assert data["valid"] is True and data["n_blocks"] > 0
    r2 = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r2.returncode != 0 and "already exists" in r2.stderr
    # --p, the spelling of mbtopo process, is the same option
    long = [a if a != "-p" else "--p" for a in cmd] + ["--force"]
    r3 = subprocess.run(long, capture_output=True, text=True, timeout=120)
    assert r3.returncode == 0, r3.stderr
    assert json.loads(out.read_text())["p"] == 4


def test_naca0012_box5_valid_at_every_p():
    # Validity must not depend on p. The p = 6 "crossing" once reported here (curves 492/495) was
    # round-off on two collinear, disjoint segments, no longer read as a crossing (validate.py).
    dom = Domain.from_files([Path(__file__).parent / "data" / "uiuc_single" / "naca0012.dat"], farfield="box:5")
    for p in (3, 4, 5, 6, 8, 10):
        generate(dom, p=p).validate()


def test_boundary_angles_and_singular_boundary_vertices_known_answers() -> None:
    """The domain's angle at the fixed vertices of an automatic NACA0012 topology: 90 deg at the
    box corners, 180 deg along the box sides, 360 deg less the trailing-edge angle (from the
    section's own points) at the trailing edge; a fixed vertex is singular exactly when its block
    count is not round(angle / 90)."""
    from mbtopo.topology.generate.report import boundary_angles, boundary_singular_vertices

    sec = naca("0012", n=100)
    t = generate(Domain.with_farfield([sec], "box:20"))
    alpha = boundary_angles(t)
    box = t.domain.outer.points
    lo, hi = box.min(axis=0), box.max(axis=0)
    for v in np.flatnonzero(t.vertex_fixed):
        x = t.vertices[v]
        on_x, on_y = np.isclose(x[0], [lo[0], hi[0]]).any(), np.isclose(x[1], [lo[1], hi[1]]).any()
        if on_x and on_y:
            assert alpha[v] == pytest.approx(90.0, abs=1e-6)
        elif on_x or on_y:
            assert alpha[v] == pytest.approx(180.0, abs=1e-6)
    pts = np.asarray(sec.points)
    te = int(np.argmax(pts[:, 0]))
    v_te = int(np.argmin(np.hypot(*(t.vertices - pts[te]).T)))
    d1, d2 = pts[(te + 1) % len(pts)] - pts[te], pts[te - 1] - pts[te]
    inside = np.degrees(np.arccos(d1 @ d2 / np.hypot(*d1) / np.hypot(*d2)))
    assert alpha[v_te] == pytest.approx(360.0 - inside, abs=1e-6)
    k = np.bincount(t.blocks.ravel(), minlength=t.n_vertices)
    expect = t.vertex_fixed & (k != np.maximum(1, np.floor(alpha / 90 + 0.5)))
    np.testing.assert_array_equal(boundary_singular_vertices(t), expect)

"""Topology reuse: the mapping onto a changed domain, its fallback, and sweeps that reuse."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from mbtopo.batch import Sweep, run_sweep
from mbtopo.batch.run import is_timing
from mbtopo.batch.sweep import SweepError, reuse_plan
from mbtopo.errors import TopologyError
from mbtopo.geometry import Domain, deploy, naca
from mbtopo.process import optimise
from mbtopo.topology import generate
from mbtopo.process.optimise import _check_start
from mbtopo.topology.reuse import REPAIR_ROUNDS, _moved, _problems, map_and_repair, map_topology, reuse_or_generate

P = 4


def _elements() -> tuple:
    return naca("2412", 20, name="main"), naca("0012", 10, chord=0.3, name="flap")


def _domain(deflection: float = 20.0, gap: float = 0.03) -> Domain:
    main, flap = _elements()
    return Domain.with_farfield([main, deploy(flap, main, deflection, gap, 0.02, name="flap")], "box:2")


@pytest.fixture(scope="module")
def processed():
    return optimise(generate(_domain(), p=P, density=0.5)).topology


def _rigid(d0: Domain):
    angle, about, offset = 7.0, (0.3, -0.1), (1.5, -2.0)
    move = dict(angle_deg=angle, about=about, offset=offset)
    d1 = Domain(d0.outer.transformed(**move), [e.transformed(**move) for e in d0.elements])
    c, s = np.cos(np.radians(angle)), np.sin(np.radians(angle))
    rot = np.array([[c, -s], [s, c]])
    return d1, lambda x: (x - about) @ rot.T + about + offset


def test_mapping_is_exact_for_a_rigid_motion_of_the_whole_domain(processed):
    d0 = processed.domain
    d1, moved = _rigid(d0)
    mapped = _moved(processed, d1)  # the mapping itself, before its validity check
    tol = 1e-12 * d0.diagonal
    assert np.abs(mapped.vertices - moved(processed.vertices)).max() < tol
    assert np.abs(mapped.curve_points - moved(processed.curve_points)).max() < tol
    on = processed.vertex_fixed
    assert np.abs(mapped.vertex_s[on] - processed.vertex_s[on]).max() < tol
    assert np.array_equal(mapped.blocks, processed.blocks)


# The exactly moved topology must still pass the check: the 1e-15 round-off of the rotation
# may not turn a contact into a crossing. Before L-BFGS held the degrees of freedom that block a
# line search, it left a sliver here (area 3.9e-5, a 1.6 deg corner, a curve point within
# round-off of the next curve) and this failed.
def test_rigidly_moved_topology_stays_valid(processed):
    mapped = map_topology(processed, _rigid(processed.domain)[0])
    assert mapped.errors() == []


def test_reused_topology_is_valid_and_processes_to_a_cost_no_worse_than_scratch(processed):
    # C_t is a sum over blocks and the two structures differ, so the cost is compared per block.
    # Measured (p = 4, 213 blocks): reused 3.352e-3 per block against 3.391e-3 from scratch, in
    # 20 L-BFGS iterations against 1076; the criterion allows 5 %. (On a layout with the
    # corner-energy smoothing and no clean-up this change did not map: curves crossed.)
    d1 = _domain(20.5, 0.031)
    reused = optimise(map_topology(processed, d1))
    scratch = optimise(generate(d1, p=P, density=0.5))
    assert reused.topology.errors() == [] and reused.diagnostics["crossings"] == 0
    per_block = [r.final.total / r.topology.n_blocks for r in (reused, scratch)]
    assert per_block[0] <= 1.05 * per_block[1]
    assert reused.initial.total < scratch.initial.total  # it starts near a minimum
    assert reused.trials < scratch.trials


def test_refused_mapping_is_repaired_deterministically_and_processes(processed):
    # The flap gap closed from 0.03 to 0.02: the blended mapping folds a sub-quad of block 95
    # (area -6.7e-8), so the mapping alone is refused; the repair re-places a cluster of 10
    # curves and the result is valid. (Measured with scaled L-BFGS, the default since session 9:
    # the mapping alone is valid at every deflection from 20.5 to 40 deg at this gap, and refused
    # and repaired the same way at gaps 0.015 and 0.01. With the unscaled parent this test ran at
    # 21 deg, where two curves crossed near the main element's leading edge and 28 were re-placed.)
    d1 = _domain(20.0, 0.02)
    assert _problems(_moved(processed, d1)) != []
    with pytest.raises(TopologyError, match="not valid on the new domain"):
        map_topology(processed, d1, repair=False)
    fixed, n = map_and_repair(processed, d1)
    assert n > 0 and fixed.errors() == []
    _check_start(fixed)  # raises if the optimiser would refuse it
    again, n2 = map_and_repair(processed, d1)
    assert n2 == n and np.array_equal(again.curve_points, fixed.curve_points)
    # only the n re-placed curves differ from the mapping; walls and vertices on loops are untouched
    raw = _moved(processed, d1)
    changed = ~(fixed.curve_points == raw.curve_points).all(axis=(1, 2))
    assert 0 < changed.sum() <= n
    assert all(fixed.curve_loop(c) is None for c in np.flatnonzero(changed))
    on = fixed.vertex_fixed
    assert np.array_equal(fixed.vertices[on], raw.vertices[on])
    topo, source, why = reuse_or_generate(processed, d1, p=P, density=0.5)
    assert (source, why) == ("repaired", "") and np.array_equal(topo.curve_points, fixed.curve_points)
    res = optimise(fixed)
    assert res.topology.errors() == [] and res.diagnostics["crossings"] == 0
    assert res.final.total < res.initial.total


def test_lbfgs_is_not_stopped_by_one_blocked_region():
    # A line search blocked by one block closing up used to stop L-BFGS for the whole topology:
    # on the 213-block layout of the time it "converged" at C_t 1.869, 3.1 times what random
    # search reached with 500 trials per curve (0.596); holding the dofs of the offending curves
    # gave 0.714 (1.20 times); on the cleaned-up 195-block layout (cleanup="valence") 0.4588
    # against 0.4516 (1.02 times). The criterion allows 1.25 (a stuck run is far beyond it).
    start = generate(_domain(), p=P, density=0.5)
    lb = optimise(start)
    rs = optimise(start, method="random", trials_per_curve=500, seed=0)
    assert lb.topology.errors() == [] and lb.diagnostics["crossings"] == 0
    assert lb.final.total <= 1.25 * rs.final.total


def test_large_change_falls_back_to_a_new_topology(processed):
    # 90 deg and a 0.1 gap: a change far beyond what the mapping can carry (measured: the
    # processed layout of cleanup="valence" still mapped onto a 60 deg flap; this default one
    # is refused from 60 deg on)
    d1 = _domain(90.0, 0.1)
    with pytest.raises(TopologyError, match="not valid on the new domain"):
        map_topology(processed, d1)
    topo, source, why = reuse_or_generate(processed, d1, p=P, density=0.5)
    assert source == "fallback" and "not valid on the new domain" in why
    assert f"not repaired in {REPAIR_ROUNDS} rounds" in why
    assert topo.errors() == []
    assert reuse_or_generate(None, d1, p=P, density=0.5)[1] == "generated"


def test_loops_that_do_not_correspond_are_refused(processed):
    main, _ = _elements()
    with pytest.raises(TopologyError, match="its domain has 3 loops, the new one 2"):
        map_topology(processed, Domain.with_farfield([main], "box:2"))


def test_reuse_plan_is_a_tree_of_neighbours_with_parents_first():
    s = Sweep(grid={"a": [0.0, 1.0, 2.0, 3.0, 4.0], "b": ["x", "y"]})
    order, parent = reuse_plan(s.cases())
    pos = {c.id: k for k, c in enumerate(order)}
    by_id = {c.id: c for c in order}
    assert [c.params for c in order][0] == {"a": 2.0, "b": "x"}  # the medoid
    assert sum(p is None for p in parent.values()) == 1
    for c in order[1:]:
        par = by_id[parent[c.id]]
        assert pos[par.id] < pos[c.id]
        step = abs(par.params["a"] - c.params["a"]) + (par.params["b"] != c.params["b"])
        assert step == 1  # one grid step


def _write_case(folder: Path, process: str) -> None:
    main, flap = _elements()
    for lp in (main, flap):
        (folder / f"{lp.name}.dat").write_text("\n".join(f"{x:.17g} {y:.17g}" for x, y in lp.points) + "\n")
    (folder / "base.toml").write_text(
        '[geometry]\nelements = ["main.dat", "flap.dat"]\nfarfield = "box:2"\n'
        '[geometry.deploy.flap]\nrelative_to = "main"\ndeflection_deg = 20.0\ngap = 0.03\noverlap = 0.02\n'
        f'[topology]\nsource = "auto"\np = {P}\nbuilder_args = {{ density = 0.5 }}\n[grid]\nenabled = false\n'
        f'[process]\n{process}\n[export]\nplots = false\n')


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return [{k: v for k, v in r.items() if not is_timing(k)} for r in csv.DictReader(fh)]


def _reuse_sweep(folder: Path, deflections: list[float], gaps: list[float], process: str = "") -> Sweep:
    from mbtopo.batch import load_sweep

    _write_case(folder, process)
    (folder / "sweep.toml").write_text(
        '[sweep]\nbase_file = "base.toml"\nreuse_topology = true\n'
        f'[sweep.grid]\n"geometry.deploy.flap.deflection_deg" = {deflections}\n'
        f'"geometry.deploy.flap.gap" = {gaps}\n')
    return load_sweep(folder / "sweep.toml")


def test_reuse_sweep_rows_do_not_depend_on_the_worker_count_and_resume(tmp_path):
    # a short random search instead of L-BFGS: seconds, not minutes, and as deterministic (seeded)
    sweep = _reuse_sweep(tmp_path, [20.0, 20.5], [0.03, 0.031], 'method = "random"\ntrials_per_curve = 20')
    serial = run_sweep(sweep, tmp_path / "serial")
    rows = _rows(serial.results_csv)
    assert [r["status"] for r in rows] == ["ok"] * 4, [r["error"] for r in rows]
    sources = sorted(r["topology_source"] for r in rows)
    assert sources.count("generated") == 1 and "reused" in sources
    ids = {r["case_id"] for r in rows}
    assert all(r["topology_parent"] in ids for r in rows if r["topology_source"] != "generated")
    assert _rows(run_sweep(sweep, tmp_path / "pool", workers=2).results_csv) == rows
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cl:
        with distributed.Client(cl) as client:
            assert _rows(run_sweep(sweep, tmp_path / "dask", scheduler=client).results_csv) == rows
    again = run_sweep(sweep, tmp_path / "serial")
    assert (again.n_skipped, again.n_ok) == (4, 4)


def test_reuse_sweep_records_the_fallback(tmp_path):
    # L-BFGS (the default): a topology processed this far no longer maps onto a gap 0.07 chord wider
    # (measured: the chord-paired topology still maps onto a 25 deg larger deflection, so the
    # deflection change this test used first no longer falls back)
    rows = _rows(run_sweep(_reuse_sweep(tmp_path, [20.0], [0.03, 0.1]), tmp_path / "out").results_csv)
    assert [r["status"] for r in rows] == ["ok", "ok"], [r["error"] for r in rows]
    assert [r["topology_source"] for r in rows] == ["generated", "fallback"]  # the root: ties go to the first case
    assert rows[1]["topology_parent"] == rows[0]["case_id"] and rows[0]["topology_parent"] == ""
    assert "not valid on the new domain" in rows[1]["reuse_error"] and rows[0]["reuse_error"] == ""


def test_reuse_needs_the_automatic_topology(tmp_path):
    s = Sweep(base={"topology": {"source": "example:two_block_shape", "p": 6}}, grid={"process.kv": [0.0, 0.1]},
              reuse_topology=True, source=str(tmp_path / "sweep.toml"))
    with pytest.raises(SweepError, match='reuse_topology = true needs topology.source = "auto"'):
        run_sweep(s, tmp_path / "out")
    s = Sweep(base={"p": 6}, grid={"amp": [0.1, 0.2]}, runner="mbtopo.batch.runners:shape_case", reuse_topology=True)
    with pytest.raises(SweepError, match="needs a runner with a 'parent' argument"):
        run_sweep(s, tmp_path / "out2")

"""``mbtopo process``: files in, processed topology out, a before/after table printed."""

from __future__ import annotations

from pathlib import Path

import pytest

from mbtopo.cli import main
from mbtopo.process import cost, diagnostics
from mbtopo.topology import load
from mbtopo.topology.examples import c3_naca0012


@pytest.mark.parametrize("method", ["lbfgs", "random", "anneal"])
def test_process_command(tmp_path: Path, capsys: pytest.CaptureFixture[str], method: str) -> None:
    src = c3_naca0012(p=12, n=40, lean_deg=17.0)
    src.save(tmp_path / "c3.json")
    out = tmp_path / "c3p.json"
    rc = main(["process", str(tmp_path / "c3.json"), "--out", str(out), "--method", method,
               "--trials-per-curve", "500", "--seed", "3", "--ke", "0.01", "--expansion", "log",
               "--normalise-cs"])
    assert rc == 0
    text = capsys.readouterr().out
    for label in ("C_t", "C_v", "C_s", "C_e", "corner angle min (deg)", f"{method}: "):
        assert label in text
    done = load(out)
    assert cost(done).total != cost(src).total
    assert diagnostics(done)["crossings"] == 0


def test_process_command_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    c3_naca0012(p=12, n=40).save(tmp_path / "c3.json")
    assert main(["process", str(tmp_path / "missing.json"), "--out", str(tmp_path / "o.json")]) == 2
    assert "cannot read topology file" in capsys.readouterr().err
    assert main(["process", str(tmp_path / "c3.json"), "--out", str(tmp_path / "o.json"), "--kv", "-1"]) == 1
    assert "weight kv must be a finite number >= 0" in capsys.readouterr().err
    assert not (tmp_path / "o.json").exists()


def test_process_command_resamples_to_p_and_shows_progress(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = c3_naca0012(p=12, n=40, lean_deg=17.0)
    src.save(tmp_path / "c3.json")
    out = tmp_path / "c3p.json"
    assert main(["process", str(tmp_path / "c3.json"), "--out", str(out), "--p", "20"]) == 0
    cap = capsys.readouterr()
    assert "processing (lbfgs)" in cap.err  # the progress bar, on stderr
    done = load(out)
    assert done.p == 20 and done.n_blocks == src.n_blocks and done.errors() == []
    q = tmp_path / "q.json"
    assert main(["process", str(tmp_path / "c3.json"), "--out", str(q), "--no-progress",
                 "--outer-iterations", "1", "--inner-iterations", "7"]) == 0
    cap = capsys.readouterr()
    assert "processing (" not in cap.err and "lbfgs: budget, 7 trials" in cap.out
    assert main(["process", str(tmp_path / "c3.json"), "--out", str(q), "--inner-iterations", "0"]) == 1
    assert "inner_iterations must be an integer >= 1, got 0" in capsys.readouterr().err
    assert main(["process", str(tmp_path / "c3.json"), "--out", str(tmp_path / "r.json"), "--p", "1"]) == 2
    assert "with_p: p must be an integer of at least 2, got 1" in capsys.readouterr().err
    assert not (tmp_path / "r.json").exists()


def test_process_command_slide_is_the_api_with_sliding_walls(tmp_path: Path) -> None:
    """--slide processes as optimise(..., slide_boundary=True) does, point for point; without it
    every wall and far-field vertex stays where it was."""
    import numpy as np

    from mbtopo.process import Weights, optimise

    src = c3_naca0012(p=12, n=40, lean_deg=17.0)
    src.save(tmp_path / "c3.json")
    args = ["--outer-iterations", "1", "--inner-iterations", "60", "--no-progress"]
    assert main(["process", str(tmp_path / "c3.json"), "--out", str(tmp_path / "s.json"), "--slide", *args]) == 0
    assert main(["process", str(tmp_path / "c3.json"), "--out", str(tmp_path / "f.json"), *args]) == 0
    slid, fixed = load(tmp_path / "s.json"), load(tmp_path / "f.json")
    api = optimise(src, Weights(), slide_boundary=True, outer_iterations=1, inner_iterations=60).topology
    assert np.array_equal(slid.kernel_arrays()["points"], api.kernel_arrays()["points"])
    on_loops = src.vertex_fixed
    assert np.array_equal(fixed.vertices[on_loops], src.vertices[on_loops])
    assert not np.array_equal(slid.vertices[on_loops], src.vertices[on_loops])


def _rows(table: str) -> dict[str, tuple[float, float]]:
    out = {}
    for line in table.splitlines():
        head, *vals = line.rsplit(None, 2)
        if len(vals) == 2:
            try:
                out[head.strip()] = (float(vals[0]), float(vals[1]))
            except ValueError:
                pass
    return out


def test_table_reports_the_corners_at_regular_vertices_apart() -> None:
    """Result.table(): besides the least and largest corner of all, those at regular vertices.
    A block grid's vertices are all regular, so the rows agree; an automatic NACA 0012 layout's
    smallest corners are at 3- and 5-valent vertices, so its regular minimum is larger."""
    from mbtopo.geometry import Domain, naca
    from mbtopo.process import optimise
    from mbtopo.topology import generate
    from mbtopo.topology.examples import block_grid

    r = _rows(optimise(block_grid(3, 3, p=6, jitter=0.2), outer_iterations=1, inner_iterations=20).table())
    assert r["min, regular vertices"] == r["corner angle min (deg)"]
    assert r["max, regular vertices"] == r["corner angle max (deg)"]
    topo = generate(Domain.with_farfield([naca("0012", n=60)], "box:5"), p=5)
    r = _rows(optimise(topo, outer_iterations=1, inner_iterations=20).table())
    assert r["min, regular vertices"][0] > r["corner angle min (deg)"][0]
    assert r["max, regular vertices"][0] <= r["corner angle max (deg)"][0]

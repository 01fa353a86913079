"""Topology JSON: exact round trips, the shipped schema, malformed files named by field."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from mbtopo.errors import TopologyError
from mbtopo.topology import Topology, examples, load, save
from mbtopo.topology.jsonio import dumps, schema, to_dict

CASES = {
    "two_block": lambda: examples.two_block_shape(p=10),
    "o8": lambda: examples.o8_naca0012(p=20, n=50),
    "c3": lambda: examples.c3_naca0012(p=40, lean_deg=17.0),
    "grid": lambda: examples.block_grid(3, 2, p=6, jitter=0.3),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_round_trip_is_exact(name: str, tmp_path: Path) -> None:
    t = CASES[name]()
    f = save(t, tmp_path / f"{name}.json")
    back = load(f)
    assert back == t
    assert np.array_equal(back.curve_points, t.curve_points)
    first = f.read_bytes()
    save(back, f)
    assert f.read_bytes() == first
    assert back.errors() == t.errors() == []


def test_round_trip_after_moving_free_points(tmp_path: Path) -> None:
    t = examples.block_grid(2, 2, p=5)
    pts = t.kernel_arrays()["points"]
    inner = [c for c in range(t.n_curves) if t.curve_kind(c) == "interior"]
    pts[inner, 1:-1] += np.random.default_rng(3).normal(scale=1e-3, size=pts[inner, 1:-1].shape)
    moved = t.with_points(pts)
    assert load(save(moved, tmp_path / "m.json")) == moved


@pytest.mark.parametrize("name", sorted(CASES))
def test_saved_files_validate_against_the_schema(name: str, tmp_path: Path) -> None:
    f = save(CASES[name](), tmp_path / "t.json")
    jsonschema.Draft202012Validator.check_schema(schema())
    jsonschema.validate(json.loads(f.read_text()), schema(), cls=jsonschema.Draft202012Validator)


def test_schema_rejects_what_the_loader_rejects() -> None:
    d = to_dict(examples.two_block_shape(p=4))
    d["blocks"][0]["sides"][0] = [0, 2]
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(d, schema(), cls=jsonschema.Draft202012Validator)


def test_file_ends_with_newline_and_is_valid_json() -> None:
    text = dumps(examples.c3_naca0012(p=5, n=20))
    assert text.endswith("}\n")
    assert json.loads(text)["format"] == "mbtopo-topology"


def _broken(tmp_path: Path, edit) -> Path:
    d = to_dict(examples.c3_naca0012(p=5, n=20))
    edit(d)
    f = tmp_path / "broken.json"
    f.write_text(json.dumps(d))
    return f


def _set(path: list, value):
    def edit(d):
        for k in path[:-1]:
            d = d[k]
        d[path[-1]] = value
    return edit


def _delete(path: list):
    def edit(d):
        for k in path[:-1]:
            d = d[k]
        del d[path[-1]]
    return edit


@pytest.mark.parametrize(("edit", "match"), [
    (_set(["format"], "other"), r"field 'format': expected 'mbtopo-topology', got 'other'"),
    (_set(["version"], 2), r"field 'version': version 2 is not supported"),
    (_delete(["p"]), r"field 'p': missing"),
    (_set(["p"], "40"), r"field 'p': expected an integer, got '40'"),
    (_delete(["domain"]), r"field 'domain': missing"),
    (_set(["domain", "loops"], []), r"field 'domain.loops': must not be empty"),
    (_set(["domain", "loops", 0, "kind"], "element"), r"field 'domain.loops\[0\].kind': got 'element'"),
    (_set(["domain", "loops", 1, "points", 3], [1.0]), r"field 'domain.loops\[1\].points\[3\]': expected 2 items"),
    (_set(["domain", "loops", 1, "points", 3, 0], "x"), r"field 'domain.loops\[1\].points\[3\]\[0\]': expected a number"),
    (_set(["domain", "loops", 1, "points"], [[0, 0], [1, 0]]), r"field 'domain.loops\[1\]': loop 'naca0012': "),
    (_set(["vertices", 2, "xy"], [1, 2, 3]), r"field 'vertices\[2\].xy': expected 2 items, got 3"),
    (_set(["vertices", 2, "fixed"], False), r"field 'vertices\[2\].fixed': got False"),
    (_set(["vertices", 2, "s"], None), r"field 'vertices\[2\]': 'loop' and 's' must both be null"),
    (_delete(["curves", 4, "points"]), r"field 'curves\[4\].points': missing"),
    (_set(["curves", 4, "points"], [[0, 0]] * 3), r"field 'curves\[4\].points': expected p = 5 points, got 3"),
    (_set(["curves", 1, "kind"], "exterior"), r"field 'curves\[1\].kind': got 'exterior' with loop None"),
    (_set(["curves", 1, "s"], [0.0, 1.0]), r"field 'curves\[1\].s': must be null for an interior curve"),
    (_set(["curves", 1, "ends"], [0, True]), r"field 'curves\[1\].ends\[1\]': expected an integer, got True"),
    (_set(["blocks", 1, "corners"], [0, 1, 2]), r"field 'blocks\[1\].corners': expected 4 items, got 3"),
    (_set(["blocks", 1, "sides", 2], 7), r"field 'blocks\[1\].sides\[2\]': expected a list, got int"),
    (_set(["blocks", 0, "corners", 3], 9), r"block 0: corner 3 is vertex 9, out of range 0..5"),
    (_set(["blocks", 0, "sides", 0, 1], 1), r"block 0 side 0 uses exterior curve 0 reversed"),
    (_set(["blocks", 1, "sides", 0, 1], 1), r"block 1 side 0 \(vertices 0 -> 4\) uses curve 4, which joins "
                                            r"vertices 0 -> 4 \(reversed\)"),
    (_set(["vertices", 3, "s"], 1e9), r"vertex 3: arclength 1000000000.0 is not in \[0, 40.0\) of loop 'farfield'"),
    (_set(["vertices", 3, "xy"], [5.5, 4.0]), r"vertex 3: lies 1 from its loop 'farfield' at arclength 20.0"),
    (_set(["curves", 2, "points", 0], [0.0, 0.0]), r"curve 2: end points differ from the coordinates"),
    (_set(["curves", 2, "s", 0], 0.5), r"exterior curve 2: parameter 0.5 differs from vertex 1's arclength"),
])
def test_malformed_files_name_the_field(tmp_path: Path, edit, match: str) -> None:
    f = _broken(tmp_path, edit)
    with pytest.raises(TopologyError, match=match) as info:
        load(f)
    assert str(f) in str(info.value)


def test_unreadable_and_not_json(tmp_path: Path) -> None:
    with pytest.raises(TopologyError, match=r"missing.json: cannot read topology file \(No such file"):
        load(tmp_path / "missing.json")
    f = tmp_path / "bad.json"
    f.write_text('{"format": "mbtopo-topology",\n  "version": 1,,}')
    with pytest.raises(TopologyError, match=r"bad.json:2:16: not valid JSON"):
        load(f)
    f.write_text("[]")
    with pytest.raises(TopologyError, match=r"the top level must be a JSON object, got list"):
        load(f)
    f.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(TopologyError, match=r"cannot read topology file"):
        load(f)


def test_save_is_atomic_and_reports_bad_folders(tmp_path: Path) -> None:
    from mbtopo.errors import ExportError

    t = examples.two_block_shape(p=4)
    with pytest.raises(ExportError, match=r"does not exist"):
        save(t, tmp_path / "nope" / "t.json")
    f = save(t, tmp_path / "t.json")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.json"]
    assert isinstance(load(f), Topology)


def _leaves(obj, path=()):
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _leaves(v, (*path, k))
    elif isinstance(obj, list) and obj:
        for i, v in enumerate(obj):
            yield from _leaves(v, (*path, i))
    yield path


@pytest.mark.parametrize("seed", [0, 1, *(pytest.param(s, marks=pytest.mark.slow) for s in range(2, 12))])
def test_random_corruptions_raise_topology_error_only(tmp_path: Path, seed: int) -> None:
    from mbtopo.topology.report import check_report

    base = to_dict(examples.c3_naca0012(p=5, n=12))
    paths = list(_leaves(base))
    junk = [None, "x", -1, 0, 7, 1e308, -0.5, 2.5, [], {}, True, [1, 2], [[0.0, 0.0]]]
    rng = np.random.default_rng(seed)
    outcomes = {"loaded": 0, "rejected": 0}
    for _ in range(150):
        d = json.loads(json.dumps(base))
        path = paths[int(rng.integers(len(paths)))]
        if not path:
            continue
        target = d
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = junk[int(rng.integers(len(junk)))]
        f = tmp_path / "c.json"
        f.write_text(json.dumps(d))
        try:
            t = load(f)
        except TopologyError:
            outcomes["rejected"] += 1
            continue
        outcomes["loaded"] += 1
        rep = check_report(t)  # must not raise, valid or not
        assert isinstance(rep["valid"], bool)
    assert outcomes["rejected"] > 50

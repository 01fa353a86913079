"""Aerofoil file readers: every vendored file loads, formats are detected from content."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mbtopo.geometry import naca, parse_airfoil, read_airfoil, trailing_edge

DATA = Path(__file__).parent / "data"
REAL = sorted(p for d in ("30p30n", "nlr7301", "williams", "uiuc_single") for p in (DATA / d).glob("*.dat"))

# Files whose trailing edge is blunt (two base corners), found by reading each file's first and
# last points (a blunt base joins two distinct trailing-edge points; in the Williams files the
# first point is only the next upper-surface point after a sharp edge, 7e-4 away along it).
BLUNT = {"30P-30N-Flap-raw", "30P-30N-Flap-Normalized", "NLR7301FlapECARP", "NLR7301MainECARP", "ls417",
         "ls417mod", "naca0012", "naca23012", "naca4412", "nasasc2-0714", "nlr7301"}


def test_real_file_set_is_complete() -> None:
    assert len(REAL) == 22


@pytest.mark.parametrize("path", REAL, ids=lambda p: p.name)
def test_every_real_file_loads_with_its_trailing_edge_as_features(path: Path) -> None:
    lp = read_airfoil(path)
    assert lp.name == path.stem
    assert lp.kind == "element" and lp.is_clockwise
    assert lp.source == str(path)
    te = trailing_edge(lp)
    assert set(te.vertices) <= set(lp.features.tolist())
    assert te.blunt == (path.stem in BLUNT)
    assert np.degrees(-te.turn) > 150.0


@pytest.mark.parametrize("path", REAL, ids=lambda p: p.name)
def test_point_count_matches_the_coordinate_lines(path: Path) -> None:
    af = parse_airfoil(path)
    text = path.read_text().splitlines()
    numeric = [ln for ln in text if ln.strip() and not ln.lstrip().startswith("#")
               and len(ln.split()) >= 2 and all(_isnum(t) for t in ln.split())]
    assert len(af.points) == len(numeric)
    assert af.lines.tolist() == [k + 1 for k, ln in enumerate(text) if ln in numeric]


def _isnum(t: str) -> bool:
    try:
        float(t)
    except ValueError:
        return False
    return True


def test_formats_are_detected_from_content() -> None:
    assert parse_airfoil(DATA / "uiuc_single" / "naca0012.dat").format == "selig"  # says LEDNICER, is Selig
    sc2 = parse_airfoil(DATA / "uiuc_single" / "nasasc2-0714.dat")
    assert sc2.format == "selig" and len(sc2.header) == 3 and sc2.lines[0] == 4
    assert parse_airfoil(DATA / "30p30n" / "30P-30N-Main-raw.dat").format == "plain"
    w = parse_airfoil(DATA / "williams" / "williams_main.dat")
    assert w.format == "plain" and w.header == [] and len(w.points) == 61  # '#' lines are comments


def test_implicit_closure_of_30p30n_and_williams() -> None:
    flap = read_airfoil(DATA / "30p30n" / "30P-30N-Flap-raw.dat")
    assert len(flap) == 241  # 241 distinct points, the base segment closes the loop
    main = read_airfoil(DATA / "30p30n" / "30P-30N-Main-raw.dat")
    assert len(main) < 220  # the repeated closing point and collinear cove points are dropped


def test_raw_and_normalised_30p30n_differ_by_one_similarity() -> None:
    # The normalised files are the raw ones scaled and shifted; the same map for all three
    # elements, to the 16 printed digits: a check that nothing is lost or reordered in reading.
    maps = []
    for e in ("Slat", "Main", "Flap"):
        r = parse_airfoil(DATA / "30p30n" / f"30P-30N-{e}-raw.dat").points
        n = parse_airfoil(DATA / "30p30n" / f"30P-30N-{e}-Normalized.dat").points
        A = np.column_stack([r[:, 0], np.ones(len(r))])
        cx = np.linalg.lstsq(A, n[:, 0], rcond=None)[0]
        assert np.abs(A @ cx - n[:, 0]).max() < 1e-12
        assert np.allclose(n[:, 1], cx[0] * r[:, 1], atol=1e-12, rtol=0)
        maps.append(cx)
    assert np.allclose(maps[0], maps[1], atol=1e-12) and np.allclose(maps[0], maps[2], atol=1e-12)


def _write_lednicer(path: Path, lp_points: np.ndarray, blank: bool = True) -> None:
    """Split a Selig-ordered point list at its min-x point into LE->TE upper and lower surfaces."""
    k = int(np.argmin(lp_points[:, 0]))
    upper = lp_points[: k + 1][::-1]
    lower = lp_points[k:]
    sep = "\n" if blank else ""
    body = "\n".join(f"{x:.7f} {y:.7f}" for x, y in upper) + "\n" + sep
    body += "\n".join(f"{x:.7f} {y:.7f}" for x, y in lower) + "\n"
    path.write_text(f"TEST LEDNICER\n{len(upper)}. {len(lower)}.\n{sep}{body}")


@pytest.mark.parametrize("blank", [True, False])
def test_lednicer_reads_as_the_same_loop_as_selig(tmp_path: Path, blank: bool) -> None:
    selig = parse_airfoil(DATA / "uiuc_single" / "e387.dat")
    f = tmp_path / "e387_led.dat"
    _write_lednicer(f, selig.points, blank)
    af = parse_airfoil(f)
    assert af.format == "lednicer"
    a = read_airfoil(DATA / "uiuc_single" / "e387.dat")
    b = read_airfoil(f)
    # e387 has 5 decimals and the Lednicer copy 7, so the points are the same floats.
    assert len(a) == len(b)
    k = int(np.flatnonzero((b.points == a.points[0]).all(axis=1))[0])
    assert np.array_equal(np.roll(b.points, -k, axis=0), a.points)
    assert sorted(a.points[a.features].tolist()) == sorted(b.points[b.features].tolist())


def test_plain_columns_commas_comments_and_third_column(tmp_path: Path) -> None:
    lp = naca("4412", 40)
    f = tmp_path / "commas.csv"
    lines = ["# a comment line", "x, y, cp"] + [f"{float(x)!r}, {float(y)!r}, 0.5  # trailing comment" for x, y in lp.points]
    f.write_text("\n".join(lines) + "\n")
    got = read_airfoil(f, name="w")
    assert got.name == "w"
    assert np.array_equal(got.points, lp.points)
    assert got.features.tolist() == lp.features.tolist()


def test_reversed_file_gives_the_same_loop(tmp_path: Path) -> None:
    src = DATA / "nlr7301" / "NLR7301MainECARP.dat"
    lines = src.read_text().splitlines()
    rev = tmp_path / "NLR7301MainECARP.dat"
    rev.write_text("\n".join([lines[0]] + lines[1:][::-1]) + "\n")
    a, b = read_airfoil(src), read_airfoil(rev)
    # Same loop up to the start vertex: the same point set, the same cyclic order, same features.
    k = int(np.flatnonzero((b.points == a.points[0]).all(axis=1))[0])
    assert np.array_equal(np.roll(b.points, -k, axis=0), a.points)
    assert sorted(a.points[a.features].tolist()) == sorted(b.points[b.features].tolist())
    assert a.area == pytest.approx(b.area, rel=1e-14)


def test_shifted_start_vertex_gives_the_same_loop(tmp_path: Path) -> None:
    pts = parse_airfoil(DATA / "uiuc_single" / "rae2822.dat").points[:-1]  # drop the repeated TE
    f = tmp_path / "shift.dat"
    f.write_text("\n".join(f"{float(x)!r} {float(y)!r}" for x, y in np.roll(pts, 37, axis=0)) + "\n")
    a, b = read_airfoil(DATA / "uiuc_single" / "rae2822.dat"), read_airfoil(f)
    assert sorted(a.points.tolist()) == sorted(b.points.tolist())
    assert a.points[a.features].tolist() == b.points[b.features].tolist()


def test_numeric_looking_name_line_is_a_header(tmp_path: Path) -> None:
    f = tmp_path / "n.dat"
    f.write_text("0012\n" + "\n".join(f"{x} {y}" for x, y in naca("0012", 20).points) + "\n")
    af = parse_airfoil(f)
    assert af.header == ["0012"] and af.format == "selig"


# --- UIUC quirks (issue 5): each variant of the same e387 file reads as the same loop ----------

E387 = DATA / "uiuc_single" / "e387.dat"


def _e387_variant(tmp_path: Path, name: str, fmt, before: str = "", after: str = "") -> Path:
    """e387 rewritten with ``fmt(x, y)`` per point, ``before`` the points and ``after`` them."""
    af = parse_airfoil(E387)
    f = tmp_path / f"{name}.dat"
    f.write_text(af.header[0] + "\n" + before + "\n".join(fmt(float(x), float(y)) for x, y in af.points) + "\n" + after)
    return f


def _same_loop(f: Path) -> None:
    a, b = read_airfoil(E387), read_airfoil(f)
    assert np.array_equal(a.points, b.points)
    assert a.features.tolist() == b.features.tolist()


def test_trailing_notes_are_ignored(tmp_path: Path) -> None:
    notes = ["", "Didier Chevenard 9/11/14", "http://www.example.org/profil.html",
             "0.038 camber instead of 0.05", "\t\t1.35 avec 10 de volet", "", "modif 0.99993 -> 1.00000"]
    f = _e387_variant(tmp_path, "notes", lambda x, y: f"{x!r} {y!r}", after="\n".join(notes) + "\n")
    _same_loop(f)
    assert parse_airfoil(f).notes == [n.strip() for n in notes if n]


def test_trailing_notes_after_a_lednicer_file(tmp_path: Path) -> None:
    f = tmp_path / "led.dat"
    _write_lednicer(f, parse_airfoil(E387).points, True)
    f.write_text(f.read_text() + "\nSource: a magazine, 1987\n")
    af = parse_airfoil(f)
    assert af.format == "lednicer" and af.notes == ["Source: a magazine, 1987"]


def test_tabs_blank_lines_and_fortran_d_exponents(tmp_path: Path) -> None:
    # 0.0D0 style: the D exponent of Fortran double precision output; tabs between the columns.
    f = _e387_variant(tmp_path, "fortran", lambda x, y: f"\t{x:.15E}\t{y:.15E}".replace("E", "D"))
    _same_loop(f)
    g = _e387_variant(tmp_path, "blank", lambda x, y: f"{x!r} {y!r}\n")  # a blank line after each point
    _same_loop(g)


def test_repeated_closing_point_is_dropped(tmp_path: Path) -> None:
    af = parse_airfoil(E387)
    f = _e387_variant(tmp_path, "closed", lambda x, y: f"{x!r} {y!r}",
                      after=f"{float(af.points[0][0])!r} {float(af.points[0][1])!r}\n")
    assert len(parse_airfoil(f).points) == len(af.points) + 1
    _same_loop(f)


def test_four_numbers_directly_before_the_points_are_a_header(tmp_path: Path) -> None:
    # TASOPT files: a name line, then a line of 4 numbers (plot limits), then the points.
    f = _e387_variant(tmp_path, "tasopt", lambda x, y: f"{x!r} {y!r}", before="  -2.0  3.0  -2.5  3.5\n")
    _same_loop(f)
    assert parse_airfoil(f).header[1] == "-2.0  3.0  -2.5  3.5"

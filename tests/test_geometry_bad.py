"""The bad-input corpus: every case raises InvalidGeometryError naming the file and line, or the
loops and where they meet. One test per file of tests/data/bad (see its README)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from mbtopo.errors import InvalidGeometryError, MbtopoError
from mbtopo.geometry import Domain, Loop, read_airfoil

BAD = Path(__file__).parent / "data" / "bad"


def _f(name: str) -> str:
    return re.escape(str(BAD / name))


def test_error_class_is_a_value_error() -> None:
    assert issubclass(InvalidGeometryError, MbtopoError) and issubclass(InvalidGeometryError, ValueError)


def test_non_numeric_line() -> None:
    with pytest.raises(InvalidGeometryError, match=_f("non_numeric.dat") + r":5: non-numeric line '0\.5 abc'"):
        read_airfoil(BAD / "non_numeric.dat")


def test_too_few_points() -> None:
    with pytest.raises(InvalidGeometryError, match=_f("too_few_points.dat") + r": only 2 coordinate line\(s\) "
                       r"\(lines 2-3\); a loop needs at least 3 points"):
        read_airfoil(BAD / "too_few_points.dat")


def test_nan() -> None:
    with pytest.raises(InvalidGeometryError, match=_f("nan.dat") + r":4: coordinate is not finite .* '0\.0 nan'"):
        read_airfoil(BAD / "nan.dat")


def test_inf() -> None:
    with pytest.raises(InvalidGeometryError, match=_f("inf.dat") + r":5: coordinate is not finite .* '0\.5 -inf'"):
        read_airfoil(BAD / "inf.dat")


def test_zero_area() -> None:
    with pytest.raises(InvalidGeometryError, match=_f("zero_area.dat") + r": loop 'zero_area': .*collinear"):
        read_airfoil(BAD / "zero_area.dat")


def test_self_intersecting() -> None:
    with pytest.raises(InvalidGeometryError, match=_f("self_intersecting.dat") + r":3: loop 'self_intersecting' "
                       r"intersects itself at \(0\.566666667, .*\): the segment from line 3 to line 4 crosses "
                       r"the segment from line 6 to line 7"):
        read_airfoil(BAD / "self_intersecting.dat")


def test_two_elements_that_overlap() -> None:
    with pytest.raises(InvalidGeometryError, match=r"elements 'overlap_a' and 'overlap_b' overlap: segment \d+ "
                       r"\(points \d+-\d+\) of 'overlap_a' crosses segment \d+ \(points \d+-\d+\) of 'overlap_b' "
                       r"at \(0\.8\d*, -?0\.0[0-9]*\)"):
        Domain.from_files([BAD / "overlap_a.dat", BAD / "overlap_b.dat"])


def test_two_elements_that_touch() -> None:
    with pytest.raises(InvalidGeometryError, match=r"elements 'touch_a' and 'touch_b' touch at \(1, 0\)"):
        Domain.from_files([BAD / "touch_a.dat", BAD / "touch_b.dat"])


def _small_farfield() -> Loop:
    lp = read_airfoil(BAD / "small_farfield.dat", name="farfield")
    return Loop(lp.name, lp.points, kind="outer", source=lp.source)


def test_element_outside_the_far_field() -> None:
    with pytest.raises(InvalidGeometryError, match=r"element 'outside_element' lies outside the far field "
                       r"'farfield' \(its point 0 is at \(\d"):
        Domain(_small_farfield(), [read_airfoil(BAD / "outside_element.dat")])


def test_element_crossing_the_far_field() -> None:
    with pytest.raises(InvalidGeometryError, match=r"element 'crossing_element' crosses the far field 'farfield' "
                       r"at \(1, -?0\.0\d+\).*make the far field larger"):
        Domain(_small_farfield(), [read_airfoil(BAD / "crossing_element.dat")])


def test_empty_file() -> None:
    with pytest.raises(InvalidGeometryError, match=_f("empty.dat") + r": file is empty"):
        read_airfoil(BAD / "empty.dat")


def test_binary_file() -> None:
    with pytest.raises(InvalidGeometryError, match=_f("binary.dat") + r": binary file \(NUL byte at offset 4\)"):
        read_airfoil(BAD / "binary.dat")


def test_lednicer_count_says_more() -> None:
    with pytest.raises(InvalidGeometryError, match=_f("lednicer_count_more.dat") + r":2: Lednicer counts line says "
                       r"4 upper \+ 4 lower = 8 points, but the file has 6 coordinate lines \(lines 4-10\)"):
        read_airfoil(BAD / "lednicer_count_more.dat")


def test_lednicer_count_says_fewer() -> None:
    with pytest.raises(InvalidGeometryError, match=_f("lednicer_count_fewer.dat") + r":2: Lednicer counts line "
                       r"says 2 upper \+ 2 lower = 4 points, but the file has 6"):
        read_airfoil(BAD / "lednicer_count_fewer.dat")


def test_lednicer_split_disagrees_with_counts() -> None:
    with pytest.raises(InvalidGeometryError, match=_f("lednicer_split_wrong.dat") + r":2: .*upper surface has 4 "
                       r"points, but the blank line after line 6 ends it after 3 points"):
        read_airfoil(BAD / "lednicer_split_wrong.dat")


def test_four_columns() -> None:
    with pytest.raises(InvalidGeometryError, match=_f("four_columns.dat") + r":2: expected 2 or 3 numbers"):
        read_airfoil(BAD / "four_columns.dat")


def test_missing_file() -> None:
    with pytest.raises(InvalidGeometryError, match=_f("no_such_file.dat") + r": no such file"):
        read_airfoil(BAD / "no_such_file.dat")


def test_directory_instead_of_file() -> None:
    with pytest.raises(InvalidGeometryError, match=re.escape(str(BAD)) + r": is a directory"):
        read_airfoil(BAD)


def test_every_corpus_file_has_a_readme_line_and_a_test() -> None:
    readme = (BAD / "README.md").read_text()
    here = Path(__file__).read_text()
    for f in sorted(BAD.glob("*.dat")):
        assert f"`{f.name}`" in readme, f.name
        assert f'"{f.name}"' in here, f.name


@pytest.mark.parametrize("content", [b"\xff\xfe\x00\x01" * 50, b"1 0\n0 0\n\x07\x08 1\n", "1 0\n0 \u00e9\n".encode("latin-1")])
def test_other_garbage_never_crashes(tmp_path: Path, content: bytes) -> None:
    f = tmp_path / "junk.dat"
    f.write_bytes(content)
    with pytest.raises(InvalidGeometryError, match=re.escape(str(f))):
        read_airfoil(f)


def test_huge_coordinate() -> None:
    with pytest.raises(InvalidGeometryError, match=_f("huge.dat") + r":3: coordinate magnitude above 1e\+100"):
        read_airfoil(BAD / "huge.dat")


def test_crlf_line_endings_and_header_only(tmp_path: Path) -> None:
    f = tmp_path / "crlf.dat"
    f.write_bytes(b"name\r\n1 0\r\n0 0.1\r\n0 -0.1\r\n")
    assert len(read_airfoil(f)) == 3
    g = tmp_path / "hdr.dat"
    g.write_text("just a name\nand another line\n")
    with pytest.raises(InvalidGeometryError, match=re.escape(str(g)) + r": no coordinate lines found"):
        read_airfoil(g)



# Lines that the reader still rejects although it takes text notes after the points and a line of
# 4 numbers directly before them (the UIUC quirks, docs/formats.md).
STILL_REJECTED = [
    # As naca23021 of the UIUC database: '......' where a value is missing.
    ("placeholder_among_points.dat", r":4: non-numeric line '0\.0 \.\.\.\.\.\.' among the coordinates"),
    # A text line is a note only after the last point; here points follow it.
    ("note_then_points.dat", r":5: non-numeric line 'lower surface follows' among the coordinates \(header lines "
     r"must come before the first point, notes after the last\)"),
    ("trailing_numbers.dat", r":9: expected 2 or 3 numbers \(x y \[extra\]\), found 1 in '0\.25' after the last "
     r"point \(a line of numbers only is a broken point, not a note\)"),
    ("four_numbers_in_header.dat", r":2: expected 2 or 3 numbers .*found 4 .*header line only directly before the "
     r"first point"),
]


@pytest.mark.parametrize(("name", "msg"), STILL_REJECTED, ids=[n for n, _ in STILL_REJECTED])
def test_still_rejected_next_to_the_uiuc_quirks(name: str, msg: str) -> None:
    with pytest.raises(InvalidGeometryError, match=_f(name) + msg):
        read_airfoil(BAD / name)

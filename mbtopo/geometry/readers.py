"""Aerofoil coordinate files: Selig, Lednicer and plain ``x y [extra]`` columns, detected from content.

* **Selig**: name line(s), then one point sequence (trailing edge, upper surface, leading edge,
  lower surface, trailing edge).
* **Lednicer**: name line, a counts line (``61. 61.``), then the upper and the lower surface,
  each from leading edge to trailing edge, usually with blank lines between.
* **plain**: numbers only (2 or 3 columns; the third, e.g. a pressure coefficient, is ignored),
  one point sequence, implicitly closed.

Everywhere: whitespace (spaces, tabs) or commas between numbers, ``#`` starts a comment, blank
lines are ignored, a Fortran ``D`` exponent (``0.25D-01``) is read as ``E``. The coordinates are
the lines from the first to the last line of 2 or 3 numbers, and every line between must be one:

* the lines before them are header lines (so a name line such as ``0012`` or ``NaN`` is a
  header); a line of 4 or more numbers is a header line only directly before the first point
  (TASOPT files put plot limits there);
* the lines after them are notes (an author, a URL, a date) if each has a word that is not a
  number; they are ignored. A line of numbers only there is a broken point: an error.

A repeated closing point, and any repeated point, is removed by :class:`Loop`. The counts line
is recognised by content, not by the file name: two integral numbers of at least 2, followed by
a first point that lies at the leading-edge end of the file's x range (a Selig file's second
point is at the trailing edge).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from .. import constants
from ..errors import InvalidGeometryError
from .features import with_trailing_edge_features
from .loop import Loop

__all__ = ["AirfoilFile", "parse_airfoil", "read_airfoil"]

FileFormat = Literal["selig", "lednicer", "plain"]

# Control characters other than \t \n \v \f \r (0x09-0x0d), and the replacement character of
# undecodable bytes.
_TEXT_BAD = re.compile("[\x00-\x08\x0e-\x1f\ufffd]")


@dataclass(frozen=True)
class AirfoilFile:
    """The parsed content of an aerofoil file, before it becomes a :class:`Loop`.

    Attributes
    ----------
    path : str
        The file.
    format : {"selig", "lednicer", "plain"}
        Detected layout ("selig": one point sequence after header line(s); "plain": no header).
    header : list of str
        Header (name) lines.
    points : numpy.ndarray
        (n, 2) points in loop order (a Lednicer file's upper surface reversed, then its lower).
    lines : numpy.ndarray
        (n,) 1-based line number of each point.
    notes : list of str
        Text lines after the last point (an author, a URL), ignored.
    """

    path: str
    format: FileFormat
    header: list[str]
    points: np.ndarray
    lines: np.ndarray = field(repr=False)
    notes: list[str] = field(default_factory=list)


def _read_text(path: Path) -> str:
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise InvalidGeometryError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise InvalidGeometryError(f"{path}: is a directory, not an aerofoil file") from None
    except OSError as exc:
        raise InvalidGeometryError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if not data.strip():
        raise InvalidGeometryError(f"{path}: file is empty")
    nul = data.find(b"\x00")
    if nul >= 0:
        raise InvalidGeometryError(f"{path}: binary file (NUL byte at offset {nul}), not an aerofoil coordinate file")
    text = data.decode("utf-8", errors="replace")
    bad = _TEXT_BAD.search(text)
    if bad:
        k, ch = bad.start(), bad.group()
        line = text.count("\n", 0, k) + 1
        raise InvalidGeometryError(
            f"{path}:{line}: binary or non-UTF-8 content (character {ch!r}), not an aerofoil coordinate file")
    return text


# A Fortran double-precision exponent (``0.25D-01``): Python's float() does not read it.
_FORTRAN_D = re.compile(r"([+-]?(?:\d+\.?\d*|\.\d+))[dD]([+-]?\d+)")


def _number(token: str) -> float:
    try:
        return float(token)
    except ValueError:
        m = _FORTRAN_D.fullmatch(token)
        if m is None:
            raise
        return float(f"{m[1]}e{m[2]}")


def _numbers(tokens: list[str]) -> list[float] | None:
    try:
        return [_number(t) for t in tokens]
    except ValueError:
        return None


@dataclass(frozen=True)
class _Line:
    """One non-blank line of a file: its number, text, numbers (None if any token is not one)."""

    no: int
    text: str
    nums: list[float] | None
    blank_before: bool  # a blank (or comment-only) line came just before it

    @property
    def is_point(self) -> bool:
        return self.nums is not None and 2 <= len(self.nums) <= 3


def _split_lines(text: str) -> list[_Line]:
    out: list[_Line] = []
    blank = False
    for lineno, raw in enumerate(text.splitlines(), start=1):
        tokens = raw.split("#", 1)[0].replace(",", " ").split()
        if not tokens:
            blank = True
            continue
        out.append(_Line(lineno, raw.strip(), _numbers(tokens), blank))
        blank = False
    return out


def _wrong_columns(p: Path, ln: _Line, why: str = "") -> InvalidGeometryError:
    assert ln.nums is not None
    return InvalidGeometryError(
        f"{p}:{ln.no}: expected 2 or 3 numbers (x y [extra]), found {len(ln.nums)} in {ln.text!r}{why}")


def parse_airfoil(path: str | os.PathLike[str]) -> AirfoilFile:
    """Parse an aerofoil file into points in loop order, keeping each point's line number.

    The coordinates are the lines from the first to the last line of 2 or 3 numbers. Before them
    come header lines (any text, a line of 1 number, and a line of 4 or more numbers directly
    before the first point); after them, text notes (lines with a word that is not a number,
    such as an author or a URL), which are ignored. Between them, every line must be a point.

    Parameters
    ----------
    path : str or path-like
        Selig, Lednicer or plain column file.

    Returns
    -------
    AirfoilFile

    Raises
    ------
    InvalidGeometryError
        Missing, empty or binary file; a non-numeric line among the coordinates, a line with the
        wrong number of columns (among the coordinates or after them), a NaN or inf, a
        coordinate above :data:`mbtopo.constants.MAX_COORDINATE` (all naming ``file:line``); a
        Lednicer counts line that does not match the points present; fewer than 3 points.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "tri.dat").write_text("my section\\n1 0\\n0 0.1\\n0 -0.1\\nby J. Smith\\n")
    >>> af = parse_airfoil(d / "tri.dat")
    >>> af.format, af.header, af.lines.tolist(), af.notes
    ('selig', ['my section'], [2, 3, 4], ['by J. Smith'])
    """
    p = Path(path)
    lines = _split_lines(_read_text(p))
    first = next((k for k, ln in enumerate(lines) if ln.is_point), None)
    if first is None:
        wrong = next((ln for ln in lines if ln.nums is not None and len(ln.nums) > 3), None)
        if wrong is not None:
            raise _wrong_columns(p, wrong)
        raise InvalidGeometryError(f"{p}: no coordinate lines found ({len(lines)} text line(s), no numbers)")
    last = max(k for k, ln in enumerate(lines) if ln.is_point)
    # A line of 4 or more numbers is a header line only directly before the first point (TASOPT
    # files put plot limits there); elsewhere in the header it is a point with too many columns.
    for k, ln in enumerate(lines[:first]):
        if ln.nums is not None and len(ln.nums) > 3 and k != first - 1:
            raise _wrong_columns(p, ln, " (a line of 4 or more numbers is a header line only directly "
                                        "before the first point)")
    # After the last point, a line of numbers only is a broken point, not a note.
    for ln in lines[last + 1:]:
        if ln.nums is not None:
            raise _wrong_columns(p, ln, " after the last point (a line of numbers only is a broken point, "
                                        "not a note)")
    rows: list[tuple[int, list[float], str]] = []  # (line number, numbers, raw text)
    blank_after: set[int] = set()  # indices into rows after which a blank line came
    for ln in lines[first:last + 1]:
        if ln.nums is None:
            raise InvalidGeometryError(
                f"{p}:{ln.no}: non-numeric line {ln.text!r} among the coordinates "
                f"(header lines must come before the first point, notes after the last)")
        if not ln.is_point:
            raise _wrong_columns(p, ln)
        if not all(math.isfinite(v) for v in ln.nums[:2]):
            raise InvalidGeometryError(f"{p}:{ln.no}: coordinate is not finite (NaN or inf) in {ln.text!r}")
        if max(abs(ln.nums[0]), abs(ln.nums[1])) > constants.MAX_COORDINATE:
            raise InvalidGeometryError(
                f"{p}:{ln.no}: coordinate magnitude above {constants.MAX_COORDINATE:g} in {ln.text!r}")
        if ln.blank_before and rows:
            blank_after.add(len(rows) - 1)
        rows.append((ln.no, ln.nums, ln.text))
    header = [ln.text for ln in lines[:first]]
    notes = [ln.text for ln in lines[last + 1:]]
    fmt: FileFormat = "selig" if header else "plain"
    if _is_lednicer_counts(rows):
        pts_rows = _lednicer_rows(p, rows, blank_after)
        fmt = "lednicer"
    else:
        pts_rows = rows
    if len(pts_rows) < 3:
        span = f"line {pts_rows[0][0]}" if len(pts_rows) == 1 else f"lines {pts_rows[0][0]}-{pts_rows[-1][0]}"
        raise InvalidGeometryError(
            f"{p}: only {len(pts_rows)} coordinate line(s) ({span}); a loop needs at least 3 points")
    pts = np.array([r[1][:2] for r in pts_rows], dtype=np.float64)
    line_nos = np.array([r[0] for r in pts_rows], dtype=np.int64)
    return AirfoilFile(str(p), fmt, header, pts, line_nos, notes)


def _is_lednicer_counts(rows: list[tuple[int, list[float], str]]) -> bool:
    nums = rows[0][1]
    if len(nums) != 2 or len(rows) < 3:
        return False
    if not all(v >= 2 and v == int(v) for v in nums):
        return False
    xs = np.array([r[1][0] for r in rows[1:]])
    lo, hi = float(xs.min()), float(xs.max())
    return abs(xs[0] - lo) < abs(xs[0] - hi)


def _lednicer_rows(p: Path, rows: list[tuple[int, list[float], str]],
                   blank_after: set[int]) -> list[tuple[int, list[float], str]]:
    count_line = rows[0][0]
    nu, nl = (int(v) for v in rows[0][1])
    data = rows[1:]
    if nu + nl != len(data):
        raise InvalidGeometryError(
            f"{p}:{count_line}: Lednicer counts line says {nu} upper + {nl} lower = {nu + nl} points, "
            f"but the file has {len(data)} coordinate lines (lines {data[0][0]}-{data[-1][0]})")
    # With blank lines between the surfaces, the split must fall where the counts say.
    splits = sorted(k for k in blank_after if 0 < k < len(rows) - 1)  # row k is followed by a blank line
    if splits and nu not in splits:
        got = splits[0]
        raise InvalidGeometryError(
            f"{p}:{count_line}: Lednicer counts line says the upper surface has {nu} points, but the "
            f"blank line after line {rows[got][0]} ends it after {got} points")
    upper, lower = data[:nu], data[nu:]
    return upper[::-1] + lower


def read_airfoil(path: str | os.PathLike[str], name: str | None = None) -> Loop:
    """Read an aerofoil coordinate file as an element loop.

    Parameters
    ----------
    path : str or path-like
        A Selig, Lednicer or plain ``x y [extra]`` file (format detected from the content).
    name : str, optional
        Loop name; default the file stem.

    Returns
    -------
    Loop
        Element loop (clockwise), implicitly closed, trailing-edge corner(s) as features.

    Raises
    ------
    InvalidGeometryError
        Everything :func:`parse_airfoil` raises; a loop with zero area; a loop that intersects
        itself (naming the file lines of the two crossing segments and the point).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "wedge.dat").write_text("1 0\\n0 0.1\\n0 -0.1\\n")
    >>> lp = read_airfoil(d / "wedge.dat")
    >>> lp.name, len(lp), lp.is_clockwise
    ('wedge', 3, True)
    """
    af = parse_airfoil(path)
    nm = Path(path).stem if name is None else name
    lp = Loop(nm, af.points, kind="element", source=af.path)
    _check_simple(lp, af)
    try:
        return with_trailing_edge_features(lp)
    except InvalidGeometryError:
        return lp  # not an aerofoil (no trailing edge): a body such as a cylinder is still valid


def _check_simple(lp: Loop, af: AirfoilFile) -> None:
    from .validate import find_intersections

    hits = find_intersections([lp])
    if not hits:
        return
    where = {}
    for (x, y), ln in zip(map(tuple, af.points), af.lines):
        where.setdefault((float(x), float(y)), int(ln))
    n = len(lp)

    def seg(k: int) -> str:
        a, b = lp.points[k], lp.points[(k + 1) % n]
        la, lb = where.get((float(a[0]), float(a[1]))), where.get((float(b[0]), float(b[1])))
        return f"the segment from line {la} to line {lb}" if la and lb else f"segment {k}"

    x = hits[0]
    verb = "crosses" if x.proper else "touches"
    more = f" ({len(hits) - 1} more such places)" if len(hits) > 1 else ""
    raise InvalidGeometryError(
        f"{af.path}:{where.get(tuple(map(float, lp.points[x.seg_a])), '?')}: loop {lp.name!r} intersects itself at "
        f"({x.point[0]:.9g}, {x.point[1]:.9g}): {seg(x.seg_a)} {verb} {seg(x.seg_b)}{more}")

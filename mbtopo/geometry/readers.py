"""Aerofoil coordinate files: Selig, Lednicer and plain ``x y [extra]`` columns, detected from content.

* **Selig**: name line(s), then one point sequence (trailing edge, upper surface, leading edge,
  lower surface, trailing edge).
* **Lednicer**: name line, a counts line (``61. 61.``), then the upper and the lower surface,
  each from leading edge to trailing edge, usually with blank lines between.
* **plain**: numbers only (2 or 3 columns; the third, e.g. a pressure coefficient, is ignored),
  one point sequence, implicitly closed.

Everywhere: whitespace or commas between numbers, ``#`` starts a comment, and the lines before
the first line of 2 or 3 numbers are header lines (so a name line such as ``0012`` or ``NaN``
is a header). The counts line is recognised by content, not by the file name:
two integral numbers of at least 2, followed by a first point that lies at the leading-edge end
of the file's x range (a Selig file's second point is at the trailing edge).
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
    """

    path: str
    format: FileFormat
    header: list[str]
    points: np.ndarray
    lines: np.ndarray = field(repr=False)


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


def _numbers(tokens: list[str]) -> list[float] | None:
    try:
        return [float(t) for t in tokens]
    except ValueError:
        return None


def parse_airfoil(path: str | os.PathLike[str]) -> AirfoilFile:
    """Parse an aerofoil file into points in loop order, keeping each point's line number.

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
        wrong number of columns, a NaN or inf, a coordinate above
        :data:`mbtopo.constants.MAX_COORDINATE` (all naming ``file:line``); a Lednicer counts line
        that does not match the points present; fewer than 3 points.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "tri.dat").write_text("my section\\n1 0\\n0 0.1\\n0 -0.1\\n")
    >>> af = parse_airfoil(d / "tri.dat")
    >>> af.format, af.header, af.lines.tolist()
    ('selig', ['my section'], [2, 3, 4])
    """
    p = Path(path)
    text = _read_text(p)
    header: list[str] = []
    rows: list[tuple[int, list[float], str]] = []  # (line number, numbers, raw text)
    blank_after: set[int] = set()  # indices into rows after which a blank line came
    for lineno, raw in enumerate(text.splitlines(), start=1):
        body = raw.split("#", 1)[0].replace(",", " ")
        tokens = body.split()
        if not tokens:
            if rows:
                blank_after.add(len(rows) - 1)
            continue
        nums = _numbers(tokens)
        if not rows and (nums is None or len(nums) < 2):
            header.append(raw.strip())  # a name line, even one that reads as a number ("0012", "NaN")
            continue
        if nums is None:
            if rows:
                raise InvalidGeometryError(
                    f"{p}:{lineno}: non-numeric line {raw.strip()!r} among the coordinates "
                    f"(header lines must come before the first point)")
            header.append(raw.strip())
            continue
        if not 2 <= len(nums) <= 3:
            raise InvalidGeometryError(
                f"{p}:{lineno}: expected 2 or 3 numbers (x y [extra]), found {len(nums)} in {raw.strip()!r}")
        if not all(math.isfinite(v) for v in nums[:2]):
            raise InvalidGeometryError(f"{p}:{lineno}: coordinate is not finite (NaN or inf) in {raw.strip()!r}")
        if max(abs(nums[0]), abs(nums[1])) > constants.MAX_COORDINATE:
            raise InvalidGeometryError(
                f"{p}:{lineno}: coordinate magnitude above {constants.MAX_COORDINATE:g} in {raw.strip()!r}")
        rows.append((lineno, nums, raw.strip()))
    if not rows:
        raise InvalidGeometryError(f"{p}: no coordinate lines found ({len(header)} text line(s), no numbers)")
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
    lines = np.array([r[0] for r in pts_rows], dtype=np.int64)
    return AirfoilFile(str(p), fmt, header, pts, lines)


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

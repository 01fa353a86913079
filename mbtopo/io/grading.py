"""blockMesh multi-grading from a node distribution: geometric sections that keep the end cells."""

from __future__ import annotations

import math

import numpy as np

from ..constants import GRADING_UNIFORM_RTOL
from ..errors import ExportError

__all__ = ["geometric_ratio", "grading_sections", "reverse_sections", "section_nodes"]

Section = tuple[float, float, float]  # (length fraction, cell fraction, expansion ratio last/first)


def geometric_ratio(first: float, length: float, cells: int) -> float:
    """Cell-to-cell ratio ``q`` of ``cells`` geometric cells of total ``length`` starting at ``first``.

    Solves ``first * (1 + q + ... + q**(cells-1)) = length`` by bisection on ``log q``.

    Raises
    ------
    ExportError
        Non-positive lengths, or one cell whose size differs from the length.

    Examples
    --------
    >>> q = geometric_ratio(0.1, 0.1 + 0.2 + 0.4, 3)
    >>> round(q, 12)
    2.0
    """
    if not (first > 0 and length > 0 and cells >= 1):
        raise ExportError(f"geometric section needs a positive first cell and length and at least "
                          f"one cell, got first={first!r}, length={length!r}, cells={cells!r}")
    if cells == 1:
        return 1.0
    target = length / first

    def total(logq: float) -> float:
        q = math.exp(logq)
        if abs(logq) < 1e-12:
            return float(cells)
        if logq * (cells - 1) > 700.0:
            return math.inf
        return math.expm1(logq * cells) / math.expm1(logq) if abs(logq) < 1 else (q ** cells - 1) / (q - 1)

    if abs(target - cells) <= GRADING_UNIFORM_RTOL * cells:
        return 1.0
    lo, hi = (-1.0, 0.0) if target < cells else (0.0, 1.0)
    while target < cells and total(lo) > target:
        lo *= 2.0
    while target > cells and total(hi) < target:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if total(mid) < target:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-15:
            break
    return math.exp(0.5 * (lo + hi))


def grading_sections(u: np.ndarray) -> list[Section]:
    """blockMesh grading sections that reproduce a distribution's two end cells exactly.

    The cells are split after the largest one (in the middle when the largest is the last):
    cells up to the split form a section that grows geometrically from the first cell of
    ``u``, the cells after it one that shrinks geometrically to the last cell. Each section's length and cell count are those of ``u``,
    so both end spacings (the wall spacing, say) and the node at the split are kept.

    Parameters
    ----------
    u : ndarray, shape (n + 1,)
        Increasing node parameters from 0 to 1.

    Returns
    -------
    list of (length fraction, cell fraction, expansion ratio)
        One or two sections; the expansion ratio is last cell over first cell of the section,
        as blockMesh reads it.

    Raises
    ------
    ExportError
        A distribution that is not increasing from 0 to 1.

    Examples
    --------
    >>> grading_sections(np.linspace(0, 1, 5))
    [(1.0, 1.0, 1.0)]
    >>> u = np.concatenate([[0], np.cumsum(0.1 * 2.0 ** np.arange(4))]) / 1.5
    >>> [(round(a, 9), b, round(c, 9)) for a, b, c in grading_sections(u)]
    [(0.2, 0.5, 2.0), (0.8, 0.5, 2.0)]
    """
    u = np.asarray(u, dtype=np.float64)
    du = np.diff(u)
    n = len(du)
    if n < 1 or not (np.all(du > 0) and abs(u[0]) < 1e-12 and abs(u[-1] - 1) < 1e-12):
        raise ExportError("a grading needs node parameters increasing from 0 to 1")
    if np.ptp(du) <= GRADING_UNIFORM_RTOL * du.mean():
        return [(1.0, 1.0, 1.0)]
    peak = int(np.argmax(du))
    out: list[Section] = []
    ka = peak + 1
    if ka == n and n >= 2:  # growing all the way: split in the middle so the last cell is kept too
        ka = n // 2
    la = float(u[ka] - u[0])
    qa = geometric_ratio(float(du[0]), la, ka)
    out.append((la, ka / n, qa ** (ka - 1)))
    kb = n - ka
    if kb > 0:
        lb = float(u[-1] - u[ka])
        qb = geometric_ratio(float(du[-1]), lb, kb)
        out.append((lb, kb / n, 1.0 / qb ** (kb - 1)))
    return out


def reverse_sections(sections: list[Section]) -> list[Section]:
    """The same grading read from the other end.

    Examples
    --------
    >>> reverse_sections([(0.3, 0.5, 4.0), (0.7, 0.5, 0.5)])
    [(0.7, 0.5, 2.0), (0.3, 0.5, 0.25)]
    """
    return [(a, b, 1.0 / c) for a, b, c in sections[::-1]]


def section_nodes(sections: list[Section], n: int) -> np.ndarray:
    """Node parameters of ``n`` cells graded by ``sections`` (blockMesh's reading of them).

    Cells per section are the rounded cell fractions; used to check a grading.

    Examples
    --------
    >>> section_nodes([(1.0, 1.0, 4.0)], 3).round(6).tolist()
    [0.0, 0.142857, 0.428571, 1.0]
    """
    out = [0.0]
    start = 0.0
    done = 0
    total_len = sum(s[0] for s in sections)
    for k, (lf, cf, er) in enumerate(sections):
        m = n - done if k == len(sections) - 1 else int(math.floor(cf * n + 0.5))
        q = er ** (1.0 / (m - 1)) if m > 1 else 1.0
        w = q ** np.arange(m)
        frac = np.cumsum(w) / w.sum() * (lf / total_len)
        out.extend((start + frac).tolist())
        start += lf / total_len
        done += m
    return np.array(out)

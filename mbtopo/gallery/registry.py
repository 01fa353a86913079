"""The registry of gallery cases: a name, the paper's figure, and the function that runs it."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["Case", "Context", "CASES", "case", "monotone"]


@dataclass(frozen=True)
class Context:
    """Where a case writes (its own folder) and how hard it works (``quick``: reduced N)."""

    out: Path
    quick: bool = False
    figures: bool = True

    def n(self, paper_n: int) -> int:
        """Trials per curve: the paper's N, or a tenth of it (at least 200) when quick.

        Examples
        --------
        >>> Context(Path("."), quick=True).n(15_000), Context(Path(".")).n(15_000)
        (1500, 15000)
        """
        return max(200, paper_n // 10) if self.quick else paper_n


@dataclass(frozen=True)
class Case:
    """A gallery case: ``run(ctx)`` returns its record (runs, measures, claim, paragraph)."""

    name: str
    title: str
    paper: str
    run: Callable[[Context], dict[str, Any]]


CASES: dict[str, Case] = {}


def case(name: str, title: str, paper: str) -> Callable[[Callable[[Context], dict[str, Any]]], Callable]:
    """Register a case function under ``name``."""

    def deco(fn: Callable[[Context], dict[str, Any]]) -> Callable:
        CASES[name] = Case(name, title, paper, fn)
        return fn

    return deco


def monotone(values: list[float], increasing: bool, tol: float = 0.0) -> bool:
    """True if ``values`` never step the wrong way by more than ``tol``.

    Examples
    --------
    >>> monotone([3.0, 2.0, 2.0, 1.0], increasing=False), monotone([1.0, 2.0, 1.5], increasing=True)
    (True, False)
    """
    steps = [b - a for a, b in zip(values, values[1:])]
    return all((s >= -tol) if increasing else (s <= tol) for s in steps)

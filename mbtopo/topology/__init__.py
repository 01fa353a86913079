"""The block topology model: vertices, curves and quad blocks."""

from __future__ import annotations

__all__: list[str] = []

"""The paper's gallery reproduced: every case run, drawn, measured and compared with the paper.

Examples
--------
>>> from mbtopo.gallery import CASES
>>> "two_block_kv" in CASES and "williams" in CASES
True
"""

from __future__ import annotations

from . import cases_paper  # noqa: F401,I001  (register the cases, in the paper order)
from . import cases_more  # noqa: F401,E402
from .registry import CASES, Case, Context
from .run import run_gallery

__all__ = ["CASES", "Case", "Context", "run_gallery"]

"""Run every benchmark and update docs/benchmarks.md (``make bench``)."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_process  # noqa: E402


def main() -> int:
    return bench_process.main(["--write-docs"])


if __name__ == "__main__":
    sys.exit(main())

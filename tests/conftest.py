"""Shared fixtures; the report header says how the C++ core was built."""

from __future__ import annotations

from pathlib import Path

import pytest

DATA = Path(__file__).parent / "data"


def pytest_report_header(config: pytest.Config) -> list[str]:
    import mbtopo

    info = mbtopo.build_info()
    return [f"mbtopo {info['version']}: CGAL {info['cgal_version']}, {info['compiler']}, "
            f"build type {info['build_type']}"]


@pytest.fixture(scope="session")
def data_dir() -> Path:
    """tests/data, with the provenance README beside the files."""
    return DATA


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Leave ``@pytest.mark.slow`` tests out of the default run; ``-m slow`` selects them."""
    if "slow" in (config.getoption("markexpr") or ""):
        return
    skip = pytest.mark.skip(reason="slow: run with -m slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)

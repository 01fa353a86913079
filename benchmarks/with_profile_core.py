"""Run a Python script with the profiling build of mbtopo's C++ module (docs/development.md).

``make profile-core`` builds ``build/profile/_core*.so``: the same optimisation as the release
module (-O3), but with symbols and frame pointers, which the editable install's module lacks
(pybind11 strips Release builds, so ``perf`` shows bare addresses there). This script loads that
module as ``mbtopo._core`` before ``mbtopo`` is imported, then runs SCRIPT with ARGS as
``__main__``; the Python files are the working tree's, as with the editable install. Example::

    make profile-core
    perf record -g -o perf.data .venv/bin/python benchmarks/with_profile_core.py \\
        benchmarks/bench_autotopo.py -p 20 --budget 20 --quick 1x100
    perf report -i perf.data --no-children --sort symbol

Never used by the tests.
"""

from __future__ import annotations

import importlib.util
import runpy
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def load_profile_core(folder: Path = ROOT / "build" / "profile") -> str:
    """Put the module built in ``folder`` into ``sys.modules`` as ``mbtopo._core``; its path."""
    if "mbtopo" in sys.modules:
        raise SystemExit("with_profile_core: mbtopo is already imported; load the profiling module first")
    found = sorted(folder.glob("_core*.so"))
    if not found:
        raise SystemExit(f"with_profile_core: no _core*.so in {folder}; run `make profile-core` first")
    spec = importlib.util.spec_from_file_location("mbtopo._core", found[0])
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    # in sys.modules before its init runs: the init imports mbtopo (its exception classes), whose
    # __init__ would otherwise load the editable install's module as well
    sys.modules["mbtopo._core"] = module
    spec.loader.exec_module(module)
    return str(found[0])


def main() -> None:
    if len(sys.argv) < 2:
        raise SystemExit(f"usage: {sys.argv[0]} SCRIPT [ARGS...]")
    path = load_profile_core()
    import mbtopo._core as core

    if core.__file__ != path:
        raise SystemExit(f"with_profile_core: mbtopo._core came from {core.__file__}, not {path}")
    print(f"with_profile_core: {path} ({core.build_type()})", file=sys.stderr)
    script = sys.argv[1]
    sys.argv = sys.argv[1:]
    sys.path.insert(0, str(Path(script).resolve().parent))
    runpy.run_path(script, run_name="__main__")


if __name__ == "__main__":
    main()

# mbtopo: one command per job, the same locally and in CI.
#   make demo   set up everything, then run the main job into ./out/
#   make test   set up everything, then run the whole test suite
#   make bench  set up everything, then run the benchmarks (figures in docs/benchmarks.md)
#   make dev    editable build that recompiles only what changed (docs/development.md)

PYTHON ?= python3
VENV   ?= .venv
VPY    := $(VENV)/bin/python
STAMP  := $(VENV)/.mbtopo-installed
CGAL_HEADER := /usr/include/CGAL/Segment_Delaunay_graph_2.h
PYTEST_ARGS ?=

.PHONY: all demo test cpp-test bench dev profile-core system-deps test-system-deps clean

all: test

system-deps:
	@if [ -f $(CGAL_HEADER) ]; then :; \
	elif [ "$$(id -u)" = "0" ]; then \
	  echo "mbtopo: installing CGAL (libcgal-dev) with apt-get"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libcgal-dev libgmp-dev libmpfr-dev >/dev/null; \
	else \
	  echo "mbtopo needs CGAL. Run:  sudo apt-get update && sudo apt-get install -y libcgal-dev libgmp-dev libmpfr-dev"; \
	  exit 1; \
	fi

# Programs the tests use as oracles: OpenFOAM (blockMesh, checkMesh) and the CGNS tools (cgnscheck).
test-system-deps:
	@if command -v blockMesh >/dev/null && command -v cgnscheck >/dev/null; then :; \
	elif [ "$$(id -u)" = "0" ]; then \
	  echo "mbtopo: installing the test oracles (openfoam, cgns-convert) with apt-get"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq openfoam cgns-convert >/dev/null; \
	else \
	  echo "mbtopo: the export tests need: sudo apt-get install -y openfoam cgns-convert (they are skipped without)"; \
	fi

$(VPY):
	$(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install -q --upgrade pip

# The package is installed editable (Python files used in place) and its C++ module rebuilt
# by make whenever a C++ source changes: the CMake build dir persists, so only what changed is
# recompiled. No rebuild happens at import time, so parallel worker processes import safely.
CPP_SOURCES := $(wildcard cpp/include/mbtopo/*.hpp cpp/src/*.cpp cpp/src/*.hpp cpp/bindings/*.cpp cpp/bindings/*.hpp)

$(STAMP): pyproject.toml CMakeLists.txt $(CPP_SOURCES) | system-deps $(VPY)
	$(VPY) -m pip install -q "scikit-build-core>=0.10" "pybind11>=2.10" cmake ninja
	$(VPY) -m pip install -q --no-build-isolation -e ".[test]"
	@touch $(STAMP)

dev: $(STAMP)
	@echo "mbtopo: editable build ready; run $(VPY) -m pytest (after a C++ change: make dev again)"

demo: $(STAMP)
	$(VPY) -m mbtopo demo --out out

# The C++ core also builds and is tested without Python (ctest), then the pytest suite runs.
cpp-test: $(STAMP)
	$(VENV)/bin/cmake -S . -B build/cpp -G Ninja -DCMAKE_MAKE_PROGRAM=$(abspath $(VENV))/bin/ninja \
	  -DMBTOPO_BUILD_PYTHON=OFF -DMBTOPO_BUILD_TESTS=ON >/dev/null
	$(VENV)/bin/cmake --build build/cpp
	$(VENV)/bin/ctest --test-dir build/cpp --output-on-failure

test: cpp-test test-system-deps
	$(VPY) -m pytest $(PYTEST_ARGS)

bench: $(STAMP)
	$(VPY) benchmarks/run_all.py

# The C++ module with symbols and frame pointers, for perf (the editable install's is stripped):
# build/profile/_core*.so, used by benchmarks/with_profile_core.py (docs/development.md).
profile-core: $(STAMP)
	$(VENV)/bin/cmake -S . -B build/profile -G Ninja -DCMAKE_MAKE_PROGRAM=$(abspath $(VENV))/bin/ninja \
	  -DMBTOPO_BUILD_PYTHON=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O3 -g -DNDEBUG -fno-omit-frame-pointer" \
	  -DPython_EXECUTABLE=$(abspath $(VPY)) -Dpybind11_DIR="$$($(VPY) -m pybind11 --cmakedir)" >/dev/null
	$(VENV)/bin/cmake --build build/profile --target _core

clean:
	rm -rf build $(VENV) out .pytest_cache

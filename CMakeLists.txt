cmake_minimum_required(VERSION 3.18...3.31)
project(mbtopo LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MBTOPO_BUILD_PYTHON "Build the pybind11 module mbtopo._core" ON)
option(MBTOPO_BUILD_TESTS "Build the C++ unit tests (ctest)" OFF)

# CGAL 5.5's CMake files declare an old minimum version; CMake 4 refuses those
# unless told which policy baseline to assume.
# CGAL finds Boost; take Boost's own BoostConfig.cmake (CMP0167 NEW) in CGAL's scope too.
set(CMAKE_POLICY_DEFAULT_CMP0167 NEW)
set(CMAKE_POLICY_VERSION_MINIMUM 3.5)
find_package(CGAL REQUIRED)
unset(CMAKE_POLICY_VERSION_MINIMUM)

# --- the C++ core without CGAL: cost kernel, optimisers, elliptic smoother -----------------
add_library(mbtopo_core STATIC
  cpp/src/version.cpp
  cpp/src/cost_model.cpp
  cpp/src/cost_eval.cpp
  cpp/src/cost_validity.cpp
  cpp/src/optimise_engine.cpp
  cpp/src/optimise_random.cpp
  cpp/src/optimise_lbfgs.cpp
  cpp/src/elliptic.cpp
  cpp/src/repair.cpp
  cpp/src/medial_graph.cpp
)
target_include_directories(mbtopo_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include)
target_compile_options(mbtopo_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
# sqrt without the errno branch, so that it is inlined and can be vectorised. Results are
# unchanged (sqrt is correctly rounded either way; no input is negative). No -march: wheels
# must run on any x86-64.
target_compile_options(mbtopo_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)

# --- the ONE translation unit that includes CGAL (about 1.2 GB RAM to compile) ------------
add_library(mbtopo_medial STATIC
  cpp/src/medial_axis.cpp
)
target_include_directories(mbtopo_medial PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include)
target_link_libraries(mbtopo_medial PRIVATE CGAL::CGAL)
# Keep a 2-core parallel build from compiling two CGAL-heavy units at once.
set_property(GLOBAL APPEND PROPERTY JOB_POOLS cgal_pool=1)
set_property(TARGET mbtopo_medial PROPERTY JOB_POOL_COMPILE cgal_pool)

if(MBTOPO_BUILD_PYTHON)
  find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core
    cpp/bindings/module.cpp
    cpp/bindings/bind_info.cpp
    cpp/bindings/bind_medial.cpp
    cpp/bindings/bind_process.cpp
    cpp/bindings/bind_grid.cpp
  )
  target_link_libraries(_core PRIVATE mbtopo_core mbtopo_medial)
  target_compile_definitions(_core PRIVATE
    MBTOPO_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
    MBTOPO_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
  install(TARGETS _core DESTINATION mbtopo)
endif()

if(MBTOPO_BUILD_TESTS)
  enable_testing()
  add_executable(mbtopo_cpp_tests cpp/tests/test_main.cpp)
  target_link_libraries(mbtopo_cpp_tests PRIVATE mbtopo_core mbtopo_medial)
  add_test(NAME mbtopo_cpp_tests COMMAND mbtopo_cpp_tests)
  add_executable(mbtopo_process_tests cpp/tests/test_process.cpp)
  target_link_libraries(mbtopo_process_tests PRIVATE mbtopo_core)
  add_test(NAME mbtopo_process_tests COMMAND mbtopo_process_tests)
endif()

// SPDX-License-Identifier: GPL-3.0-or-later
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "mbtopo/medial_axis.hpp"
#include "mbtopo/version.hpp"

namespace py = pybind11;

namespace mbtopo {

void bind_info(py::module_& m) {
  m.def("core_version", &core_version, "Version of the C++ core.");
  m.def("cgal_version", &cgal_version, "CGAL version the core was compiled against.");
  m.def("compiler", [] { return std::string(MBTOPO_COMPILER); }, "Compiler id and version.");
  m.def("build_type", [] { return std::string(MBTOPO_BUILD_TYPE); }, "CMake build type.");
}

}  // namespace mbtopo

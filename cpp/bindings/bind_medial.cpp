// SPDX-License-Identifier: GPL-3.0-or-later
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "mbtopo/errors.hpp"
#include "mbtopo/medial_axis.hpp"

namespace py = pybind11;

namespace mbtopo {

using Points = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Index = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

void bind_medial(py::module_& m) {
  py::class_<SdgSummary>(m, "SdgSummary")
      .def_readonly("valid", &SdgSummary::valid)
      .def_readonly("n_sites", &SdgSummary::n_sites)
      .def_readonly("n_voronoi_vertices", &SdgSummary::n_voronoi_vertices)
      .def_readonly("n_finite_edges", &SdgSummary::n_finite_edges);
  m.def(
      "sdg_summary",
      [](const Points& xy, const Index& offsets) {
        if (xy.ndim() != 2 || xy.shape(1) != 2) throw ContractError("sdg_summary: xy must be (n, 2)");
        if (offsets.ndim() != 1 || offsets.shape(0) < 2)
          throw ContractError("sdg_summary: offsets must be 1-D with at least 2 entries");
        const double* p = xy.data();
        const std::int64_t* o = offsets.data();
        const auto n = static_cast<std::size_t>(xy.shape(0));
        const auto nl = static_cast<std::size_t>(offsets.shape(0) - 1);
        py::gil_scoped_release release;
        return sdg_summary(p, n, o, nl);
      },
      py::arg("xy"), py::arg("offsets"),
      "Build CGAL's segment Delaunay graph of closed loops and summarise it (smoke test).");
}

}  // namespace mbtopo

// SPDX-License-Identifier: GPL-3.0-or-later
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <utility>
#include <vector>

#include "bindings.hpp"
#include "mbtopo/errors.hpp"
#include "mbtopo/medial_axis.hpp"
#include "mbtopo/medial_graph.hpp"

namespace py = pybind11;

namespace mbtopo {

using Points = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Index = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
using Mask = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;

namespace {

// Check the (n, 2) points / (m + 1,) offsets contract shared by the medial functions.
void check_arrays(const char* who, const Points& xy, const Index& offsets) {
  if (xy.ndim() != 2 || xy.shape(1) != 2) throw ContractError(std::string(who) + ": xy must be (n, 2)");
  if (offsets.ndim() != 1 || offsets.shape(0) < 2)
    throw ContractError(std::string(who) + ": offsets must be 1-D with at least 2 entries");
}

// A flat std::vector as a numpy array of the given shape (copied; the vector dies here).
template <typename T>
py::array_t<T> as_array(const std::vector<T>& v, std::vector<py::ssize_t> shape) {
  py::array_t<T> a(shape);
  if (!v.empty()) std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

}  // namespace

void bind_medial(py::module_& m) {
  py::class_<SdgSummary>(m, "SdgSummary")
      .def_readonly("valid", &SdgSummary::valid)
      .def_readonly("n_sites", &SdgSummary::n_sites)
      .def_readonly("n_voronoi_vertices", &SdgSummary::n_voronoi_vertices)
      .def_readonly("n_finite_edges", &SdgSummary::n_finite_edges);
  m.def(
      "sdg_summary",
      [](const Points& xy, const Index& offsets) {
        check_arrays("sdg_summary", xy, offsets);
        const double* p = xy.data();
        const std::int64_t* o = offsets.data();
        const auto n = static_cast<std::size_t>(xy.shape(0));
        const auto nl = static_cast<std::size_t>(offsets.shape(0) - 1);
        py::gil_scoped_release release;
        return sdg_summary(p, n, o, nl);
      },
      py::arg("xy"), py::arg("offsets"),
      "Build CGAL's segment Delaunay graph of closed loops and summarise it (smoke test).");
  m.def(
      "medial_axis_raw",
      [](const Points& xy, const Index& offsets, std::size_t samples_per_edge, double sample_tol) {
        check_arrays("medial_axis_raw", xy, offsets);
        const double* p = xy.data();
        const std::int64_t* o = offsets.data();
        const auto n = static_cast<std::size_t>(xy.shape(0));
        const auto nl = static_cast<std::size_t>(offsets.shape(0) - 1);
        RawMedialAxis r;
        {
          py::gil_scoped_release release;
          r = medial_axis_raw(p, n, o, nl, samples_per_edge, sample_tol);
        }
        const auto nv = static_cast<py::ssize_t>(r.vertex_radius.size());
        const auto ne = static_cast<py::ssize_t>(r.edge_kind.size());
        const auto ns = static_cast<py::ssize_t>(r.sample_radius.size());
        const auto nn = static_cast<py::ssize_t>(r.normal_point.size());
        py::dict d;
        d["valid"] = r.valid;
        d["vertex_xy"] = as_array(r.vertex_xy, {nv, 2});
        d["vertex_radius"] = as_array(r.vertex_radius, {nv});
        d["vertex_touch_xy"] = as_array(r.vertex_touch_xy, {nv, 3, 2});
        d["vertex_site"] = as_array(r.vertex_site, {nv, 3});
        d["edge_vertices"] = as_array(r.edge_vertices, {ne, 2});
        d["edge_sites"] = as_array(r.edge_sites, {ne, 2});
        d["edge_kind"] = as_array(r.edge_kind, {ne});
        d["edge_offsets"] = as_array(r.edge_offsets, {ne + 1});
        d["sample_xy"] = as_array(r.sample_xy, {ns, 2});
        d["sample_radius"] = as_array(r.sample_radius, {ns});
        d["normal_vertices"] = as_array(r.normal_vertices, {nn, 2});
        d["normal_point"] = as_array(r.normal_point, {nn});
        d["normal_segment"] = as_array(r.normal_segment, {nn});
        return d;
      },
      py::arg("xy"), py::arg("offsets"), py::arg("samples_per_edge"), py::arg("sample_tol") = 0.0,
      "Raw medial axis of closed loops (domain on the left): Voronoi vertices, kept edges with\n"
      "samples, reflex normals, as a dict of numpy arrays. Use mbtopo.medial.medial_axis.");
  m.def(
      "contract_chains",
      [](const Index& piece_nodes, const Mask& alive, std::size_t n_nodes) {
        if (piece_nodes.ndim() != 2 || piece_nodes.shape(1) != 2)
          throw ContractError("contract_chains: piece_nodes must be (p, 2)");
        if (alive.ndim() != 1 || alive.shape(0) != piece_nodes.shape(0))
          throw ContractError("contract_chains: alive must be (p,), one flag per piece");
        const std::int64_t* pn = piece_nodes.data();
        const std::uint8_t* al = alive.data();
        const auto np_ = static_cast<std::size_t>(piece_nodes.shape(0));
        MedialChains c;
        {
          py::gil_scoped_release release;
          c = contract_chains(pn, al, np_, n_nodes);
        }
        const auto nc = static_cast<py::ssize_t>(c.piece_offsets.size() - 1);
        const auto nj = static_cast<py::ssize_t>(c.pieces.size());
        py::dict d;
        d["nodes"] = as_array(c.nodes, {nc, 2});
        d["piece_offsets"] = as_array(c.piece_offsets, {nc + 1});
        d["pieces"] = as_array(c.pieces, {nj});
        d["reversed"] = as_array(c.reversed, {nj});
        d["degree"] = as_array(c.degree, {static_cast<py::ssize_t>(n_nodes)});
        return d;
      },
      py::arg("piece_nodes"), py::arg("alive"), py::arg("n_nodes"),
      "Contract the live pieces of a medial graph into chains between nodes of degree other than 2.");
}

}  // namespace mbtopo

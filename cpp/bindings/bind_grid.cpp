// SPDX-License-Identifier: GPL-3.0-or-later
// Elliptic smoothing and the orthogonality repair: declarations and array conversion only
// (logic in cpp/src/elliptic.cpp, cpp/src/repair.cpp).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <cstring>

#include "bindings.hpp"
#include "mbtopo/elliptic.hpp"
#include "mbtopo/errors.hpp"
#include "mbtopo/repair.hpp"

namespace py = pybind11;

namespace mbtopo {
namespace {

using Points = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Index = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
using Flags = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;
using Values = py::array_t<double, py::array::c_style | py::array::forcecast>;

void check_points(const Points& xy, const char* fn) {
  if (xy.ndim() != 2 || xy.shape(1) != 2)
    throw ContractError(std::string(fn) + ": xy must be an (n, 2) array");
}

py::array_t<std::int64_t> to_array(const std::vector<std::int64_t>& v, py::ssize_t cols) {
  const py::ssize_t rows = cols > 0 ? static_cast<py::ssize_t>(v.size()) / cols : v.size();
  py::array_t<std::int64_t> out =
      cols > 0 ? py::array_t<std::int64_t>({rows, cols}) : py::array_t<std::int64_t>(rows);
  if (!v.empty()) std::memcpy(out.mutable_data(), v.data(), v.size() * sizeof(std::int64_t));
  return out;
}

const double* optional_values(const py::object& a, std::size_t n, Values& keep, const char* name) {
  if (a.is_none()) return nullptr;
  keep = a.cast<Values>();
  if (keep.ndim() != 1 || static_cast<std::size_t>(keep.shape(0)) != n)
    throw ContractError(std::string("smooth: ") + name + " must have one value per free node");
  return keep.data();
}

}  // namespace

void bind_grid(py::module_& m) {
  py::class_<Stencil>(m, "Stencil", "Logical 3x3 stencils (E NE N NW W SW S SE) of free nodes.")
      .def(py::init([](const Index& free_nodes, const Index& nbr) {
             if (free_nodes.ndim() != 1 || nbr.ndim() != 2 || nbr.shape(1) != 8 ||
                 nbr.shape(0) != free_nodes.shape(0))
               throw ContractError("Stencil: need free_nodes (m,) and nbr (m, 8)");
             Stencil s;
             s.free_nodes.assign(free_nodes.data(), free_nodes.data() + free_nodes.shape(0));
             s.nbr.assign(nbr.data(), nbr.data() + nbr.size());
             return s;
           }),
           py::arg("free_nodes"), py::arg("nbr"))
      .def_property_readonly("free_nodes", [](const Stencil& s) { return to_array(s.free_nodes, 0); })
      .def_property_readonly("nbr", [](const Stencil& s) { return to_array(s.nbr, 8); })
      .def_property_readonly("irregular", [](const Stencil& s) { return to_array(s.irregular, 0); });

  py::class_<SmoothResult>(m, "SmoothResult")
      .def_readonly("sweeps", &SmoothResult::sweeps)
      .def_readonly("last_change", &SmoothResult::last_change)
      .def_readonly("rejected", &SmoothResult::rejected)
      .def_readonly("halved", &SmoothResult::halved)
      .def_readonly("converged", &SmoothResult::converged)
      .def_readonly("floor_jacobian", &SmoothResult::floor_jacobian)
      .def_readonly("floor_scaled", &SmoothResult::floor_scaled);

  m.def(
      "build_stencil",
      [](const Index& cells, std::int64_t n_nodes, const Flags& fixed) {
        if (cells.ndim() != 2 || cells.shape(1) != 4)
          throw ContractError("build_stencil: cells must be an (n, 4) array");
        if (fixed.ndim() != 1 || fixed.shape(0) != n_nodes)
          throw ContractError("build_stencil: fixed must have one flag per node");
        const std::int64_t* c = cells.data();
        const std::uint8_t* f = fixed.data();
        const std::int64_t nc = cells.shape(0);
        py::gil_scoped_release release;
        return build_stencil(c, nc, n_nodes, f);
      },
      py::arg("cells"), py::arg("n_nodes"), py::arg("fixed"));

  m.def(
      "control_functions",
      [](const Points& xy, const Stencil& st, double clip) {
        check_points(xy, "control_functions");
        const auto m_free = static_cast<py::ssize_t>(st.free_nodes.size());
        py::array_t<double> phi(m_free), psi(m_free);
        for (std::int64_t v : st.nbr)
          if (v < 0 || v >= xy.shape(0)) throw ContractError("control_functions: bad stencil");
        const double* p = xy.data();
        double* a = phi.mutable_data();
        double* b = psi.mutable_data();
        {
          py::gil_scoped_release release;
          control_functions(p, st, clip, a, b);
        }
        return py::make_tuple(phi, psi);
      },
      py::arg("xy"), py::arg("stencil"), py::arg("clip"));

  m.def(
      "smooth",
      [](const Points& xy, const Stencil& st, const py::object& phi, const py::object& psi,
         const py::object& anchor, int max_sweeps, double omega, double tol, bool guard) {
        check_points(xy, "smooth");
        Index ka;
        const std::int64_t* an = nullptr;
        if (!anchor.is_none()) {
          ka = anchor.cast<Index>();
          if (ka.ndim() != 1 || static_cast<std::size_t>(ka.shape(0)) != st.free_nodes.size())
            throw ContractError("smooth: anchor must have one id per free node");
          an = ka.data();
        }
        Values kp, kq;
        const double* p = optional_values(phi, st.free_nodes.size(), kp, "phi");
        const double* q = optional_values(psi, st.free_nodes.size(), kq, "psi");
        py::array_t<double> out({xy.shape(0), py::ssize_t(2)});
        std::memcpy(out.mutable_data(), xy.data(), sizeof(double) * xy.size());
        double* o = out.mutable_data();
        SmoothOptions opt{max_sweeps, omega, tol, guard};
        const std::int64_t n = xy.shape(0);
        SmoothResult r;
        {
          py::gil_scoped_release release;
          r = smooth(o, n, st, p, q, an, opt);
        }
        return py::make_tuple(out, r);
      },
      py::arg("xy"), py::arg("stencil"), py::arg("phi"), py::arg("psi"), py::arg("anchor"),
      py::arg("max_sweeps"),
      py::arg("omega"), py::arg("tol"), py::arg("guard"));

  m.def(
      "jacobi_sweep",
      [](const Points& xy, const Stencil& st, const py::object& phi, const py::object& psi,
         double omega) {
        check_points(xy, "jacobi_sweep");
        Values kp, kq;
        const double* p = optional_values(phi, st.free_nodes.size(), kp, "phi");
        const double* q = optional_values(psi, st.free_nodes.size(), kq, "psi");
        py::array_t<double> out({xy.shape(0), py::ssize_t(2)});
        const double* in = xy.data();
        double* o = out.mutable_data();
        const std::int64_t n = xy.shape(0);
        double change;
        {
          py::gil_scoped_release release;
          change = jacobi_sweep(in, o, n, st, p, q, omega);
        }
        return py::make_tuple(out, change);
      },
      py::arg("xy"), py::arg("stencil"), py::arg("phi"), py::arg("psi"), py::arg("omega"));

  m.def(
      "relax_irregular",
      [](const Points& xy, const Index& cells, const Index& nodes, const Index& ring_ptr,
         const Index& ring_cells, double floor) {
        check_points(xy, "relax_irregular");
        if (cells.ndim() != 2 || cells.shape(1) != 4)
          throw ContractError("relax_irregular: cells must be an (n, 4) array");
        if (nodes.ndim() != 1 || ring_ptr.ndim() != 1 || ring_cells.ndim() != 1 ||
            ring_ptr.shape(0) != nodes.shape(0) + 1)
          throw ContractError("relax_irregular: need nodes (m,), ring_ptr (m + 1,) and ring_cells");
        const std::int64_t* rp = ring_ptr.data();
        if (rp[0] != 0 || rp[nodes.shape(0)] != ring_cells.shape(0))
          throw ContractError("relax_irregular: ring_ptr must run from 0 to len(ring_cells)");
        const std::int64_t n = xy.shape(0);
        py::array_t<double> out({n, py::ssize_t(2)});
        std::memcpy(out.mutable_data(), xy.data(), sizeof(double) * xy.size());
        double* o = out.mutable_data();
        std::int64_t moved;
        {
          py::gil_scoped_release release;
          moved = relax_irregular(o, n, cells.data(), cells.shape(0), nodes.data(), nodes.shape(0), rp,
                                  ring_cells.data(), floor);
        }
        return py::make_tuple(out, moved);
      },
      py::arg("xy"), py::arg("cells"), py::arg("nodes"), py::arg("ring_ptr"), py::arg("ring_cells"),
      py::arg("floor"));

  py::class_<RepairResult>(m, "RepairResult")
      .def_readonly("moves", &RepairResult::moves)
      .def_readonly("rounds", &RepairResult::rounds)
      .def_readonly("cleared", &RepairResult::cleared);

  m.def(
      "repair_orthogonality",
      [](const Points& xy, const Index& onode, const Index& four, const Index& cells,
         const Flags& movable, const Index& pivot, double limit_free, double limit_all,
         double floor_jacobian, double floor_sine, int rounds, int iterations, double min_step) {
        check_points(xy, "repair_orthogonality");
        const std::int64_t n = xy.shape(0);
        if (onode.ndim() != 1 || four.ndim() != 2 || four.shape(1) != 4 || four.shape(0) != onode.shape(0))
          throw ContractError("repair_orthogonality: need onode (m,) and four (m, 4)");
        if (cells.ndim() != 2 || cells.shape(1) != 4)
          throw ContractError("repair_orthogonality: cells must be an (n, 4) array");
        if (movable.ndim() != 1 || movable.shape(0) != n || pivot.ndim() != 1 || pivot.shape(0) != n)
          throw ContractError("repair_orthogonality: movable and pivot need one value per node");
        auto in_range = [n](const Index& a, std::int64_t lo) {
          const std::int64_t* p = a.data();
          return std::all_of(p, p + a.size(), [n, lo](std::int64_t v) { return v >= lo && v < n; });
        };
        if (!in_range(onode, 0) || !in_range(four, 0) || !in_range(cells, 0) || !in_range(pivot, -1))
          throw ContractError("repair_orthogonality: node id out of range");
        py::array_t<double> out({n, py::ssize_t(2)});
        std::memcpy(out.mutable_data(), xy.data(), sizeof(double) * xy.size());
        RepairOptions opt{limit_free, limit_all, floor_jacobian, floor_sine, rounds, iterations, min_step};
        double* o = out.mutable_data();
        RepairResult r;
        {
          py::gil_scoped_release release;
          r = repair_orthogonality(o, n, onode.data(), four.data(), onode.shape(0), cells.data(),
                                   cells.shape(0), movable.data(), pivot.data(), opt);
        }
        return py::make_tuple(out, r);
      },
      py::arg("xy"), py::arg("onode"), py::arg("four"), py::arg("cells"), py::arg("movable"),
      py::arg("pivot"), py::arg("limit_free"), py::arg("limit_all"), py::arg("floor_jacobian"),
      py::arg("floor_sine"), py::arg("rounds"), py::arg("iterations"), py::arg("min_step"));
}

}  // namespace mbtopo

// SPDX-License-Identifier: GPL-3.0-or-later
// Bindings of the topology-processing kernel: array conversion, GIL release, progress relay.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "bindings.hpp"
#include "mbtopo/cost.hpp"
#include "mbtopo/errors.hpp"
#include "mbtopo/optimise.hpp"
#include "mbtopo/validity.hpp"

namespace py = pybind11;

namespace mbtopo {

namespace {

template <class T>
std::vector<T> take(const py::dict& d, const char* key, std::vector<py::ssize_t> shape) {
  if (!d.contains(key)) throw ContractError(std::string("kernel arrays: missing '") + key + "'");
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(d[key]);
  if (!a) throw ContractError(std::string("kernel arrays: '") + key + "' is not an array");
  if (a.ndim() != py::ssize_t(shape.size())) throw ContractError(std::string("kernel arrays: '") + key + "' has the wrong rank");
  for (size_t k = 0; k < shape.size(); ++k)
    if (shape[k] >= 0 && a.shape(k) != shape[k])
      throw ContractError(std::string("kernel arrays: '") + key + "' has the wrong shape");
  return std::vector<T>(a.data(), a.data() + a.size());
}

TopologyArrays to_arrays(const py::dict& d) {
  TopologyArrays t;
  auto pts = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(d["points"]);
  if (!pts || pts.ndim() != 3 || pts.shape(2) != 2) throw ContractError("kernel arrays: 'points' must be (nc, p, 2)");
  t.nc = pts.shape(0);
  t.p = pts.shape(1);
  auto vxy = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(d["vertex_xy"]);
  if (!vxy || vxy.ndim() != 2 || vxy.shape(1) != 2) throw ContractError("kernel arrays: 'vertex_xy' must be (nv, 2)");
  t.nv = vxy.shape(0);
  auto bc = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(d["block_corners"]);
  if (!bc || bc.ndim() != 2 || bc.shape(1) != 4) throw ContractError("kernel arrays: 'block_corners' must be (nb, 4)");
  t.nb = bc.shape(0);
  t.points = take<double>(d, "points", {t.nc, t.p, 2});
  t.vertex_xy = take<double>(d, "vertex_xy", {t.nv, 2});
  t.curve_interior = take<uint8_t>(d, "curve_interior", {t.nc});
  t.curve_ends = take<int64_t>(d, "curve_ends", {t.nc, 2});
  t.vertex_free = take<uint8_t>(d, "vertex_free", {t.nv});
  t.block_corners = take<int64_t>(d, "block_corners", {t.nb, 4});
  t.block_sides = take<int64_t>(d, "block_sides", {t.nb, 4, 2});
  if (d.contains("end_tangent") && !d["end_tangent"].is_none())
    t.end_tangent = take<double>(d, "end_tangent", {t.nc, 2, 2});
  if (d.contains("corner_target") && !d["corner_target"].is_none())
    t.corner_target = take<double>(d, "corner_target", {t.nb, 4});
  if (d.contains("vertex_slide") && !d["vertex_slide"].is_none()) {  // slide_boundary=True
    t.vertex_slide = take<uint8_t>(d, "vertex_slide", {t.nv});
    t.vertex_loop = take<int64_t>(d, "vertex_loop", {t.nv});
    t.vertex_s = take<double>(d, "vertex_s", {t.nv});
    t.slide_back = take<double>(d, "slide_back", {t.nv});
    t.slide_fwd = take<double>(d, "slide_fwd", {t.nv});
    t.curve_min_arc = take<double>(d, "curve_min_arc", {t.nc});
    t.loop_off = take<int64_t>(d, "loop_off", {-1});
    t.loop_xy = take<double>(d, "loop_xy", {-1, 2});
    t.loop_s = take<double>(d, "loop_s", {-1});
  }
  return t;
}

// `degrees` and the expansion form travel together as one int: bit 0 degrees, bit 1 log form.
CostWeights weights(double kv, double ks, double ke, int flags) {
  return CostWeights{kv, ks, ke, (flags & 1) != 0, (flags & 2) ? Expansion::log : Expansion::paper};
}

py::array_t<double> vec(const std::vector<double>& v) {
  py::array_t<double> a(py::ssize_t(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::dict cost_dict(const CostModel& m, const CostWeights& w, double eps, std::optional<std::vector<double>> abar,
                   std::optional<std::vector<double>> bbar) {
  std::vector<double> a, b, ccs, cce, kc, kt;
  CostModel::Totals t;
  {
    py::gil_scoped_release release;
    m.scales(m.arrays().points.data(), a, b);
    if (abar) a = *abar;
    if (bbar) b = *bbar;
    t = m.evaluate(m.arrays().points.data(), w, a, b, eps, &ccs, &cce, &kc, &kt);
  }
  py::dict r;
  r["total"] = t.total;
  r["cv"] = t.cv;
  r["cs"] = t.cs;
  r["ce"] = t.ce;
  r["curve_cs"] = vec(ccs);
  r["curve_ce"] = vec(cce);
  r["corner_cost"] = vec(kc);
  r["corner_theta"] = vec(kt);
  std::vector<double> kb, kk;
  for (const Corner& k : m.corners()) {
    kb.push_back(double(k.block));
    kk.push_back(double(k.corner));
  }
  r["corner_block"] = vec(kb);
  r["corner_index"] = vec(kk);
  r["abar"] = vec(a);
  r["bbar"] = vec(b);
  return r;
}

}  // namespace

void bind_process(py::module_& m) {
  m.def(
      "process_cost",
      [](const py::dict& arrays, double kv, double ks, double ke, int flags, double eps,
         std::optional<std::vector<double>> abar, std::optional<std::vector<double>> bbar) {
        CostModel model(to_arrays(arrays));
        if ((abar && int64_t(abar->size()) != model.nc()) || (bbar && int64_t(bbar->size()) != model.nc()))
          throw ContractError("process_cost: abar/bbar must have one entry per curve");
        return cost_dict(model, weights(kv, ks, ke, flags), eps, abar, bbar);
      },
      py::arg("arrays"), py::arg("kv"), py::arg("ks"), py::arg("ke"), py::arg("flags"), py::arg("eps") = 0.0,
      py::arg("abar") = py::none(), py::arg("bbar") = py::none(),
      "C_t and its terms, per curve and per corner (abar, bbar from the shape unless given).");
  m.def(
      "process_gradient",
      [](const py::dict& arrays, double kv, double ks, double ke, int flags, double eps) {
        CostModel model(to_arrays(arrays));
        std::vector<double> a, b;
        py::array_t<double> g({model.nc(), model.p(), int64_t(2)});
        double* gp = g.mutable_data();
        double v;
        {
          py::gil_scoped_release release;
          model.scales(model.arrays().points.data(), a, b);
          v = model.gradient(model.arrays().points.data(), weights(kv, ks, ke, flags), a, b, eps, gp);
        }
        return py::make_tuple(v, g);
      },
      py::arg("arrays"), py::arg("kv"), py::arg("ks"), py::arg("ke"), py::arg("flags"), py::arg("eps"),
      "Smoothed C_t (abar, bbar frozen at the given shape) and its gradient wrt every point entry.");
  m.def(
      "process_check_moves",
      [](const py::dict& arrays, double kv, double ks, double ke, int flags, uint64_t seed, int64_t n) {
        CostModel model(to_arrays(arrays));
        std::vector<std::array<double, 2>> r;
        {
          py::gil_scoped_release release;
          r = check_moves(model, weights(kv, ks, ke, flags), seed, n);
        }
        py::array_t<double> a({int64_t(r.size()), int64_t(2)});
        std::copy(&r[0][0], &r[0][0] + 2 * r.size(), a.mutable_data());
        return a;
      },
      py::arg("arrays"), py::arg("kv"), py::arg("ks"), py::arg("ke"), py::arg("flags"), py::arg("seed"),
      py::arg("n"), "Test support: (incremental delta, full re-evaluation delta) of n random trial moves.");
  m.def(
      "process_diagnostics",
      [](const py::dict& arrays) {
        CostModel model(to_arrays(arrays));
        Diagnostics d;
        {
          py::gil_scoped_release release;
          d = diagnose(model, model.arrays().points.data());
        }
        py::dict r;
        r["crossings"] = d.crossings;
        r["hairpins"] = d.hairpins;
        r["kinks"] = d.kinks;
        r["uturns"] = d.uturns;
        r["min_block_area"] = d.min_block_area;
        r["min_subquad_area"] = d.min_subquad_area;
        r["min_block"] = d.min_block;
        r["min_subquad_block"] = d.min_subquad_block;
        r["min_subquad_side"] = d.min_subquad_side;
        return r;
      },
      py::arg("arrays"), "Crossings, hairpins, kinks, u-turns, smallest block area and sub-quad area.");
  m.def(
      "process_invalid_curves",
      [](const py::dict& arrays) {
        CostModel model(to_arrays(arrays));
        std::vector<int64_t> c;
        {
          py::gil_scoped_release release;
          c = invalid_curves(model, model.arrays().points.data());
        }
        py::array_t<int64_t> a(int64_t(c.size()));
        std::copy(c.begin(), c.end(), a.mutable_data());
        return a;
      },
      py::arg("arrays"),
      "The curves that make the points invalid (sides of a block or sub-quad whose area is not "
      "positive, both curves of every crossing), each once per reason; empty iff valid.");
  m.def(
      "topology_contacts",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& points,
         const py::array_t<uint8_t, py::array::c_style | py::array::forcecast>& closed, int64_t limit) {
        if (points.ndim() != 3 || points.shape(2) != 2)
          throw ContractError("topology_contacts: points must be an (nc, p, 2) array");
        if (closed.ndim() != 1 || closed.shape(0) != points.shape(0))
          throw ContractError("topology_contacts: closed needs one flag per curve");
        const double* xp = points.data();
        if (!std::all_of(xp, xp + points.size(), [](double v) { return std::isfinite(v); }))
          throw ContractError("topology_contacts: points must be finite");
        std::vector<int64_t> r;
        {
          py::gil_scoped_release release;
          r = find_contacts(points.data(), points.shape(0), points.shape(1), closed.data(), limit);
        }
        py::array_t<int64_t> a({int64_t(r.size() / 2), int64_t(2)});
        std::copy(r.begin(), r.end(), a.mutable_data());
        return a;
      },
      py::arg("points"), py::arg("closed"), py::arg("limit"),
      "Pairs (s1 < s2) of curve segments (c * (p - 1) + k) that meet where they should not, at most "
      "limit (mbtopo.topology.validate.find_crossings).");
  m.def(
      "process_optimise",
      [](const py::dict& arrays, double kv, double ks, double ke, int flags, int method, uint64_t seed,
         int64_t trials, int64_t refresh_every, bool respace, bool early_stop, double conv_rel, double eps,
         int64_t outer, int64_t inner, double d_scale, double progress_seconds, py::object progress,
         int64_t lbfgs_window, double lbfgs_tol, bool lbfgs_scaled) {
        CostModel model(to_arrays(arrays));
        ProcessOptions o;
        o.method = Method(method);
        o.seed = seed;
        o.trials = trials;
        o.refresh_every = refresh_every;
        o.respace = respace;
        o.early_stop = early_stop;
        o.conv_rel = conv_rel;
        o.eps = eps;
        o.outer_iterations = outer;
        o.inner_iterations = inner;
        o.d_scale = d_scale;
        o.progress_seconds = progress_seconds;
        o.lbfgs_window = lbfgs_window;
        o.lbfgs_tol = lbfgs_tol;
        o.lbfgs_scaled = lbfgs_scaled;
        std::optional<py::error_already_set> failure;
        bool interrupted = false;
        ProgressFn relay = [&](int64_t t, int64_t acc, double c) -> bool {
          py::gil_scoped_acquire gil;
          try {
            if (!progress.is_none() && progress(t, acc, c).is(py::bool_(false))) return false;
            if (PyErr_CheckSignals() != 0) throw py::error_already_set();
          } catch (py::error_already_set& e) {
            if (e.matches(PyExc_KeyboardInterrupt))
              interrupted = true;
            else
              failure.emplace(std::move(e));
            return false;
          }
          return true;
        };
        ProcessResult r;
        {
          py::gil_scoped_release release;
          r = process(model, weights(kv, ks, ke, flags), o, relay);
        }
        if (failure) throw *failure;
        py::array_t<double> pts({model.nc(), model.p(), int64_t(2)});
        std::copy(r.points.begin(), r.points.end(), pts.mutable_data());
        py::array_t<double> hist({int64_t(r.history.size()), int64_t(5)});
        double* h = hist.mutable_data();
        for (const HistoryRow& row : r.history) {
          *h++ = double(row.trial);
          *h++ = row.cv;
          *h++ = row.cs;
          *h++ = row.ce;
          *h++ = row.total;
        }
        py::dict d;
        d["points"] = pts;
        d["vertex_s"] = vec(r.vertex_s);
        d["history"] = hist;
        d["trials"] = r.trials;
        d["accepted"] = r.accepted;
        d["refreshes"] = r.refreshes;
        d["rejected_invalid"] = r.rejected_invalid;
        d["status"] = interrupted ? std::string("interrupted") : r.status;
        return d;
      },
      py::arg("arrays"), py::arg("kv"), py::arg("ks"), py::arg("ke"), py::arg("flags"), py::arg("method"),
      py::arg("seed"), py::arg("trials"), py::arg("refresh_every"), py::arg("respace"), py::arg("early_stop"),
      py::arg("conv_rel"), py::arg("eps"), py::arg("outer"), py::arg("inner"), py::arg("d_scale"),
      py::arg("progress_seconds"), py::arg("progress"), py::arg("lbfgs_window"), py::arg("lbfgs_tol"),
      py::arg("lbfgs_scaled") = true,
      "One whole optimisation run (GIL released; progress relayed at a coarse interval).");
}

}  // namespace mbtopo

// SPDX-License-Identifier: GPL-3.0-or-later
// L-BFGS on the smoothed cost: interior points move along normals frozen per outer iteration,
// free vertices carry their curves with weights (1 - s); abar, bbar frozen per outer iteration;
// every line-search step that would fold or cross is cut back.
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>

#include "mbtopo/errors.hpp"
#include "mbtopo/optimise.hpp"
#include "mbtopo/validity.hpp"
#include "trial_engine.hpp"

namespace mbtopo {

namespace {
using Clock = std::chrono::steady_clock;
constexpr double kDeg = 180.0 / 3.14159265358979323846;

// The linear map from the degrees of freedom z to the points x = x0 + J z.
struct Dofs {
  const CostModel& m;
  const TrialEngine& e;
  int64_t p, n_point, n;
  std::vector<double> x0;
  Dofs(const CostModel& model, const TrialEngine& eng)
      : m(model), e(eng), p(model.p()),
        n_point(int64_t(model.interior_curves().size()) * (model.p() - 2)),
        n(n_point + 2 * int64_t(model.free_vertices().size())), x0(eng.x) {}
  void apply(const std::vector<double>& z, std::vector<double>& x) const {
    x = x0;
    int64_t d = 0;
    for (int64_t c : m.interior_curves())
      for (int64_t j = 1; j + 1 < p; ++j, ++d) {
        const double* nn = &e.normal[(c * p + j) * 2];
        x[(c * p + j) * 2] += z[d] * nn[0];
        x[(c * p + j) * 2 + 1] += z[d] * nn[1];
      }
    for (int64_t v : m.free_vertices()) {
      double dx = z[d++], dy = z[d++];
      for (int64_t ce : m.vertex_curve_ends(v)) {
        int64_t c = ce / 2;
        bool at_end = ce % 2 == 1;
        for (int64_t k = 0; k + 1 < p; ++k) {
          double wt = 1.0 - double(k) / double(p - 1);
          int64_t j = at_end ? p - 1 - k : k;
          x[(c * p + j) * 2] += wt * dx;
          x[(c * p + j) * 2 + 1] += wt * dy;
        }
      }
    }
  }
  void pull_back(const std::vector<double>& gx, std::vector<double>& gz) const {
    gz.assign(n, 0.0);
    int64_t d = 0;
    for (int64_t c : m.interior_curves())
      for (int64_t j = 1; j + 1 < p; ++j, ++d) {
        const double* nn = &e.normal[(c * p + j) * 2];
        gz[d] = gx[(c * p + j) * 2] * nn[0] + gx[(c * p + j) * 2 + 1] * nn[1];
      }
    for (int64_t v : m.free_vertices()) {
      double sx = 0, sy = 0;
      for (int64_t ce : m.vertex_curve_ends(v)) {
        int64_t c = ce / 2;
        bool at_end = ce % 2 == 1;
        for (int64_t k = 0; k + 1 < p; ++k) {
          double wt = 1.0 - double(k) / double(p - 1);
          int64_t j = at_end ? p - 1 - k : k;
          sx += wt * gx[(c * p + j) * 2];
          sy += wt * gx[(c * p + j) * 2 + 1];
        }
      }
      gz[d++] = sx;
      gz[d++] = sy;
    }
  }
};

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}
}  // namespace

ProcessResult lbfgs_process(const CostModel& model, const CostWeights& w, const ProcessOptions& opt,
                            const ProgressFn& progress) {
  ProcessResult res;
  TrialEngine e(model, w, model.arrays().points);
  e.refresh(opt.respace);
  ++res.refreshes;
  res.history.push_back({0, e.cv, e.cs, e.ce, e.total()});
  res.status = "converged";
  const double eps = w.degrees ? opt.eps * kDeg : opt.eps;
  const int64_t nx = model.nc() * model.p() * 2;
  std::vector<double> gx(nx), x, gz, z, zt, xt, gzt, dir;
  auto t_last = Clock::now();
  int64_t iters = 0;
  double prev_outer = e.total();
  double best_cost = e.total();  // C_t right after a refresh: abar, bbar of that shape
  std::vector<double> best_x = e.x;
  bool stop = false;
  for (int64_t outer = 0; outer < opt.outer_iterations && !stop; ++outer) {
    Dofs dofs(model, e);
    if (dofs.n == 0) break;
    double hmin = std::numeric_limits<double>::infinity();
    for (int64_t c : model.interior_curves()) hmin = std::min(hmin, e.spacing[c]);
    z.assign(dofs.n, 0.0);
    dofs.apply(z, x);
    double f = model.gradient(x.data(), w, e.abar, e.bbar, eps, gx.data());
    const double fscale = 1.0 / std::max(std::fabs(f), 1e-300);
    dofs.pull_back(gx, gz);
    std::deque<std::vector<double>> S, Y;
    std::deque<double> R;
    int calm = 0;
    for (int64_t it = 0; it < opt.inner_iterations; ++it) {
      // two-loop recursion
      dir = gz;
      std::vector<double> alpha(S.size());
      for (int64_t k = int64_t(S.size()) - 1; k >= 0; --k) {
        alpha[k] = R[k] * dot(S[k], dir);
        for (size_t i = 0; i < dir.size(); ++i) dir[i] -= alpha[k] * Y[k][i];
      }
      if (!S.empty()) {
        double g = dot(S.back(), Y.back()) / dot(Y.back(), Y.back());
        for (double& v : dir) v *= g;
      }
      for (size_t k = 0; k < S.size(); ++k) {
        double b = R[k] * dot(Y[k], dir);
        for (size_t i = 0; i < dir.size(); ++i) dir[i] += S[k][i] * (alpha[k] - b);
      }
      for (double& v : dir) v = -v;
      double slope = dot(dir, gz);
      if (!(slope < 0)) {  // not a descent direction: restart with steepest descent
        S.clear(); Y.clear(); R.clear();
        dir = gz;
        for (double& v : dir) v = -v;
        slope = dot(dir, gz);
      }
      double step = 1.0;
      if (S.empty()) {  // first step: move at most a tenth of the smallest spacing
        double mx = 0;
        for (double v : dir) mx = std::max(mx, std::fabs(v));
        step = mx > 0 ? 0.1 * hmin / mx : 0.0;
      }
      bool found = false;
      double ft = f;
      for (int cut = 0; cut < 40 && step > 0; ++cut, step *= 0.5) {
        zt = z;
        for (size_t i = 0; i < zt.size(); ++i) zt[i] += step * dir[i];
        dofs.apply(zt, xt);
        if (!is_valid(model, xt.data())) continue;
        ft = model.gradient(xt.data(), w, e.abar, e.bbar, eps, gx.data());
        if (ft <= f + 1e-4 * step * slope) {
          found = true;
          break;
        }
      }
      if (!found) break;
      dofs.pull_back(gx, gzt);
      std::vector<double> s(dofs.n), y(dofs.n);
      for (int64_t i = 0; i < dofs.n; ++i) {
        s[i] = zt[i] - z[i];
        y[i] = gzt[i] - gz[i];
      }
      double sy = dot(s, y);
      if (sy > 1e-300) {
        S.push_back(s);
        Y.push_back(y);
        R.push_back(1.0 / sy);
        if (S.size() > 8) { S.pop_front(); Y.pop_front(); R.pop_front(); }
      }
      double rel = (f - ft) * fscale;
      z.swap(zt);
      gz.swap(gzt);
      f = ft;
      ++iters;
      calm = rel < 1e-11 ? calm + 1 : 0;
      if (calm >= 3) break;
      if (progress) {
        auto now = Clock::now();
        if (std::chrono::duration<double>(now - t_last).count() >= opt.progress_seconds) {
          t_last = now;
          if (!progress(iters, iters, f)) {
            res.status = "interrupted";
            stop = true;
            break;
          }
        }
      }
    }
    dofs.apply(z, x);
    e.x = x;
    e.mark_all_dirty();
    e.refresh(opt.respace && !stop);
    ++res.refreshes;
    res.history.push_back({iters, e.cv, e.cs, e.ce, e.total()});
    double now_cost = e.total();
    if (now_cost < best_cost) {
      best_cost = now_cost;
      best_x = e.x;
    }
    if (std::fabs(prev_outer - now_cost) <= 1e-9 * std::fabs(now_cost)) break;
    prev_outer = now_cost;
  }
  res.trials = iters;
  res.accepted = iters;
  if (best_cost < e.total()) {
    e.x = best_x;
    e.mark_all_dirty();
    e.refresh(false);
    res.history.push_back({iters, e.cv, e.cs, e.ce, e.total()});  // the state returned
  }
  res.points = e.x;
  return res;
}

}  // namespace mbtopo

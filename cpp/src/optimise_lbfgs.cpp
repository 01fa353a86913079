// SPDX-License-Identifier: GPL-3.0-or-later
// L-BFGS on the smoothed cost: interior points move along normals frozen per outer iteration,
// free vertices carry their curves with weights (1 - s); abar, bbar frozen per outer iteration;
// every line-search step that would fold or cross is cut back.
#include <chrono>
#include <cmath>
#include <algorithm>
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
  int64_t p, n_point, n_slide0, n;
  std::vector<double> x0;
  std::vector<double> lo, hi;  // limits of the slide dofs in this outer iteration
  Dofs(const CostModel& model, const TrialEngine& eng)
      : m(model), e(eng), p(model.p()),
        n_point(int64_t(model.interior_curves().size()) * (model.p() - 2)),
        n_slide0(n_point + 2 * int64_t(model.free_vertices().size())),
        n(n_slide0 + int64_t(model.slide_vertices().size())), x0(eng.x) {
    // A slide dof moves one vertex along its loop by z (arclength). Limits: the features
    // (slide_back/fwd) and the least arc of its two exterior curves; an arc between two
    // sliding vertices gives each of them half its slack, so any z within the limits is valid.
    const TopologyArrays& t = m.arrays();
    for (const SlideVertex& sv : m.slide_vertices()) {
      double arc_b = m.loop_wrap(sv.loop, e.sl.s[sv.v] - e.sl.s[sv.u]);
      double arc_a = m.loop_wrap(sv.loop, e.sl.s[sv.w] - e.sl.s[sv.v]);
      double sb = arc_b - t.curve_min_arc[sv.before], sa = arc_a - t.curve_min_arc[sv.after];
      if (m.slide_index(sv.u) >= 0) sb *= 0.5;
      if (m.slide_index(sv.w) >= 0) sa *= 0.5;
      lo.push_back(std::min(0.0, std::max(-sb, -t.slide_back[sv.v] - e.sl.d[sv.v])));
      hi.push_back(std::max(0.0, std::min(sa, t.slide_fwd[sv.v] - e.sl.d[sv.v])));
    }
  }
  // The length scale of each dof, the spacing of its curve (of the shortest of its interior
  // curves for a vertex): with lbfgs_scaled, L-BFGS runs in z / scale, so that far-field
  // curves up to 17 000 times longer than wall-side ones (the automatic 30P-30N) are not left
  // behind by steps set for the short ones (a diagonal preconditioner; the problem is the same).
  std::vector<double> scale() const {
    std::vector<double> out(n, 0.0);
    int64_t d = 0;
    for (int64_t c : m.interior_curves())
      for (int64_t j = 1; j + 1 < p; ++j) out[d++] = e.spacing[c];
    auto at_vertex = [&](int64_t v) {
      double h = std::numeric_limits<double>::infinity();
      for (int64_t ce : m.vertex_curve_ends(v))
        if (m.interior(ce / 2)) h = std::min(h, e.spacing[ce / 2]);
      return h;
    };
    for (int64_t v : m.free_vertices()) {
      const double h = at_vertex(v);
      out[d++] = h;
      out[d++] = h;
    }
    for (const SlideVertex& sv : m.slide_vertices()) out[d++] = at_vertex(sv.v);
    for (double& h : out)
      if (!(h > 0.0) || !std::isfinite(h)) h = 1.0;
    return out;
  }
  // A slide dof at a limit with the gradient pushing it out is held there (its gradient
  // component zeroed): the projected gradient, so L-BFGS does not stall against the limit.
  void hold(const std::vector<double>& z, std::vector<double>& gz) const {
    for (size_t k = 0; k < lo.size(); ++k) {
      size_t i = n_slide0 + k;
      if ((z[i] <= lo[k] && gz[i] > 0.0) || (z[i] >= hi[k] && gz[i] < 0.0)) gz[i] = 0.0;
    }
  }
  void project(std::vector<double>& z) const {
    for (size_t k = 0; k < lo.size(); ++k) z[n_slide0 + k] = std::clamp(z[n_slide0 + k], lo[k], hi[k]);
  }
  // Vertex arclengths under z (only sliding vertices differ from the engine's).
  void slide_s(const std::vector<double>& z, std::vector<double>& s) const {
    s = e.sl.s;
    const auto& sv = m.slide_vertices();
    for (size_t k = 0; k < sv.size(); ++k)
      if (z[n_slide0 + k] != 0.0) s[sv[k].v] = m.loop_wrap(sv[k].loop, e.sl.s[sv[k].v] + z[n_slide0 + k]);
  }
  // Exterior curve c re-sampled from its loop between the arclengths of its ends.
  void resample_exterior(int64_t c, const TrialEngine::SlideState& st, std::vector<double>& x) const {
    const TopologyArrays& t = m.arrays();
    const int64_t a = t.curve_ends[2 * c], b = t.curve_ends[2 * c + 1], lp = t.vertex_loop[a];
    const double arc = m.loop_wrap(lp, st.s[b] - st.s[a]);
    double* q = &x[c * p * 2];
    q[0] = st.xy[2 * a];
    q[1] = st.xy[2 * a + 1];
    for (int64_t k = 1; k + 1 < p; ++k) m.loop_point(lp, st.s[a] + arc * double(k) / double(p - 1), q + 2 * k);
    q[2 * p - 2] = st.xy[2 * b];
    q[2 * p - 1] = st.xy[2 * b + 1];
  }
  // x = x0 + J z; with sliding vertices also their new state (s, offsets, coordinates, tangents).
  void apply(const std::vector<double>& z, std::vector<double>& x, TrialEngine::SlideState* st = nullptr) const {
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
    const auto& svs = m.slide_vertices();
    if (svs.empty()) return;
    TrialEngine::SlideState local;
    TrialEngine::SlideState& S = st ? *st : local;
    S = e.sl;
    bool any = false;
    for (size_t k = 0; k < svs.size(); ++k, ++d) {
      if (z[d] == 0.0) continue;
      any = true;
      const SlideVertex& sv = svs[k];
      const int64_t v = sv.v;
      S.s[v] = m.loop_wrap(sv.loop, e.sl.s[v] + z[d]);
      S.d[v] = e.sl.d[v] + z[d];
      double P[2];
      m.loop_point(sv.loop, S.s[v], P);
      const double dx = P[0] - e.sl.xy[2 * v], dy = P[1] - e.sl.xy[2 * v + 1];
      S.xy[2 * v] = P[0];
      S.xy[2 * v + 1] = P[1];
      for (int64_t ce : m.vertex_curve_ends(v)) {
        int64_t c = ce / 2;
        if (!m.interior(c)) continue;
        bool at_end = ce % 2 == 1;
        for (int64_t kk = 1; kk + 1 < p; ++kk) {
          double wt = 1.0 - double(kk) / double(p - 1);
          int64_t j = at_end ? p - 1 - kk : kk;
          x[(c * p + j) * 2] += wt * dx;
          x[(c * p + j) * 2 + 1] += wt * dy;
        }
        int64_t j = at_end ? p - 1 : 0;
        x[(c * p + j) * 2] = P[0];
        x[(c * p + j) * 2 + 1] = P[1];
      }
      if (!S.etan.empty()) {
        double T[2];
        if (!std::isnan(S.etan[4 * sv.after])) {
          m.loop_tangent(sv.loop, S.s[v], +1, T);
          S.etan[4 * sv.after] = T[0];
          S.etan[4 * sv.after + 1] = T[1];
        }
        if (!std::isnan(S.etan[4 * sv.before + 2])) {
          m.loop_tangent(sv.loop, S.s[v], -1, T);
          S.etan[4 * sv.before + 2] = -T[0];
          S.etan[4 * sv.before + 3] = -T[1];
        }
      }
    }
    if (!any) return;
    d = n_slide0;
    for (size_t k = 0; k < svs.size(); ++k, ++d)
      if (z[d] != 0.0) {
        resample_exterior(svs[k].before, S, x);
        resample_exterior(svs[k].after, S, x);
      }
  }
  void pull_back(const std::vector<double>& gx, std::vector<double>& gz, const std::vector<double>& z) const {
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
    // slide dofs: d x / d z along the loop (one-sided: the tangent of the segment after each
    // point's arclength; exact wall tangents are piecewise constant in z, so no term)
    const auto& svs = m.slide_vertices();
    if (svs.empty()) return;
    std::vector<double> s;
    slide_s(z, s);
    auto along = [&](int64_t lp, double sk, const double* g) {
      double T[2];
      m.loop_tangent(lp, sk, +1, T);
      return g[0] * T[0] + g[1] * T[1];
    };
    const TopologyArrays& t = m.arrays();
    for (size_t k = 0; k < svs.size(); ++k, ++d) {
      const SlideVertex& sv = svs[k];
      const int64_t v = sv.v, lp = sv.loop;
      double g = 0.0;
      for (int64_t ce : m.vertex_curve_ends(v)) {
        int64_t c = ce / 2;
        if (!m.interior(c)) continue;
        bool at_end = ce % 2 == 1;
        for (int64_t kk = 0; kk + 1 < p; ++kk) {
          double wt = 1.0 - double(kk) / double(p - 1);
          int64_t j = at_end ? p - 1 - kk : kk;
          g += wt * along(lp, s[v], &gx[(c * p + j) * 2]);
        }
      }
      const double arc_a = m.loop_wrap(lp, s[sv.w] - s[v]);
      for (int64_t j = 0; j + 1 < p; ++j) {
        double f = double(j) / double(p - 1);
        g += (1.0 - f) * along(lp, s[v] + arc_a * f, &gx[(sv.after * p + j) * 2]);
      }
      const double su = s[t.curve_ends[2 * sv.before]];
      const double arc_b = m.loop_wrap(lp, s[v] - su);
      for (int64_t j = 1; j < p; ++j) {
        double f = double(j) / double(p - 1);
        g += f * along(lp, j + 1 == p ? s[v] : su + arc_b * f, &gx[(sv.before * p + j) * 2]);
      }
      gz[d] = g;
    }
  }
};

// A line search that needs this many halvings because of invalid trial points is blocked.
constexpr int kBlockedCuts = 4;

// The degrees of freedom held at zero for the rest of an outer iteration because they move a
// curve that takes part in what makes a trial point invalid (a crossing, a folded block or
// sub-quad, a new hairpin or kink, a reflex corner). Without this, one block closing up
// against a neighbour stops the line search for every other degree of freedom (measured:
// L-BFGS "converged" at 3.3 times the cost random search reaches on a 213-block automatic
// topology).
struct Frozen {
  const CostModel& m;
  const Dofs& dofs;
  std::vector<char> held;
  std::vector<int64_t> point_base, vertex_base, start_hairpins, start_kinks, start_uturns;
  Frozen(const CostModel& model, const Dofs& d, const double* x)
      : m(model), dofs(d), held(size_t(d.n), 0), point_base(size_t(model.nc()), -1),
        vertex_base(size_t(model.arrays().nv), -1), start_hairpins(size_t(model.nc()), 0),
        start_kinks(size_t(model.nc()), 0), start_uturns(size_t(model.nc()), 0) {
    int64_t k = 0;
    for (int64_t c : m.interior_curves()) {
      point_base[c] = k++ * (m.p() - 2);
      const Turns t = curve_turns(m, x, c);
      start_hairpins[c] = t.hairpins;
      start_kinks[c] = t.kinks;
      start_uturns[c] = t.uturns;
    }
    k = 0;
    for (int64_t v : m.free_vertices()) vertex_base[v] = d.n_point + 2 * k++;
  }
  int64_t mark(int64_t i) {
    if (held[i]) return 0;
    held[i] = 1;
    return 1;
  }
  // Holds every dof that moves a point of curve c.
  int64_t hold_curve(int64_t c) {
    int64_t added = 0;
    if (point_base[c] >= 0)
      for (int64_t j = 0; j + 2 < m.p(); ++j) added += mark(point_base[c] + j);
    for (int e = 0; e < 2; ++e) added += hold_vertex(m.arrays().curve_ends[2 * c + e]);
    return added;
  }
  int64_t hold_vertex(int64_t v) {
    int64_t added = 0;
    if (vertex_base[v] >= 0) added += mark(vertex_base[v]) + mark(vertex_base[v] + 1);
    if (m.slide_index(v) >= 0) added += mark(dofs.n_slide0 + m.slide_index(v));
    return added;
  }
  // Holds the dofs that set corner k's angle: its vertex and the two points next to it on
  // each of its curves (what the C_v tangent takes).
  int64_t hold_corner(int64_t k) {
    const Corner& kk = m.corners()[size_t(k)];
    const int64_t p = m.p();
    int64_t added = 0;
    for (int side = 0; side < 2; ++side) {
      const int64_t c = side ? kk.c_in : kk.c_out;
      const bool start = side ? kk.in_start : kk.out_start;
      if (point_base[c] >= 0)
        for (int64_t j = 1; j <= std::min<int64_t>(2, p - 2); ++j)  // interior points only (p = 3: one)
          added += mark(point_base[c] + (start ? j : p - 1 - j) - 1);
      added += hold_vertex(m.arrays().curve_ends[2 * c + (start ? 0 : 1)]);
    }
    return added;
  }
  // Holds the dofs of what makes the trial point xbad invalid: every dof that moves a point of
  // an offending curve (a crossing, a folded block or sub-quad, a new hairpin or kink), and
  // for a corner opened to its reflex bound the dofs next to it (its whole curves once those
  // are held already: the curves' other points can turn the C_v tangent too). Returns how
  // many dofs were newly held.
  int64_t freeze_offending(const std::vector<double>& xbad, const std::vector<double>& reflex_bound, const double* etan) {
    std::vector<int64_t> curves = invalid_curves(m, xbad.data()), corners;
    for (int64_t c : m.interior_curves()) {
      const Turns t = curve_turns(m, xbad.data(), c);
      if (t.hairpins > start_hairpins[c] || t.kinks > start_kinks[c] || t.uturns > start_uturns[c]) curves.push_back(c);
    }
    int64_t added = 0;
    for (int64_t c : curves) added += hold_curve(c);
    reflex_violations(m, xbad.data(), reflex_bound, etan, &corners);
    int64_t near = 0;
    for (int64_t k : corners) near += hold_corner(k);
    if (near == 0)
      for (int64_t k : corners) added += hold_curve(m.corners()[size_t(k)].c_out) + hold_curve(m.corners()[size_t(k)].c_in);
    return added + near;
  }
  void apply(std::vector<double>& g) const {
    for (size_t i = 0; i < g.size(); ++i)
      if (held[i]) g[i] = 0.0;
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
  res.status = "budget";  // until the outer test passes: every outer iteration used
  const double eps = w.degrees ? opt.eps * kDeg : opt.eps;
  const int64_t nx = model.nc() * model.p() * 2;
  std::vector<double> gx(nx), x, gz, z, zt, xt, gzt, dir;
  auto t_last = Clock::now();
  int64_t iters = 0;
  double prev_outer = e.total();
  double best_cost = e.total();  // C_t right after a refresh: abar, bbar of that shape
  std::vector<double> best_x = e.x;
  TrialEngine::SlideState best_sl = e.sl, st;
  const bool sliding = !model.slide_vertices().empty();
  auto etan_of = [&](const TrialEngine::SlideState& s) { return s.etan.empty() ? nullptr : s.etan.data(); };
  bool stop = false;
  for (int64_t outer = 0; outer < opt.outer_iterations && !stop; ++outer) {
    Dofs dofs(model, e);
    if (dofs.n == 0) {
      res.status = "converged";  // nothing free to move
      break;
    }
    double hmin = std::numeric_limits<double>::infinity();
    for (int64_t c : model.interior_curves()) hmin = std::min(hmin, e.spacing[c]);
    z.assign(dofs.n, 0.0);
    dofs.apply(z, x, &st);
    // a step may not add hairpins, kinks or u-turns to interior curves (the local test of the
    // trial engine)
    const Turns turns_allowed = interior_turns(model, x.data());
    // nor open a block corner to its reflex bound
    const std::vector<double> reflex_bound = reflex_bounds(model, x.data(), sliding ? etan_of(st) : nullptr);
    std::vector<double> etan_bad;
    double f = model.gradient(x.data(), w, e.abar, e.bbar, eps, gx.data(), sliding ? etan_of(st) : nullptr);
    const double fscale = 1.0 / std::max(std::fabs(f), 1e-300);
    // lbfgs_scaled: the dofs in units of their spacing (Dofs::scale); else all in units of length
    const std::vector<double> sc = opt.lbfgs_scaled ? dofs.scale() : std::vector<double>(size_t(dofs.n), 1.0);
    dofs.pull_back(gx, gz, z);
    dofs.hold(z, gz);
    for (int64_t i = 0; i < dofs.n; ++i) gz[i] *= sc[i];  // from here gz is the gradient in z / sc
    Frozen frozen(model, dofs, x.data());
    std::vector<double> xbad;
    std::deque<std::vector<double>> S, Y;
    std::deque<double> R;
    std::vector<std::vector<double>> spare;  // storage of dropped S, Y pairs, reused
    auto restart = [&]() {  // forget the memory, keeping its storage
      for (auto& v : S) spare.push_back(std::move(v));
      for (auto& v : Y) spare.push_back(std::move(v));
      S.clear(); Y.clear(); R.clear();
    };
    int calm = 0;
    bool slide_off = false;
    // early_stop: f after the last lbfgs_window accepted steps (and the start), oldest first
    std::deque<double> recent{f};
    const size_t window = size_t(std::max<int64_t>(opt.lbfgs_window, 1)) + 1;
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
        restart();
        dir = gz;
        for (double& v : dir) v = -v;
        slope = dot(dir, gz);
      }
      double step = 1.0;
      if (S.empty()) {  // first step: move no dof more than a tenth of its spacing (scaled) or
                        // of the smallest spacing
        double mx = 0;
        for (double v : dir) mx = std::max(mx, std::fabs(v));
        step = mx > 0 ? (opt.lbfgs_scaled ? 0.1 : 0.1 * hmin) / mx : 0.0;
      }
      bool found = false;
      double ft = f;
      int cut_used = 0, n_invalid = 0;
      for (int cut = 0; cut < 40 && step > 0; ++cut, step *= 0.5) {
        cut_used = cut;
        zt = z;
        for (size_t i = 0; i < zt.size(); ++i) zt[i] += step * dir[i] * sc[i];
        dofs.project(zt);
        dofs.apply(zt, xt, &st);
        bool invalid = !is_valid(model, xt.data());
        if (!invalid) {
          const Turns turns = interior_turns(model, xt.data());
          invalid = turns.hairpins > turns_allowed.hairpins || turns.kinks > turns_allowed.kinks ||
                    turns.uturns > turns_allowed.uturns ||
                    reflex_violations(model, xt.data(), reflex_bound, sliding ? etan_of(st) : nullptr) > 0;
        }
        if (invalid) {
          ++n_invalid;
          xbad = xt;
          etan_bad = st.etan;
          continue;
        }
        ft = model.gradient(xt.data(), w, e.abar, e.bbar, eps, gx.data(), sliding ? etan_of(st) : nullptr);
        if (ft <= f + 1e-4 * step * slope) {
          found = true;
          break;
        }
      }
      // blocked by validity: hold what the invalid trial point moved into trouble, restart the
      // memory and go on with the other degrees of freedom
      const bool refrozen = n_invalid > 0 && (!found || cut_used >= kBlockedCuts) &&
                           frozen.freeze_offending(xbad, reflex_bound, sliding && !etan_bad.empty() ? etan_bad.data() : nullptr) > 0;
      if (refrozen) {
        restart();
        frozen.apply(gz);
        if (!found) continue;
      }
      if (sliding && !slide_off && (!found || cut_used >= 8)) {
        // a slide dof stalls the line search (the exact wall tangent, hence C_v, jumps where a
        // vertex crosses a polyline point): hold the slide dofs for the rest of this outer
        // iteration and restart the memory; they are free again after the next refresh
        slide_off = true;
        restart();
        for (int64_t i = dofs.n_slide0; i < dofs.n; ++i) gz[i] = 0.0;
        if (!found) continue;
      }
      if (!found) break;
      dofs.pull_back(gx, gzt, zt);
      dofs.hold(zt, gzt);
      for (int64_t i = 0; i < dofs.n; ++i) gzt[i] *= sc[i];
      if (slide_off)
        for (int64_t i = dofs.n_slide0; i < dofs.n; ++i) gzt[i] = 0.0;
      frozen.apply(gzt);
      std::vector<double> s, y;
      if (spare.size() >= 2) {
        s.swap(spare.back());
        spare.pop_back();
        y.swap(spare.back());
        spare.pop_back();
      }
      s.resize(size_t(dofs.n));
      y.resize(size_t(dofs.n));
      for (int64_t i = 0; i < dofs.n; ++i) {
        s[i] = (zt[i] - z[i]) / sc[i];
        y[i] = gzt[i] - gz[i];
      }
      double sy = dot(s, y);
      if (sy > 1e-300 && !refrozen) {
        S.push_back(std::move(s));
        Y.push_back(std::move(y));
        R.push_back(1.0 / sy);
        if (S.size() > 8) {
          spare.push_back(std::move(S.front()));
          spare.push_back(std::move(Y.front()));
          S.pop_front(); Y.pop_front(); R.pop_front();
        }
      }
      double rel = (f - ft) * fscale;
      z.swap(zt);
      gz.swap(gzt);
      f = ft;
      ++iters;
      if (opt.early_stop) {  // converged: f fell by less than lbfgs_tol |f| over the window
        recent.push_back(f);
        if (recent.size() > window) recent.pop_front();
        if (recent.size() == window && recent.front() - f <= opt.lbfgs_tol * std::fabs(f)) break;
      } else {
        calm = rel < 1e-11 ? calm + 1 : 0;
        if (calm >= 3) break;
      }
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
    dofs.apply(z, x, &st);
    e.x = x;
    if (sliding) e.sl = st;
    e.mark_all_dirty();
    e.refresh(opt.respace && !stop);
    ++res.refreshes;
    res.history.push_back({iters, e.cv, e.cs, e.ce, e.total()});
    double now_cost = e.total();
    if (now_cost < best_cost) {
      best_cost = now_cost;
      best_x = e.x;
      if (sliding) best_sl = e.sl;
    }
    // converged: C_t after this refresh within conv_rel (early_stop) or 1e-9 of the previous one
    const double outer_rel = opt.early_stop ? opt.conv_rel : 1e-9;
    if (!stop && std::fabs(prev_outer - now_cost) <= outer_rel * std::fabs(now_cost)) {
      res.status = "converged";
      break;
    }
    prev_outer = now_cost;
  }
  res.trials = iters;
  res.accepted = iters;
  if (best_cost < e.total()) {
    e.x = best_x;
    e.sl = best_sl;
    e.mark_all_dirty();
    e.refresh(false);
    res.history.push_back({iters, e.cv, e.cs, e.ce, e.total()});  // the state returned
  }
  res.points = e.x;
  res.vertex_s = e.sl.s;
  return res;
}

}  // namespace mbtopo

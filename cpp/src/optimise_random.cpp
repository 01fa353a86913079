// SPDX-License-Identifier: GPL-3.0-or-later
// The paper's random iterative improvement (§2.4) and simulated annealing with the same moves.
#include <chrono>
#include <cmath>

#include "mbtopo/errors.hpp"
#include "mbtopo/optimise.hpp"
#include "trial_engine.hpp"

namespace mbtopo {

ProcessResult lbfgs_process(const CostModel& model, const CostWeights& w, const ProcessOptions& opt,
                            const ProgressFn& progress);

namespace {

using Clock = std::chrono::steady_clock;

HistoryRow row(const TrialEngine& e, int64_t trial) { return {trial, e.cv, e.cs, e.ce, e.total()}; }

// Step-size control per move type: keep the acceptance ratio within [0.2, 0.5].
struct StepControl {
  static constexpr int64_t kWindow = 100;
  double scale[4];
  int64_t tries[4] = {0, 0, 0, 0}, acc[4] = {0, 0, 0, 0};
  explicit StepControl(double s0) : scale{s0, s0, s0, s0} {}
  void record(int t, bool ok) {
    ++tries[t];
    if (ok) ++acc[t];
    if (tries[t] == kWindow) {
      double rate = double(acc[t]) / double(kWindow);
      if (rate < 0.2) scale[t] *= 0.8;
      if (rate > 0.5) scale[t] *= 1.25;
      scale[t] = std::min(std::max(scale[t], 1e-9), 2.0);
      tries[t] = acc[t] = 0;
    }
  }
};

ProcessResult search(const CostModel& model, const CostWeights& w, const ProcessOptions& opt,
                     const ProgressFn& progress) {
  ProcessResult res;
  TrialEngine e(model, w, model.arrays().points);
  Rng rng(opt.seed);
  e.refresh(opt.respace);
  ++res.refreshes;
  res.history.push_back(row(e, 0));
  if (model.interior_curves().empty() && model.free_vertices().empty()) {
    res.points = e.x;
    res.vertex_s = e.sl.s;
    res.status = "converged";
    return res;
  }
  const bool anneal = opt.method == Method::anneal;
  StepControl step(opt.d_scale);
  const int64_t T = std::max<int64_t>(opt.trials, 0);
  // annealing schedule: T0 from 200 sample moves (uphill acceptance 0.8), geometric cooling
  double temp = 0.0;
  const int64_t anneal_end = anneal ? int64_t(0.8 * double(T)) : 0;
  // levels of 10 trials per target, at least 20 levels; cool geometrically to 1e-4 T0
  const int64_t level = std::max<int64_t>(1, std::min<int64_t>(10 * e.n_targets(), anneal_end / 20));
  const double cooling = std::pow(1e-4, 1.0 / std::max(1.0, double(anneal_end) / double(level)));
  if (anneal) {
    double up = 0.0;
    int64_t nup = 0;
    for (int k = 0; k < 200; ++k) {
      e.begin();
      e.random_move(rng, e.pick_type(rng), step.scale[0]);
      double d = e.delta();
      e.reject();
      if (d > 0) {
        up += d;
        ++nup;
      }
    }
    temp = nup ? -(up / double(nup)) / std::log(0.8) : 0.0;
  }
  int64_t level_tries = 0, level_acc = 0;
  const int64_t window = 2000 * std::max<int64_t>(1, int64_t(model.interior_curves().size()));
  double last_window_cost = e.total();
  double best_cost = e.total();
  std::vector<double> best_x = e.x;
  TrialEngine::SlideState best_sl = e.sl;
  int calm = 0;
  int64_t since_refresh = 0;
  auto t_last = Clock::now();
  res.status = "budget";
  int64_t t = 0;
  for (; t < T; ++t) {
    auto type = e.pick_type(rng);
    e.begin();
    e.random_move(rng, type, step.scale[type]);
    double d = e.delta();
    bool annealing = anneal && t < anneal_end && temp > 0.0;
    bool want = d < 0.0 || (annealing && rng.uniform() < std::exp(-d / temp));
    bool ok = false;
    if (want) {
      ok = e.valid_local();
      if (!ok) ++res.rejected_invalid;
    }
    if (ok) {
      e.accept();
      ++res.accepted;
      ++since_refresh;
    } else {
      e.reject();
    }
    step.record(type, ok);
    if (since_refresh >= opt.refresh_every) {
      e.refresh(opt.respace);
      ++res.refreshes;
      since_refresh = 0;
      res.history.push_back(row(e, t + 1));
      if (e.total() < best_cost) {  // C_t right after a refresh: abar, bbar of this shape
        best_cost = e.total();
        best_x = e.x;
        if (!model.slide_vertices().empty()) best_sl = e.sl;
      }
    }
    // converged to 3 significant figures: C_t steady over two consecutive windows of trials
    if (!anneal && opt.early_stop && (t + 1) % window == 0) {
      double c = e.total();
      calm = std::fabs(last_window_cost - c) <= opt.conv_rel * std::fabs(c) ? calm + 1 : 0;
      last_window_cost = c;
      if (calm >= 2) {
        res.status = "converged";
        ++t;
        break;
      }
    }
    if (annealing) {
      ++level_tries;
      if (ok) ++level_acc;
      if (level_tries == level) {
        if (double(level_acc) < 0.01 * double(level)) temp = 0.0;  // frozen: greedy from here
        temp *= cooling;
        level_tries = level_acc = 0;
      }
    }
    if ((t & 4095) == 0 && progress) {
      auto now = Clock::now();
      if (std::chrono::duration<double>(now - t_last).count() >= opt.progress_seconds) {
        t_last = now;
        if (!progress(t + 1, res.accepted, e.total())) {
          res.status = "interrupted";
          ++t;
          break;
        }
      }
    }
  }
  res.trials = t;
  e.refresh(false);
  // the best state met at a refresh (annealing may end above it)
  if (best_cost < e.total()) {
    e.x = best_x;
    e.sl = best_sl;
    e.mark_all_dirty();
    e.refresh(false);
  }
  res.history.push_back(row(e, t));  // the state returned
  res.points = e.x;
  res.vertex_s = e.sl.s;
  return res;
}

}  // namespace

ProcessResult process(const CostModel& model, const CostWeights& w, const ProcessOptions& opt,
                      const ProgressFn& progress) {
  if (opt.method == Method::lbfgs) return lbfgs_process(model, w, opt, progress);
  return search(model, w, opt, progress);
}

std::vector<std::array<double, 2>> check_moves(const CostModel& model, const CostWeights& w, uint64_t seed,
                                               int64_t n) {
  TrialEngine e(model, w, model.arrays().points);
  e.refresh(false);
  Rng rng(seed);
  std::vector<std::array<double, 2>> out;
  if (model.interior_curves().empty() && model.free_vertices().empty()) return out;
  for (int64_t k = 0; k < n; ++k) {
    double before = model.evaluate(e.x.data(), w, e.abar, e.bbar, 0.0, nullptr, nullptr, nullptr, nullptr, e.etan()).total;
    e.begin();
    e.random_move(rng, e.pick_type(rng), 0.1);
    double d = e.delta();
    double after = model.evaluate(e.x.data(), w, e.abar, e.bbar, 0.0, nullptr, nullptr, nullptr, nullptr, e.etan()).total;
    out.push_back({d, after - before});
    if (rng.uniform() < 0.5 && e.valid_local())
      e.accept();
    else
      e.reject();
  }
  return out;
}

}  // namespace mbtopo

// SPDX-License-Identifier: GPL-3.0-or-later
// Minimisers of C_t: the paper's random iterative improvement, simulated annealing, L-BFGS.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mbtopo/cost.hpp"

namespace mbtopo {

enum class Method { lbfgs = 0, random = 1, anneal = 2 };

struct ProcessOptions {
  Method method = Method::lbfgs;
  uint64_t seed = 0;
  int64_t trials = 0;          // random/anneal: total trial moves (N per curve times curves)
  int64_t refresh_every = 100; // accepted moves between refreshes of abar, bbar (paper)
  bool respace = true;         // re-space interior curves by arclength at each refresh
  bool early_stop = true;      // stop once C_t has converged to `conv_rel` (lbfgs: see below)
  double conv_rel = 5e-4;      // 3 significant figures
  // lbfgs with early_stop: an inner loop stops once f fell by less than lbfgs_tol |f| over the
  // last lbfgs_window accepted steps; the outer loop once C_t after a refresh changed by less
  // than conv_rel relative to the previous refresh. Without early_stop: a step decrease below
  // 1e-11 |f| three times in a row, and a change below 1e-9 relative.
  int64_t lbfgs_window = 50;
  double lbfgs_tol = 2e-4;
  // lbfgs: run in the dofs divided by their curve's spacing (a diagonal preconditioner; the
  // default, as in mbtopo.process.optimise; off: the dofs in units of length, as before it
  // existed). docs/cost-function.md, "Scaled L-BFGS".
  bool lbfgs_scaled = true;
  double eps = 1e-3;           // smoothing of |x|^1.1 for lbfgs, radians
  int64_t outer_iterations = 10;
  int64_t inner_iterations = 400;
  double d_scale = 0.25;       // initial d_max as a fraction of the curve's point spacing
  double progress_seconds = 0.25;
};

struct HistoryRow {
  int64_t trial = 0;  // trials so far (random/anneal) or inner iterations so far (lbfgs)
  double cv = 0, cs = 0, ce = 0, total = 0;
};

struct ProcessResult {
  std::vector<double> points;
  std::vector<double> vertex_s;  // arclength of every vertex on its loop (sliding ones moved)
  std::vector<HistoryRow> history;
  int64_t trials = 0, accepted = 0, refreshes = 0, rejected_invalid = 0;
  std::string status;  // "converged", "budget", "interrupted", "stalled"
};

// Return false to stop the run; the state reached so far is returned.
using ProgressFn = std::function<bool(int64_t trials, int64_t accepted, double total)>;

ProcessResult process(const CostModel& model, const CostWeights& w, const ProcessOptions& opt,
                      const ProgressFn& progress);

// Test support: n random trial moves; for each, {incremental delta, full re-evaluation delta};
// moves are accepted or rejected at random so that cached terms are exercised both ways.
std::vector<std::array<double, 2>> check_moves(const CostModel& model, const CostWeights& w,
                                               uint64_t seed, int64_t n);

}  // namespace mbtopo

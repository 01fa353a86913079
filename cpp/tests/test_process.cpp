// SPDX-License-Identifier: GPL-3.0-or-later
// C++ unit tests of the processing kernel (no Python): two blocks side by side, the shared
// curve bent; cost zero when straight, incremental deltas, gradient, a valid L-BFGS result.
#include <cmath>
#include <cstdio>
#include <vector>

#include "mbtopo/cost.hpp"
#include "mbtopo/optimise.hpp"
#include "mbtopo/validity.hpp"
#include "../src/trial_engine.hpp"

static int failures = 0, checks = 0;
#define CHECK(cond)                                                                  \
  do {                                                                               \
    ++checks;                                                                        \
    if (!(cond)) {                                                                   \
      std::fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                                    \
    }                                                                                \
  } while (0)

// Vertices (0,0) (1,0) (2,0) (2,1) (1,1) (0,1); blocks [0,1,4,5] and [1,2,3,4]; curve 1 (1 -> 4)
// is the shared interior curve, bent by `bend` * sin(pi t).
static mbtopo::TopologyArrays two_blocks(int64_t p, double bend) {
  mbtopo::TopologyArrays t;
  t.p = p;
  t.nv = 6;
  t.nb = 2;
  t.vertex_xy = {0, 0, 1, 0, 2, 0, 2, 1, 1, 1, 0, 1};
  t.vertex_free.assign(6, 0);
  const int64_t ends[7][2] = {{0, 1}, {1, 4}, {4, 5}, {5, 0}, {1, 2}, {2, 3}, {3, 4}};
  t.nc = 7;
  for (auto& e : ends) {
    t.curve_ends.push_back(e[0]);
    t.curve_ends.push_back(e[1]);
    const double* a = &t.vertex_xy[2 * e[0]];
    const double* b = &t.vertex_xy[2 * e[1]];
    for (int64_t j = 0; j < p; ++j) {
      double s = double(j) / double(p - 1);
      double bx = (&e == &ends[1]) ? bend * std::sin(3.14159265358979 * s) : 0.0;
      t.points.push_back(j == p - 1 ? b[0] : a[0] + s * (b[0] - a[0]) + bx);
      t.points.push_back(j == p - 1 ? b[1] : a[1] + s * (b[1] - a[1]));
    }
  }
  t.curve_interior = {0, 1, 0, 0, 0, 0, 0};
  t.block_corners = {0, 1, 4, 5, 1, 2, 3, 4};
  t.block_sides = {0, 0, 1, 0, 2, 0, 3, 0, 4, 0, 5, 0, 6, 0, 1, 1};
  return t;
}

// n x n unit blocks on [0, n]^2, straight curves of p points; interior curves and vertices free.
// Curve numbering: horizontal (i, j) -> (i+1, j) first, then vertical (i, j) -> (i, j+1).
static mbtopo::TopologyArrays patch(int64_t n, int64_t p) {
  mbtopo::TopologyArrays t;
  t.p = p;
  t.nv = (n + 1) * (n + 1);
  t.nb = n * n;
  auto vid = [&](int64_t i, int64_t j) { return j * (n + 1) + i; };
  for (int64_t j = 0; j <= n; ++j)
    for (int64_t i = 0; i <= n; ++i) {
      t.vertex_xy.push_back(double(i));
      t.vertex_xy.push_back(double(j));
      t.vertex_free.push_back(i > 0 && i < n && j > 0 && j < n);
    }
  auto add_curve = [&](int64_t a, int64_t b, bool interior) {
    t.curve_ends.push_back(a);
    t.curve_ends.push_back(b);
    t.curve_interior.push_back(interior);
    const double* pa = &t.vertex_xy[2 * a];
    const double* pb = &t.vertex_xy[2 * b];
    for (int64_t k = 0; k < p; ++k) {
      double s = double(k) / double(p - 1);
      t.points.push_back(k == p - 1 ? pb[0] : pa[0] + s * (pb[0] - pa[0]));
      t.points.push_back(k == p - 1 ? pb[1] : pa[1] + s * (pb[1] - pa[1]));
    }
  };
  for (int64_t j = 0; j <= n; ++j)
    for (int64_t i = 0; i < n; ++i) add_curve(vid(i, j), vid(i + 1, j), j > 0 && j < n);
  const int64_t nh = n * (n + 1);
  for (int64_t i = 0; i <= n; ++i)
    for (int64_t j = 0; j < n; ++j) add_curve(vid(i, j), vid(i, j + 1), i > 0 && i < n);
  t.nc = int64_t(t.curve_interior.size());
  for (int64_t j = 0; j < n; ++j)
    for (int64_t i = 0; i < n; ++i) {
      for (int64_t v : {vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)}) t.block_corners.push_back(v);
      const int64_t sides[4][2] = {{j * n + i, 0}, {nh + (i + 1) * n + j, 0}, {(j + 1) * n + i, 1}, {nh + i * n + j, 1}};
      for (auto& sd : sides) {
        t.block_sides.push_back(sd[0]);
        t.block_sides.push_back(sd[1]);
      }
    }
  return t;
}

// segments_cross: the contacts the Python check (find_crossings) rejects, and the joints it allows.
static void test_segments_cross() {
  using mbtopo::segments_cross;
  const double o[2] = {0, 0}, e[2] = {2, 0}, m[2] = {1, 0}, up[2] = {1, 1}, dn[2] = {1, -1};
  const double f[2] = {3, 0}, g[2] = {0.5, 0}, far[2] = {5, 5}, q[2] = {2, 1};
  CHECK(segments_cross(o, e, up, dn));    // proper crossing
  CHECK(segments_cross(o, e, m, up));     // an end point on the other segment (a touch)
  CHECK(segments_cross(up, m, o, e));     // the same, either order
  CHECK(segments_cross(o, e, e, g));      // shared end, folded back along the line: overlap
  CHECK(segments_cross(o, e, o, e));      // the same segment twice
  CHECK(!segments_cross(o, e, e, f));     // shared end, continuing straight on: a joint
  CHECK(!segments_cross(o, e, e, q));     // shared end at an angle: a joint
  CHECK(!segments_cross(o, e, up, far));  // apart
  CHECK(!segments_cross(o, m, e, f));     // collinear, disjoint
}

// invalid_curves: empty on a valid topology; one interior point pushed through the wall below
// names exactly that curve and the wall (their crossing and the folded sub-quads between them).
static void test_invalid_curves() {
  const int64_t p = 9;
  mbtopo::CostModel m(patch(2, p));  // curve 2: (0, 1) -> (1, 1), interior; curve 0 the wall below it
  std::vector<double> x = m.arrays().points;
  CHECK(mbtopo::invalid_curves(m, x.data()).empty());
  x[(2 * p + p / 2) * 2 + 1] = -0.5;
  CHECK(!mbtopo::is_valid(m, x.data()));
  CHECK((mbtopo::invalid_curves(m, x.data()) == std::vector<int64_t>{0, 2}));
}

// The grid crossing count equals the count over every pair of segments, on a patch whose
// interior points are scattered (many crossings) and whose outer curves are stretched far
// out (long segments: the two-level search).
static void test_crossing_count_against_all_pairs() {
  const int64_t p = 6, n = 8;
  mbtopo::CostModel m(patch(n, p));
  std::vector<double> x = m.arrays().points;
  mbtopo::Rng rng(11);
  for (int64_t c = 0; c < m.nc(); ++c)
    for (int64_t j = 0; j < p; ++j) {
      double* q = &x[(c * p + j) * 2];
      if (m.interior(c) && j > 0 && j + 1 < p) {
        q[0] += 0.6 * rng.symmetric();
        q[1] += 0.6 * rng.symmetric();
      } else if (!m.interior(c)) {
        q[0] = 4.0 + 60.0 * (q[0] - 4.0);
        q[1] = 4.0 + 60.0 * (q[1] - 4.0);
      }
    }
  const int64_t ns = m.nc() * (p - 1);
  int64_t brute = 0;
  auto at = [&](int64_t sg) { return &x[((sg / (p - 1)) * p + sg % (p - 1)) * 2]; };
  for (int64_t s1 = 0; s1 < ns; ++s1)
    for (int64_t s2 = s1 + 1; s2 < ns; ++s2)
      if (mbtopo::segments_cross(at(s1), at(s1) + 2, at(s2), at(s2) + 2)) ++brute;
  CHECK(brute > 20);
  CHECK(mbtopo::diagnose(m, x.data()).crossings == brute);
  CHECK(!mbtopo::is_valid(m, x.data()));
}

int main() {
  mbtopo::CostWeights w{1e-2, 1.0, 1e-2, false};
  test_crossing_count_against_all_pairs();
  test_segments_cross();
  test_invalid_curves();
  {
    mbtopo::CostModel m(two_blocks(10, 0.0));
    std::vector<double> a, b;
    m.scales(m.arrays().points.data(), a, b);
    auto t = m.evaluate(m.arrays().points.data(), w, a, b, 0.0, nullptr, nullptr, nullptr, nullptr);
    CHECK(std::fabs(t.total) < 1e-15);
    CHECK(m.corners().size() == 4);
  }
  mbtopo::CostModel m(two_blocks(10, 0.2));
  const double* x = m.arrays().points.data();
  std::vector<double> a, b;
  m.scales(x, a, b);
  auto t = m.evaluate(x, w, a, b, 0.0, nullptr, nullptr, nullptr, nullptr);
  CHECK(t.total > 0 && t.cv > 0 && t.cs > 0 && t.ce > 0);
  for (auto d : mbtopo::check_moves(m, w, 3, 200)) CHECK(std::fabs(d[0] - d[1]) <= 1e-12 * t.total);
  // gradient of the smoothed cost against central differences, interior points of curve 1
  std::vector<double> g(m.arrays().points.size()), y(m.arrays().points);
  m.gradient(x, w, a, b, 1e-3, g.data());
  for (int64_t j = 1; j < 9; ++j)
    for (int ax = 0; ax < 2; ++ax) {
      size_t k = size_t((1 * 10 + j) * 2 + ax);
      double h = 1e-6, v0 = y[k];
      y[k] = v0 + h;
      double fp = m.evaluate(y.data(), w, a, b, 1e-3, nullptr, nullptr, nullptr, nullptr).total;
      y[k] = v0 - h;
      double fm = m.evaluate(y.data(), w, a, b, 1e-3, nullptr, nullptr, nullptr, nullptr).total;
      y[k] = v0;
      CHECK(std::fabs(g[k] - (fp - fm) / (2 * h)) <= 1e-5 * std::fabs(g[k]) + 1e-8);
    }
  {
    // a move of many curves (the size of a refresh's re-spacing, whose crossing candidates
    // come from a grid): the local validity test agrees with the whole-topology test whenever
    // the move adds no hairpin, kink or u-turn and opens no corner to its reflex bound (the
    // conditions only the local test has; the L-BFGS step tests them separately); both
    // outcomes occur
    const int64_t p = 12;
    mbtopo::CostModel pm(patch(4, p));
    mbtopo::TrialEngine e(pm, w, pm.arrays().points);
    e.refresh(false);
    mbtopo::Rng rng(5);
    const auto& ic = pm.interior_curves();
    const mbtopo::Turns turns0 = mbtopo::interior_turns(pm, e.x.data());
    const double* etan = pm.arrays().end_tangent.empty() ? nullptr : pm.arrays().end_tangent.data();
    const std::vector<double> bound = mbtopo::reflex_bounds(pm, e.x.data(), etan);
    int passed = 0, rejected = 0, disagree = 0;
    for (int trial = 0; trial < 400; ++trial) {
      e.begin();
      for (int k = 0; k < 10; ++k) {  // a sine bump across each of 10 curves
        int64_t c = ic[rng.below(int64_t(ic.size()))];
        const double* q = e.x.data() + c * p * 2;
        double tx = q[2 * p - 2] - q[0], ty = q[2 * p - 1] - q[1], l = std::hypot(tx, ty);
        double amp = 1.2 * rng.symmetric();
        for (int64_t j = 1; j + 1 < p; ++j) {
          double d = amp * std::sin(3.14159265358979 * double(j) / double(p - 1));
          e.displace(c, j, -d * ty / l, d * tx / l);
        }
      }
      e.delta();
      bool local = e.valid_local();
      const mbtopo::Turns turns = mbtopo::interior_turns(pm, e.x.data());
      if (turns.hairpins == turns0.hairpins && turns.kinks == turns0.kinks && turns.uturns == turns0.uturns &&
          mbtopo::reflex_violations(pm, e.x.data(), bound, etan) == 0) {
        if (local != mbtopo::is_valid(pm, e.x.data())) ++disagree;
        (local ? passed : rejected) += 1;
      }
      e.reject();
    }
    CHECK(disagree == 0);
    CHECK(passed > 10 && rejected > 10);
    CHECK(mbtopo::is_valid(pm, e.x.data()));
  }
  mbtopo::ProcessOptions o;
  auto r = mbtopo::process(m, w, o, nullptr);
  CHECK(mbtopo::is_valid(m, r.points.data()));
  std::vector<double> a2, b2;
  m.scales(r.points.data(), a2, b2);
  CHECK(m.evaluate(r.points.data(), w, a2, b2, 0.0, nullptr, nullptr, nullptr, nullptr).total < t.total);
  std::printf("%d checks, %d failed\n", checks, failures);
  return failures ? 1 : 0;
}

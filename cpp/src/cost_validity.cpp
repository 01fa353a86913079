// SPDX-License-Identifier: GPL-3.0-or-later
// Whole-topology validity checks and diagnostics.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "mbtopo/validity.hpp"

namespace mbtopo {

namespace {
// Point t of side s of block b is base + step * t (side_point with the lookups done once).
struct SideWalk {
  const double* base;
  int64_t step;
  const double* at(int64_t t) const { return base + step * t; }
};
SideWalk side_walk(const CostModel& m, const double* x, int64_t b, int s) {
  const int64_t p = m.p();
  const double* c = x + m.side_curve(b, s) * p * 2;
  return m.side_reversed(b, s) ? SideWalk{c + 2 * (p - 1), -2} : SideWalk{c, 2};
}
}  // namespace

double block_area(const CostModel& m, const double* x, int64_t b) {
  const int64_t p = m.p();
  double s2 = 0.0;
  for (int s = 0; s < 4; ++s) {
    const SideWalk w = side_walk(m, x, b, s);
    for (int64_t t = 0; t + 1 < p; ++t) {
      const double* a = w.at(t);
      const double* c = w.at(t + 1);
      s2 += a[0] * c[1] - a[1] * c[0];
    }
  }
  return 0.5 * s2;
}

double strip_min_area(const CostModel& m, const double* x, int64_t b, int pair, int64_t tlo, int64_t thi) {
  const int64_t p = m.p();
  if (!m.strip_checked(b, pair)) return std::numeric_limits<double>::infinity();
  tlo = std::max<int64_t>(tlo, 0);
  thi = std::min<int64_t>(thi, p - 2);
  const SideWalk w0 = side_walk(m, x, b, pair), w1 = side_walk(m, x, b, pair + 2);
  double mn = std::numeric_limits<double>::infinity();
  for (int64_t t = tlo; t <= thi; ++t) {
    const double* q[4] = {w0.at(t), w0.at(t + 1), w1.at(p - 2 - t), w1.at(p - 1 - t)};
    double a2 = 0.0;
    for (int k = 0; k < 4; ++k) {
      const double* u = q[k];
      const double* v = q[(k + 1) % 4];
      a2 += u[0] * v[1] - u[1] * v[0];
    }
    mn = std::min(mn, 0.5 * a2);
  }
  return mn;
}

namespace {
// A uniform grid over a set of segments: cell -> the segments whose bounding box touches it.
// Cell indices are clamped to the grid, which keeps them monotone in the coordinate, so the
// pair rule below stays exact for segments outside the grid's box.
struct SegmentGrid {
  double lo[2], hx, hy;
  int64_t nx, ny;
  std::vector<int64_t> start, segs, range;  // range: 4 cell indices per listed segment
  int64_t cell(double v, int a) const {
    double r = (v - lo[a]) / (a ? hy : hx);
    return std::clamp<int64_t>(int64_t(r), 0, (a ? ny : nx) - 1);
  }
};

// Segment sg (curve sg / (p-1), its segment sg % (p-1)) starts at the returned point.
inline const double* seg_at(const double* x, int64_t p, int64_t sg) { return x + ((sg / (p - 1)) * p + sg % (p - 1)) * 2; }

// The grid of `list` (segment ids) over box lo..hi with cells of about h, at most 4096 a side,
// built into g (its vectors' storage reused; `fill` is scratch).
void build_grid(const double* x, int64_t p, const std::vector<int64_t>& list, const double* lo,
                const double* hi, double h, SegmentGrid& g, std::vector<int64_t>& fill) {
  g.lo[0] = lo[0];
  g.lo[1] = lo[1];
  g.nx = std::clamp<int64_t>(int64_t((hi[0] - lo[0]) / h) + 1, 1, 4096);
  g.ny = std::clamp<int64_t>(int64_t((hi[1] - lo[1]) / h) + 1, 1, 4096);
  g.hx = (hi[0] - lo[0]) / double(g.nx) + 1e-300;
  g.hy = (hi[1] - lo[1]) / double(g.ny) + 1e-300;
  const size_t n = list.size();
  g.start.assign(size_t(g.nx * g.ny + 1), 0);
  g.range.resize(4 * n);
  for (size_t k = 0; k < n; ++k) {
    const double* a = seg_at(x, p, list[k]);
    int64_t* r = &g.range[4 * k];
    r[0] = g.cell(std::min(a[0], a[2]), 0);
    r[1] = g.cell(std::max(a[0], a[2]), 0);
    r[2] = g.cell(std::min(a[1], a[3]), 1);
    r[3] = g.cell(std::max(a[1], a[3]), 1);
    for (int64_t ii = r[0]; ii <= r[1]; ++ii)
      for (int64_t jj = r[2]; jj <= r[3]; ++jj) ++g.start[ii * g.ny + jj + 1];
  }
  for (size_t k = 1; k < g.start.size(); ++k) g.start[k] += g.start[k - 1];
  fill.assign(g.start.begin(), g.start.end() - 1);
  g.segs.resize(size_t(g.start.back()));
  for (size_t k = 0; k < n; ++k) {
    const int64_t* r = &g.range[4 * k];
    for (int64_t ii = r[0]; ii <= r[1]; ++ii)
      for (int64_t jj = r[2]; jj <= r[3]; ++jj) g.segs[fill[ii * g.ny + jj]++] = int64_t(k);
  }
}

// The working arrays of count_crossings, kept between calls (per thread): an optimiser checks
// tens of thousands of trial points, and allocating these anew each time (several hundred KB
// each on a 700-block topology) cost 18 % of an L-BFGS run in page faults and unmapping.
struct CrossingScratch {
  std::vector<double> ext, sorted_ext;
  std::vector<int64_t> shorts, all, fill;
  std::vector<char> is_long;
  SegmentGrid fine, coarse;
};

// Calls visit(k1, k2) (indices into the grid's list) once for every pair of listed segments
// whose boxes share a cell and of which at least one is `wanted` (all, without a filter), in
// the cell holding the low corner of their boxes' overlap (cell() is monotone, so that cell is
// the larger of the two low cells in each direction). visit returns false to stop.
template <class Visit>
bool visit_pairs(const SegmentGrid& g, const std::vector<char>* wanted, Visit visit) {
  const int64_t* rg = g.range.data();
  auto here = [&](int64_t k1, int64_t k2, int64_t ci, int64_t cj) {
    return std::max(rg[4 * k1], rg[4 * k2]) == ci && std::max(rg[4 * k1 + 2], rg[4 * k2 + 2]) == cj;
  };
  for (int64_t key = 0; key < g.nx * g.ny; ++key) {
    const int64_t ci = key / g.ny, cj = key % g.ny, b = g.start[key], e = g.start[key + 1];
    for (int64_t u = b; u < e; ++u) {
      const int64_t k1 = g.segs[u];
      if (wanted == nullptr) {
        for (int64_t v = u + 1; v < e; ++v)
          if (here(k1, g.segs[v], ci, cj) && !visit(k1, g.segs[v])) return false;
      } else if ((*wanted)[k1]) {
        // pairs of two wanted segments once (v after u), a wanted one with any other always
        for (int64_t v = b; v < e; ++v) {
          const int64_t k2 = g.segs[v];
          if (v == u || ((*wanted)[k2] && v < u)) continue;
          if (here(k1, k2, ci, cj) && !visit(k1, k2)) return false;
        }
      }
    }
  }
  return true;
}

// Calls test(s1, s2) for the segments (ids c * (p - 1) + k) of the nc curves of p points at x:
// every pair whose bounding boxes share a grid cell (so every pair whose boxes overlap) exactly
// once, in a fixed order; test returns false to stop. Two grids, so that a far field many times
// the size of the elements does not put thousands of the short segments near the walls into one
// cell: the short segments (box side at most 4 times the fine cell) in a fine grid, every segment
// in a coarse one where only the pairs with a long segment are tested.
// `scratch` is the caller's thread_local, passed in opaquely: with the thread_local inside (or
// its address propagated into a clone), GCC looked the address up again (__tls_get_addr, the
// general-dynamic model of a shared library) at some twenty places of the loops below, 5 % of an
// L-BFGS run.
#if defined(__GNUC__) && !defined(__clang__)
#define MBTOPO_OPAQUE_CALL [[gnu::noipa]]  // no inlining and no constant propagation of the pointer
#else
#define MBTOPO_OPAQUE_CALL [[gnu::noinline]]
#endif
template <class Test>
MBTOPO_OPAQUE_CALL void for_each_box_pair(const double* x, int64_t nc, int64_t p, CrossingScratch* scratch, Test test) {
  const int64_t ns = nc * (p - 1);
  if (ns <= 0) return;
  std::vector<double>& ext = scratch->ext;
  ext.resize(static_cast<size_t>(ns));
  double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  double hi[2] = {-lo[0], -lo[1]};
  double total_len = 0.0;
  for (int64_t sg = 0; sg < ns; ++sg) {
    const double* a = seg_at(x, p, sg);
    ext[sg] = std::max(std::fabs(a[2] - a[0]), std::fabs(a[3] - a[1]));
    const double dx = a[2] - a[0], dy = a[3] - a[1];
    total_len += std::sqrt(dx * dx + dy * dy);  // only sizes the coarse grid
    for (int k = 0; k < 2; ++k) {
      lo[k] = std::min({lo[k], a[k], a[k + 2]});
      hi[k] = std::max({hi[k], a[k], a[k + 2]});
    }
  }
  std::vector<double>& sorted_ext = scratch->sorted_ext;
  sorted_ext.assign(ext.begin(), ext.end());
  std::nth_element(sorted_ext.begin(), sorted_ext.begin() + ns / 2, sorted_ext.end());
  const double h_med = std::max(sorted_ext[size_t(ns / 2)], 1e-300);
  // fine grid: the short segments' box, about 1/4 cell per short segment at most
  std::vector<int64_t>& shorts = scratch->shorts;
  std::vector<int64_t>& all = scratch->all;
  shorts.clear();
  all.resize(static_cast<size_t>(ns));
  double slo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  double shi[2] = {-slo[0], -slo[1]};
  for (int64_t sg = 0; sg < ns; ++sg) {
    all[sg] = sg;
    if (ext[sg] > 4.0 * h_med) continue;
    const double* a = seg_at(x, p, sg);
    for (int k = 0; k < 2; ++k) {
      slo[k] = std::min({slo[k], a[k], a[k + 2]});
      shi[k] = std::max({shi[k], a[k], a[k + 2]});
    }
  }
  const double sarea = std::max((shi[0] - slo[0]) * (shi[1] - slo[1]), 0.0);
  double hf = std::max(h_med, std::sqrt(sarea / (4.0 * double(ns))));
  hf = std::max(hf, std::max(shi[0] - slo[0], shi[1] - slo[1]) / 4096.0);
  std::vector<char>& is_long = scratch->is_long;
  is_long.assign(static_cast<size_t>(ns), 0);
  for (int64_t sg = 0; sg < ns; ++sg) {
    is_long[sg] = ext[sg] > 4.0 * hf;
    if (!is_long[sg]) shorts.push_back(sg);
  }
  if (!shorts.empty()) {
    SegmentGrid& fine = scratch->fine;
    build_grid(x, p, shorts, slo, shi, hf, fine, scratch->fill);
    if (!visit_pairs(fine, nullptr, [&](int64_t k1, int64_t k2) { return test(shorts[k1], shorts[k2]); })) return;
  }
  if (int64_t(shorts.size()) < ns) {
    // coarse grid as before: about one cell per segment, cells no smaller than the mean length
    const double area = std::max((hi[0] - lo[0]) * (hi[1] - lo[1]), 1e-300);
    const double h = std::max({std::sqrt(area / double(ns)), total_len / double(ns), 1e-300});
    SegmentGrid& coarse = scratch->coarse;
    build_grid(x, p, all, lo, hi, h, coarse, scratch->fill);
    visit_pairs(coarse, &is_long, [&](int64_t k1, int64_t k2) { return test(k1, k2); });
  }
}

// With `curves`, every crossing is counted and both curves of each are appended to it.
int64_t count_crossings(const CostModel& m, const double* x, bool stop_at_first, std::vector<int64_t>* curves = nullptr) {
  const int64_t p = m.p();
  int64_t count = 0;
  thread_local CrossingScratch scratch;
  for_each_box_pair(x, m.nc(), p, &scratch, [&](int64_t s1, int64_t s2) {
    const double* a = seg_at(x, p, s1);
    const double* c = seg_at(x, p, s2);
    if (!segments_cross(a, a + 2, c, c + 2)) return true;
    ++count;
    if (curves != nullptr) {
      curves->push_back(s1 / (p - 1));
      curves->push_back(s2 / (p - 1));
    }
    return curves != nullptr || !stop_at_first;
  });
  return count;
}

// The contact rule of find_contacts for segments s1 < s2 (a1 b1, a2 b2; curve c, index k in it).
bool contact(const double* a1, const double* b1, const double* a2, const double* b2, int64_t c1, int64_t k1,
             int64_t c2, int64_t k2, bool closed1, int64_t last) {
  auto same = [](const double* u, const double* v) { return u[0] == v[0] && u[1] == v[1]; };
  // the legitimate contacts: the joint of consecutive segments of one curve (across the seam of
  // a closed one) and the shared end point of two curves' end segments
  const double* q = nullptr;
  if (c1 == c2) {
    if (k2 - k1 == 1) q = b1;
    else if (closed1 && k1 == 0 && k2 == last) q = a1;
  } else {
    const double* e1[2] = {k1 == 0 ? a1 : nullptr, k1 == last ? b1 : nullptr};
    const double* e2[2] = {k2 == 0 ? a2 : nullptr, k2 == last ? b2 : nullptr};
    for (int i = 0; i < 2 && q == nullptr; ++i)
      for (int j = 0; j < 2 && q == nullptr; ++j)
        if (e1[i] != nullptr && e2[j] != nullptr && same(e1[i], e2[j])) q = e1[i];
  }
  if (q != nullptr) return overlap_from(q, same(a1, q) ? b1 : a1, same(a2, q) ? b2 : a2);
  return segments_meet(a1, b1, a2, b2);
}
}  // namespace

Diagnostics diagnose(const CostModel& m, const double* x) {
  Diagnostics d;
  const int64_t p = m.p();
  d.crossings = count_crossings(m, x, false);
  for (int64_t c = 0; c < m.nc(); ++c) d.hairpins += curve_turns(m, x, c).hairpins;
  const Turns it = interior_turns(m, x);
  d.kinks = it.kinks;
  d.uturns = it.uturns;
  d.min_block_area = std::numeric_limits<double>::infinity();
  d.min_subquad_area = std::numeric_limits<double>::infinity();
  for (int64_t b = 0; b < m.arrays().nb; ++b) {
    double a = block_area(m, x, b);
    if (a < d.min_block_area) {
      d.min_block_area = a;
      d.min_block = b;
    }
    for (int pair = 0; pair < 2; ++pair) {
      double q = strip_min_area(m, x, b, pair, 0, p - 2);
      if (q < d.min_subquad_area) {
        d.min_subquad_area = q;
        d.min_subquad_block = b;
        d.min_subquad_side = pair;
      }
    }
  }
  return d;
}

Turns curve_turns(const CostModel& m, const double* x, int64_t c) {
  Turns t = joint_turns(x + c * m.p() * 2, 1, m.p() - 2);
  t.uturns = chord_monotone(x + c * m.p() * 2, m.p()) ? 0 : 1;
  return t;
}

Turns interior_turns(const CostModel& m, const double* x) {
  Turns n;
  for (int64_t c : m.interior_curves()) {
    const Turns t = curve_turns(m, x, c);
    n.hairpins += t.hairpins;
    n.kinks += t.kinks;
    n.uturns += t.uturns;
  }
  return n;
}

std::vector<double> reflex_bounds(const CostModel& m, const double* x, const double* etan) {
  constexpr double kPi = 3.14159265358979323846;
  std::vector<double> out(m.corners().size(), std::numeric_limits<double>::infinity());
  for (size_t k = 0; k < out.size(); ++k) {
    const Corner& kk = m.corners()[k];
    if (!(kk.target < kPi)) continue;
    const double th = m.corner_theta(x, kk, etan);
    out[k] = th < kPi ? kPi : std::nextafter(th, std::numeric_limits<double>::infinity());
  }
  return out;
}

bool corner_at_bound(const CostModel& m, const double* x, const Corner& k, double bound, const double* etan) {
  constexpr double kPi = 3.14159265358979323846;
  if (bound == std::numeric_limits<double>::infinity()) return false;
  if (bound != kPi) return m.corner_theta(x, k, etan) >= bound;
  // theta = atan2(cross, dot), taken into [0, 2 pi), is at least pi exactly when atan2 is
  // negative (not -0) or pi: cross < 0, or cross = +-0 with dot < 0 or dot = -0 (NaN: never)
  double cross, dot;
  m.corner_turn(x, k, etan, cross, dot);
  if (cross < 0.0) return true;
  return cross == 0.0 && (dot < 0.0 || (dot == 0.0 && std::signbit(dot)));
}

int64_t reflex_violations(const CostModel& m, const double* x, const std::vector<double>& bound, const double* etan,
                          std::vector<int64_t>* corners) {
  int64_t n = 0;
  for (size_t k = 0; k < bound.size(); ++k) {
    if (!corner_at_bound(m, x, m.corners()[k], bound[k], etan)) continue;
    ++n;
    if (corners != nullptr) corners->push_back(int64_t(k));
  }
  return n;
}

bool is_valid(const CostModel& m, const double* x) {
  const int64_t p = m.p();
  for (int64_t b = 0; b < m.arrays().nb; ++b) {
    if (!(block_area(m, x, b) > 0.0)) return false;
    for (int pair = 0; pair < 2; ++pair)
      if (!(strip_min_area(m, x, b, pair, 0, p - 2) > 0.0)) return false;
  }
  return count_crossings(m, x, true) == 0;
}

std::vector<int64_t> invalid_curves(const CostModel& m, const double* x) {
  const int64_t p = m.p();
  std::vector<int64_t> out;
  for (int64_t b = 0; b < m.arrays().nb; ++b) {
    if (!(block_area(m, x, b) > 0.0))
      for (int s = 0; s < 4; ++s) out.push_back(m.side_curve(b, s));
    for (int pair = 0; pair < 2; ++pair)
      if (!(strip_min_area(m, x, b, pair, 0, p - 2) > 0.0)) {
        out.push_back(m.side_curve(b, pair));
        out.push_back(m.side_curve(b, pair + 2));
      }
  }
  count_crossings(m, x, false, &out);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<int64_t> find_contacts(const double* x, int64_t nc, int64_t p, const uint8_t* closed, int64_t limit) {
  std::vector<int64_t> out;
  if (limit <= 0 || p < 2) return out;
  const int64_t last = p - 2;
  CrossingScratch scratch;  // one call per validation: nothing to keep between calls
  for_each_box_pair(x, nc, p, &scratch, [&](int64_t s1, int64_t s2) {
    if (s2 < s1) std::swap(s1, s2);
    const int64_t c1 = s1 / (p - 1), c2 = s2 / (p - 1);
    const double* a = seg_at(x, p, s1);
    const double* c = seg_at(x, p, s2);
    if (!contact(a, a + 2, c, c + 2, c1, s1 % (p - 1), c2, s2 % (p - 1), closed[c1] != 0, last)) return true;
    out.push_back(s1);
    out.push_back(s2);
    return int64_t(out.size()) < 2 * limit;
  });
  return out;
}

}  // namespace mbtopo

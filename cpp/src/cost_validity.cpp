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
// With `curves`, every crossing is counted and both curves of each are appended to it.
int64_t count_crossings(const CostModel& m, const double* x, bool stop_at_first, std::vector<int64_t>* curves = nullptr) {
  const int64_t nc = m.nc(), p = m.p(), ns = nc * (p - 1);
  double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  double hi[2] = {-lo[0], -lo[1]};
  double total_len = 0.0;
  for (int64_t k = 0; k < nc * p; ++k)
    for (int a = 0; a < 2; ++a) {
      lo[a] = std::min(lo[a], x[2 * k + a]);
      hi[a] = std::max(hi[a], x[2 * k + a]);
    }
  for (int64_t c = 0; c < nc; ++c) total_len += m.length(x, c);
  // about one cell per segment, cells no smaller than the mean segment length
  double area = std::max((hi[0] - lo[0]) * (hi[1] - lo[1]), 1e-300);
  double h = std::max({std::sqrt(area / double(ns)), total_len / double(ns), 1e-300});
  int64_t nx = std::clamp<int64_t>(int64_t((hi[0] - lo[0]) / h) + 1, 1, 4096);
  int64_t ny = std::clamp<int64_t>(int64_t((hi[1] - lo[1]) / h) + 1, 1, 4096);
  double hx = (hi[0] - lo[0]) / double(nx) + 1e-300, hy = (hi[1] - lo[1]) / double(ny) + 1e-300;
  auto cell = [&](double v, int a) {
    double r = (v - lo[a]) / (a ? hy : hx);
    return std::clamp<int64_t>(int64_t(r), 0, (a ? ny : nx) - 1);
  };
  // uniform grid as compressed rows: cell -> segments whose bounding box touches it
  auto cells_of = [&](int64_t sg, int64_t* r) {
    const double* a = x + ((sg / (p - 1)) * p + sg % (p - 1)) * 2;
    r[0] = cell(std::min(a[0], a[2]), 0);
    r[1] = cell(std::max(a[0], a[2]), 0);
    r[2] = cell(std::min(a[1], a[3]), 1);
    r[3] = cell(std::max(a[1], a[3]), 1);
  };
  std::vector<int64_t> start(size_t(nx * ny + 1), 0), range(size_t(4 * ns));
  for (int64_t sg = 0; sg < ns; ++sg) {
    int64_t* r = &range[4 * sg];
    cells_of(sg, r);
    for (int64_t ii = r[0]; ii <= r[1]; ++ii)
      for (int64_t jj = r[2]; jj <= r[3]; ++jj) ++start[ii * ny + jj + 1];
  }
  for (size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
  std::vector<int64_t> fill(start.begin(), start.end() - 1), segs(size_t(start.back()));
  for (int64_t sg = 0; sg < ns; ++sg) {
    const int64_t* r = &range[4 * sg];
    for (int64_t ii = r[0]; ii <= r[1]; ++ii)
      for (int64_t jj = r[2]; jj <= r[3]; ++jj) segs[fill[ii * ny + jj]++] = sg;
  }
  int64_t count = 0;
  for (int64_t key = 0; key < nx * ny; ++key) {
    int64_t ci = key / ny, cj = key % ny;
    for (int64_t u = start[key]; u < start[key + 1]; ++u)
      for (int64_t v = u + 1; v < start[key + 1]; ++v) {
        int64_t s1 = segs[u], s2 = segs[v];
        const double* a = x + ((s1 / (p - 1)) * p + s1 % (p - 1)) * 2;
        const double* c = x + ((s2 / (p - 1)) * p + s2 % (p - 1)) * 2;
        // count each pair once: in the cell holding the low corner of the bbox overlap (cell()
        // is monotone, so that cell is the larger of the two low cells in each direction)
        if (std::max(range[4 * s1], range[4 * s2]) != ci || std::max(range[4 * s1 + 2], range[4 * s2 + 2]) != cj)
          continue;
        if (segments_cross(a, a + 2, c, c + 2)) {
          ++count;
          if (curves != nullptr) {
            curves->push_back(s1 / (p - 1));
            curves->push_back(s2 / (p - 1));
          } else if (stop_at_first) {
            return count;
          }
        }
      }
  }
  return count;
}
}  // namespace

Diagnostics diagnose(const CostModel& m, const double* x) {
  Diagnostics d;
  const int64_t p = m.p();
  d.crossings = count_crossings(m, x, false);
  for (int64_t c = 0; c < m.nc(); ++c) {
    const double* q = x + c * p * 2;
    for (int64_t j = 1; j + 1 < p; ++j) {
      double ax = q[2 * j] - q[2 * j - 2], ay = q[2 * j + 1] - q[2 * j - 1];
      double bx = q[2 * j + 2] - q[2 * j], by = q[2 * j + 3] - q[2 * j + 1];
      if (ax * bx + ay * by < 0.0) ++d.hairpins;
    }
  }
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

int64_t interior_hairpins(const CostModel& m, const double* x) {
  const int64_t p = m.p();
  int64_t n = 0;
  for (int64_t c : m.interior_curves()) {
    const double* q = x + c * p * 2;
    for (int64_t j = 1; j + 1 < p; ++j) {
      double ax = q[2 * j] - q[2 * j - 2], ay = q[2 * j + 1] - q[2 * j - 1];
      double bx = q[2 * j + 2] - q[2 * j], by = q[2 * j + 3] - q[2 * j + 1];
      if (ax * bx + ay * by < 0.0) ++n;
    }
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

}  // namespace mbtopo

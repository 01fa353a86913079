// SPDX-License-Identifier: GPL-3.0-or-later
// Local repair of the worst node orthogonality. See repair.hpp.
#include "mbtopo/repair.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace mbtopo {
namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

// |angle from r_xi = a - b to r_eta = c - d, signed counter-clockwise, degrees - 90|
inline double deviation(const double* a, const double* b, const double* c, const double* d) {
  const double rx = a[0] - b[0], ry = a[1] - b[1];
  const double ex = c[0] - d[0], ey = c[1] - d[1];
  return std::abs(std::atan2(rx * ey - ry * ex, rx * ex + ry * ey) * kDeg - 90.0);
}

// Least corner cross product and least corner sine of one cell.
inline void cell_minima(const double* const p[4], double& jmin, double& smin) {
  jmin = std::numeric_limits<double>::infinity();
  smin = jmin;
  for (int k = 0; k < 4; ++k) {
    const double* o = p[k];
    const double* n = p[(k + 1) & 3];
    const double* v = p[(k + 3) & 3];
    const double ax = n[0] - o[0], ay = n[1] - o[1], bx = v[0] - o[0], by = v[1] - o[1];
    const double j = ax * by - ay * bx;
    const double ln = std::hypot(ax, ay) * std::hypot(bx, by);
    jmin = std::min(jmin, j);
    smin = std::min(smin, ln > 0 ? j / ln : -1.0);
  }
}

// CSR of the rows of a (rows, k) id table that hold each node, each row once per node.
void incidence(const int64_t* rows, int64_t n_rows, int k, int64_t n_nodes,
               std::vector<int64_t>& start, std::vector<int64_t>& of) {
  start.assign(n_nodes + 1, 0);
  auto each = [&](auto&& f) {
    for (int64_t r = 0; r < n_rows; ++r)
      for (int a = 0; a < k; ++a) {
        const int64_t v = rows[r * k + a];
        bool seen = false;
        for (int b = 0; b < a; ++b) seen = seen || rows[r * k + b] == v;
        if (!seen) f(v, r);
      }
  };
  each([&](int64_t v, int64_t) { ++start[v + 1]; });
  for (int64_t v = 0; v < n_nodes; ++v) start[v + 1] += start[v];
  of.assign(start[n_nodes], 0);
  std::vector<int64_t> fill(start.begin(), start.end() - 1);
  each([&](int64_t v, int64_t r) { of[fill[v]++] = r; });
}

struct Search {
  double* xy;
  const int64_t* four;
  const int64_t* cells;
  const RepairOptions& opt;
  std::vector<int64_t> occ, cel;  // the stencil rows and cells of the node searched
  std::vector<double> jlim, slim;

  // (largest deviation, sum of squares) over the rows, with node m at (x, y); +inf if a cell
  // falls below its limits
  void score(int64_t m, double x, double y, double& dmax, double& dsum) const {
    const double keep[2] = {xy[2 * m], xy[2 * m + 1]};
    xy[2 * m] = x;
    xy[2 * m + 1] = y;
    dmax = -1.0;
    dsum = 0.0;
    bool ok = true;
    for (std::size_t c = 0; c < cel.size() && ok; ++c) {
      const int64_t* q = cells + 4 * cel[c];
      const double* p[4] = {xy + 2 * q[0], xy + 2 * q[1], xy + 2 * q[2], xy + 2 * q[3]};
      double j, s;
      cell_minima(p, j, s);
      ok = j >= jlim[c] && s >= slim[c];
    }
    if (ok) {
      for (int64_t r : occ) {
        const int64_t* f = four + 4 * r;
        const double d = deviation(xy + 2 * f[0], xy + 2 * f[1], xy + 2 * f[2], xy + 2 * f[3]);
        dmax = std::max(dmax, d);
        dsum += d * d;
      }
    } else {
      dmax = dsum = std::numeric_limits<double>::infinity();
    }
    xy[2 * m] = keep[0];
    xy[2 * m + 1] = keep[1];
  }

  bool run(int64_t m, int64_t pivot) {
    jlim.resize(cel.size());
    slim.resize(cel.size());
    double edge = std::numeric_limits<double>::infinity();
    const double x0 = xy[2 * m], y0 = xy[2 * m + 1];
    for (std::size_t c = 0; c < cel.size(); ++c) {
      const int64_t* q = cells + 4 * cel[c];
      const double* p[4] = {xy + 2 * q[0], xy + 2 * q[1], xy + 2 * q[2], xy + 2 * q[3]};
      double j, s;
      cell_minima(p, j, s);
      jlim[c] = std::min(j, opt.floor_jacobian);
      slim[c] = std::min(s, opt.floor_sine);
      for (int k = 0; k < 4; ++k) {
        const double e = std::hypot(p[k][0] - x0, p[k][1] - y0);
        if (e > 0) edge = std::min(edge, e);
      }
    }
    double fmax, fsum;
    score(m, x0, y0, fmax, fsum);
    if (!std::isfinite(edge) || !std::isfinite(fmax)) return false;
    static const double r2 = std::sqrt(0.5);
    static const double dirs[8][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}, {r2, r2}, {-r2, r2}, {r2, -r2}, {-r2, -r2}};
    double x = x0, y = y0, cx = 0, cy = 0, r = 0, phi = 0, h;
    if (pivot >= 0) {
      cx = xy[2 * pivot];
      cy = xy[2 * pivot + 1];
      r = std::hypot(x0 - cx, y0 - cy);
      phi = std::atan2(y0 - cy, x0 - cx);
      h = 0.25 * edge / std::max(r, 1e-300);
    } else {
      h = 0.25 * edge;
    }
    const double h0 = h;
    for (int it = 0; it < opt.iterations; ++it) {
      double bmax = fmax, bsum = fsum, bx = x, by = y, bphi = phi;
      bool better = false;
      const int nd = pivot >= 0 ? 2 : 8;
      for (int k = 0; k < nd; ++k) {
        double px, py, pa = phi;
        if (pivot >= 0) {
          pa = phi + (k == 0 ? h : -h);
          px = cx + r * std::cos(pa);
          py = cy + r * std::sin(pa);
        } else {
          px = x + h * dirs[k][0];
          py = y + h * dirs[k][1];
        }
        double smax, ssum;
        score(m, px, py, smax, ssum);
        if (smax < bmax || (smax == bmax && ssum < bsum)) {
          bmax = smax, bsum = ssum, bx = px, by = py, bphi = pa;
          better = true;
        }
      }
      if (!better) {
        h *= 0.5;
        if (h < opt.min_step * h0) break;
        continue;
      }
      x = bx, y = by, phi = bphi, fmax = bmax, fsum = bsum;
    }
    if (x == x0 && y == y0) return false;
    xy[2 * m] = x;
    xy[2 * m + 1] = y;
    return true;
  }
};

}  // namespace

RepairResult repair_orthogonality(double* xy, int64_t n_nodes, const int64_t* onode,
                                  const int64_t* four, int64_t n_occ, const int64_t* cells,
                                  int64_t n_cells, const uint8_t* movable, const int64_t* pivot,
                                  const RepairOptions& opt) {
  std::vector<int64_t> occ_start, occ_of, cell_start, cell_of;
  incidence(four, n_occ, 4, n_nodes, occ_start, occ_of);
  incidence(cells, n_cells, 4, n_nodes, cell_start, cell_of);
  std::vector<double> d(n_nodes);
  std::vector<uint8_t> near(n_nodes);
  Search s{xy, four, cells, opt, {}, {}, {}, {}};
  RepairResult res;
  auto offenders = [&]() {
    std::fill(d.begin(), d.end(), 0.0);
    for (int64_t r = 0; r < n_occ; ++r) {
      const int64_t* f = four + 4 * r;
      d[onode[r]] = std::max(d[onode[r]], deviation(xy + 2 * f[0], xy + 2 * f[1], xy + 2 * f[2], xy + 2 * f[3]));
    }
    bool any = false;
    std::fill(near.begin(), near.end(), uint8_t(0));
    for (int64_t r = 0; r < n_occ; ++r) {
      const int64_t v = onode[r];
      if (!((movable[v] && d[v] >= opt.limit_free) || d[v] > opt.limit_all)) continue;
      any = true;
      near[v] = 1;
      for (int a = 0; a < 4; ++a) near[four[4 * r + a]] = 1;
    }
    return any;
  };
  while (res.rounds < opt.rounds && offenders()) {
    ++res.rounds;
    int64_t moved = 0;
    for (int64_t m = 0; m < n_nodes; ++m) {
      if (!near[m] || !movable[m]) continue;
      s.occ.assign(occ_of.begin() + occ_start[m], occ_of.begin() + occ_start[m + 1]);
      s.cel.assign(cell_of.begin() + cell_start[m], cell_of.begin() + cell_start[m + 1]);
      moved += s.run(m, pivot[m]);
    }
    res.moves += moved;
    if (!moved) break;
  }
  res.cleared = !offenders();
  return res;
}

}  // namespace mbtopo

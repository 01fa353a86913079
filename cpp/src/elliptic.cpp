// SPDX-License-Identifier: GPL-3.0-or-later
// Elliptic smoothing on the unstructured view of a multiblock grid. See elliptic.hpp.
#include "mbtopo/elliptic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mbtopo/errors.hpp"

namespace mbtopo {
namespace {

struct Corner {  // one cell seen from one of its nodes, counter-clockwise: c -> a -> d -> b
  int64_t a, d, b;
};

// Derivatives of the point update at one free node, from its 8 neighbours.
struct Local {
  double xe, ye, xw, yw, xn, yn, xs, ys, xxe, yxe;  // xxe, yxe: cross derivative x_xieta
};

inline Local gather(const double* xy, const int64_t* s) {
  Local l;
  l.xe = xy[2 * s[0]];
  l.ye = xy[2 * s[0] + 1];
  l.xn = xy[2 * s[2]];
  l.yn = xy[2 * s[2] + 1];
  l.xw = xy[2 * s[4]];
  l.yw = xy[2 * s[4] + 1];
  l.xs = xy[2 * s[6]];
  l.ys = xy[2 * s[6] + 1];
  l.xxe = 0.25 * (xy[2 * s[1]] - xy[2 * s[7]] - xy[2 * s[3]] + xy[2 * s[5]]);
  l.yxe = 0.25 * (xy[2 * s[1] + 1] - xy[2 * s[7] + 1] - xy[2 * s[3] + 1] + xy[2 * s[5] + 1]);
  return l;
}

// The TTM point update with J^2 P = alpha phi, J^2 Q = gamma psi (Thomas-Middlecoff form).
// Writes the target position (before relaxation) and the local length scale squared.
inline void target(const Local& l, double phi, double psi, double& tx, double& ty, double& h2) {
  const double x_xi = 0.5 * (l.xe - l.xw), y_xi = 0.5 * (l.ye - l.yw);
  const double x_eta = 0.5 * (l.xn - l.xs), y_eta = 0.5 * (l.yn - l.ys);
  const double alpha = x_eta * x_eta + y_eta * y_eta;
  const double beta = x_xi * x_eta + y_xi * y_eta;
  const double gamma = x_xi * x_xi + y_xi * y_xi;
  const double den = 2.0 * (alpha + gamma);
  tx = (alpha * (l.xe + l.xw + phi * x_xi) + gamma * (l.xn + l.xs + psi * x_eta) -
        2.0 * beta * l.xxe) / den;
  ty = (alpha * (l.ye + l.yw + phi * y_xi) + gamma * (l.yn + l.ys + psi * y_eta) -
        2.0 * beta * l.yxe) / den;
  h2 = std::min(alpha, gamma);
}
// From alpha (xe - 2x + xw + phi x_xi) + gamma (xn - 2x + xs + psi x_eta) - 2 beta x_xieta = 0.

// The guards look at the ring of a free node c in two groups of four: the spoke ends n0 n2 n4 n6
// (E N W S, with E again as the next spoke of S) and the cell tips n1 n3 n5 n7 (NE NW SW SE);
// cell k is (c, n2k, n2k+1, n2k+2). A move of c changes 12 corners, 3 per cell (at c, at n2k and
// at n2k+2; not at the tip), and the cells are the lanes of a loop: with GNU vector extensions
// two cells per packed SSE2 operation. (Before, the ring was a struct of edge vectors, the
// corners were taken with rotated indices in scalar code and the ring was spilled to the stack:
// 616 instructions per guarded node update; now about 420. docs/benchmarks.md.)
struct RingSoA {
  double sx[5], sy[5];  // spoke ends E N W S, and E again
  double tx[4], ty[4];  // cell tips NE NW SW SE
};

template <class Id>
inline void ring_soa(const double* xy, const Id* s, RingSoA& r) {
  for (int k = 0; k < 4; ++k) {
    r.sx[k] = xy[2 * s[2 * k]];
    r.sy[k] = xy[2 * s[2 * k] + 1];
    r.tx[k] = xy[2 * s[2 * k + 1]];
    r.ty[k] = xy[2 * s[2 * k + 1] + 1];
  }
  r.sx[4] = r.sx[0];
  r.sy[4] = r.sy[0];
}

inline Local local_of(const RingSoA& r) {
  Local l;
  l.xe = r.sx[0];
  l.ye = r.sy[0];
  l.xn = r.sx[1];
  l.yn = r.sy[1];
  l.xw = r.sx[2];
  l.yw = r.sy[2];
  l.xs = r.sx[3];
  l.ys = r.sy[3];
  l.xxe = 0.25 * (r.tx[0] - r.tx[3] - r.tx[1] + r.tx[2]);
  l.yxe = 0.25 * (r.ty[0] - r.ty[3] - r.ty[1] + r.ty[2]);
  return l;
}

#if (defined(__GNUC__) || defined(__clang__)) && !defined(MBTOPO_SCALAR_LANES)
typedef double Lanes __attribute__((vector_size(16)));
typedef long long Mask __attribute__((vector_size(16)));
constexpr int kLanes = 2;
inline Lanes lanes(const double* p) { return Lanes{p[0], p[1]}; }  // from registers, not a wide load
inline Lanes splat(double v) { return Lanes{v, v}; }
inline bool all_of(Mask m) { return (m[0] & m[1]) != 0; }
inline Lanes select(Mask m, Lanes a, Lanes b) {  // m ? a : b, lane by lane
#if defined(__clang__)
  return (Lanes)((m & (Mask)a) | (~m & (Mask)b));  // the casts keep the bits
#else
  return m ? a : b;
#endif
}
inline double min_of(Lanes v) { return std::min(v[0], v[1]); }
inline double lane(Lanes v, int u) { return v[u]; }
#else
using Lanes = double;
using Mask = bool;
constexpr int kLanes = 1;
inline Lanes lanes(const double* p) { return *p; }
inline Lanes splat(double v) { return v; }
inline bool all_of(Mask m) { return m; }
inline Lanes select(Mask m, Lanes a, Lanes b) { return m ? a : b; }
inline double min_of(Lanes v) { return v; }
inline double lane(Lanes v, int) { return v; }
#endif

// The corners of cells k .. k + kLanes - 1 at c, at p = n2k and at r = n2k+2: cross products j
// (J = u x v for the corner's edges u, v, counter-clockwise) and products q = |u|^2 |v|^2.
inline void cell_corners(const RingSoA& r, int k, Lanes cx, Lanes cy, Lanes* j, Lanes* q) {
  const Lanes sx = lanes(r.sx + k), sy = lanes(r.sy + k);
  const Lanes sx1 = lanes(r.sx + k + 1), sy1 = lanes(r.sy + k + 1);
  const Lanes tx = lanes(r.tx + k), ty = lanes(r.ty + k);
  const Lanes dx = sx - cx, dy = sy - cy, dx1 = sx1 - cx, dy1 = sy1 - cy;  // spokes k, k + 1
  const Lanes dl = dx * dx + dy * dy, dl1 = dx1 * dx1 + dy1 * dy1;
  const Lanes ex = tx - sx, ey = ty - sy, fx = tx - sx1, fy = ty - sy1;  // n2k -> tip, n2k+2 -> tip
  const Lanes el = ex * ex + ey * ey, fl = fx * fx + fy * fy;
  j[0] = dx * dy1 - dy * dx1;  // at c: c -> p and c -> r
  q[0] = dl * dl1;
  j[1] = ey * dx - ex * dy;  // at p: p -> q and p -> c
  q[1] = el * dl;
  j[2] = dy1 * fx - dx1 * fy;  // at r: r -> c and r -> q
  q[2] = dl1 * fl;
}

// The valid-grid guard: a move is accepted if every corner it changes keeps J >= jmin and
// sin^2 >= its cell's floor s4[k] (>= 0 in a valid grid), i.e. J^2 >= s4[k] |u|^2 |v|^2.
inline bool valid_move(const RingSoA& r, double cx, double cy, double jmin, const double* s4) {
  const Lanes c_x = splat(cx), c_y = splat(cy), j0 = splat(jmin);
  Mask ok = c_x == c_x;  // all true (cx is finite); no early exit: the tests run without branches
  for (int k = 0; k < 4; k += kLanes) {
    Lanes j[3], q[3];
    cell_corners(r, k, c_x, c_y, j, q);
    const Lanes s0 = lanes(s4 + k);
    for (int t = 0; t < 3; ++t) ok &= (j[t] >= j0) & (j[t] * j[t] >= s0 * q[t]);
  }
  return all_of(ok);
}

// The cell floors of the valid-grid guard: a corner of a cell keeps at least a quarter of the
// least corner sine the cell had when the guard took over (sin^2: 1/16), or the grid's least
// sine if that is larger.
constexpr double kCellSineKeep2 = 1.0 / 16.0;

// Least sin^2 of the 4 corners of cells k .. k + kLanes - 1 around c (the tip corner too; -1
// for a corner that is not positive): the cell floors' starting values.
inline Lanes cell_sines(const RingSoA& r, int k, Lanes cx, Lanes cy) {
  Lanes j[4], q[4];
  cell_corners(r, k, cx, cy, j, q);
  const Lanes ex = lanes(r.tx + k) - lanes(r.sx + k), ey = lanes(r.ty + k) - lanes(r.sy + k);
  const Lanes fx = lanes(r.tx + k) - lanes(r.sx + k + 1), fy = lanes(r.ty + k) - lanes(r.sy + k + 1);
  j[3] = fx * ey - fy * ex;  // at the tip q: q -> r and q -> p
  q[3] = (fx * fx + fy * fy) * (ex * ex + ey * ey);
  const Lanes zero = splat(0.0), minus_one = splat(-1.0);
  Lanes m = splat(std::numeric_limits<double>::infinity());
  for (int t = 0; t < 4; ++t) {
    const Lanes v = select((q[t] > zero) & (j[t] > zero), j[t] * j[t] / q[t], minus_one);
    m = select(v < m, v, m);
  }
  return m;
}

// The tangled-grid guard: no corner that is positive before the move may become <= 0 (a fold
// elsewhere in the stencil must not let a valid cell invert), and no corner may end below the
// smallest corner of the stencil before the move (the worst fold does not deepen).
inline bool untangle_move(const RingSoA& r, double x0, double y0, double px, double py) {
  Lanes before[4 / kLanes][3], after[4 / kLanes][3], unused[3];
  const Lanes zero = splat(0.0);
  Lanes floor_j = zero;
  for (int k = 0; k < 4; k += kLanes) {
    cell_corners(r, k, splat(x0), splat(y0), before[k / kLanes], unused);
    cell_corners(r, k, splat(px), splat(py), after[k / kLanes], unused);
    for (int t = 0; t < 3; ++t)
      floor_j = select(before[k / kLanes][t] < floor_j, before[k / kLanes][t], floor_j);
  }
  const Lanes fl = splat(min_of(floor_j));
  Mask ok = zero == zero;
  for (int k = 0; k < 4 / kLanes; ++k)
    for (int t = 0; t < 3; ++t) ok &= (after[k][t] >= fl) & ((before[k][t] <= zero) | (after[k][t] > zero));
  return all_of(ok);
}

void check_stencil(const Stencil& st, int64_t n_nodes) {
  if (st.nbr.size() != 8 * st.free_nodes.size())
    throw ContractError("elliptic: stencil must have 8 neighbours per free node");
  for (int64_t v : st.nbr)
    if (v < 0 || v >= n_nodes) throw ContractError("elliptic: stencil node id out of range");
  for (int64_t v : st.free_nodes)
    if (v < 0 || v >= n_nodes) throw ContractError("elliptic: free node id out of range");
}

// Smallest corner cross product and signed corner sin^2 over the cells around free nodes.
void stencil_minima(const double* xy, const Stencil& st, double& jmin, double& smin) {
  const Lanes zero = splat(0.0), minus_one = splat(-1.0);
  Lanes mj = splat(std::numeric_limits<double>::infinity()), ms = mj;
  for (std::size_t i = 0; i < st.free_nodes.size(); ++i) {
    const int64_t c = st.free_nodes[i];
    RingSoA ring;
    ring_soa(xy, st.nbr.data() + 8 * i, ring);
    const Lanes cx = splat(xy[2 * c]), cy = splat(xy[2 * c + 1]);
    for (int k = 0; k < 4; k += kLanes) {
      Lanes j[3], q[3];
      cell_corners(ring, k, cx, cy, j, q);
      for (int t = 0; t < 3; ++t) {
        // signed sin^2 of the corner as in corner(): q > 0 ? (j >= 0 ? j^2/q : -j^2/q) : -1
        const Lanes s2 = j[t] * j[t] / q[t];
        const Lanes v = select(q[t] > zero, select(j[t] >= zero, s2, -s2), minus_one);
        mj = select(j[t] < mj, j[t], mj);
        ms = select(v < ms, v, ms);
      }
    }
  }
  jmin = min_of(mj);
  smin = min_of(ms);
}

}  // namespace

Stencil build_stencil(const int64_t* cells, int64_t n_cells, int64_t n_nodes,
                      const uint8_t* fixed) {
  if (n_cells < 0 || n_nodes < 0) throw ContractError("build_stencil: negative sizes");
  std::vector<int64_t> count(n_nodes + 1, 0);
  for (int64_t c = 0; c < 4 * n_cells; ++c) {
    const int64_t v = cells[c];
    if (v < 0 || v >= n_nodes)
      throw ContractError("build_stencil: cell " + std::to_string(c / 4) + " has node id " +
                          std::to_string(v) + " outside 0.." + std::to_string(n_nodes - 1));
    ++count[v + 1];
  }
  for (int64_t v = 0; v < n_nodes; ++v) count[v + 1] += count[v];
  std::vector<Corner> around(4 * n_cells);
  std::vector<int64_t> fill(count.begin(), count.end() - 1);
  for (int64_t c = 0; c < n_cells; ++c) {
    const int64_t* q = cells + 4 * c;
    for (int k = 0; k < 4; ++k)
      around[fill[q[k]]++] = Corner{q[(k + 1) % 4], q[(k + 2) % 4], q[(k + 3) % 4]};
  }
  Stencil st;
  for (int64_t v = 0; v < n_nodes; ++v) {
    if (fixed[v]) continue;
    const int64_t b = count[v], e = count[v + 1];
    bool ok = (e - b == 4);
    int64_t nb[8];
    if (ok) {
      // Chain the cells counter-clockwise: a cell (v, a, d, b) is followed by the one whose
      // a is this one's b.
      bool used[4] = {false, false, false, false};
      int cur = 0;
      used[0] = true;
      for (int step = 0; step < 4 && ok; ++step) {
        const Corner& cc = around[b + cur];
        nb[2 * step] = cc.a;
        nb[2 * step + 1] = cc.d;
        if (step == 3) {
          ok = (cc.b == around[b].a);
          break;
        }
        int next = -1;
        for (int k = 0; k < 4; ++k)
          if (!used[k] && around[b + k].a == cc.b) next = k;
        if (next < 0) ok = false;
        else {
          used[next] = true;
          cur = next;
        }
      }
    }
    if (!ok) {
      st.irregular.push_back(v);
      continue;
    }
    st.free_nodes.push_back(v);
    st.nbr.insert(st.nbr.end(), nb, nb + 8);
  }
  return st;
}

void control_functions(const double* xy, const Stencil& st, double clip, double* phi,
                       double* psi) {
  const int64_t m = static_cast<int64_t>(st.free_nodes.size());
  for (int64_t i = 0; i < m; ++i) {
    const int64_t* s = st.nbr.data() + 8 * i;
    const int64_t c = st.free_nodes[i];
    const Local l = gather(xy, s);
    const double x = xy[2 * c], y = xy[2 * c + 1];
    const double x_xi = 0.5 * (l.xe - l.xw), y_xi = 0.5 * (l.ye - l.yw);
    const double x_eta = 0.5 * (l.xn - l.xs), y_eta = 0.5 * (l.yn - l.ys);
    const double x_xixi = l.xe - 2 * x + l.xw, y_xixi = l.ye - 2 * y + l.yw;
    const double x_ee = l.xn - 2 * x + l.xs, y_ee = l.yn - 2 * y + l.ys;
    const double g = x_xi * x_xi + y_xi * y_xi, a = x_eta * x_eta + y_eta * y_eta;
    double p = g > 0 ? -(x_xi * x_xixi + y_xi * y_xixi) / g : 0.0;
    double q = a > 0 ? -(x_eta * x_ee + y_eta * y_ee) / a : 0.0;
    phi[i] = std::clamp(p, -clip, clip);
    psi[i] = std::clamp(q, -clip, clip);
  }
}

namespace {

// The free nodes in the order the sweeps visit them (even list positions, then odd), each as 9
// ids (the node, then its 8 neighbours) with its two control values next to them in a second
// array: one sequential stream per sweep instead of the strided reads of nbr (64 bytes per node,
// every other cache line), free_nodes and phi/psi. Id is int32_t when the node ids fit (36 + 16
// bytes per node), int64_t otherwise. Built once per smooth() call.
template <class Id>
struct Visits {
  std::vector<Id> ids;     // 9 per visit: the node, then E NE N NW W SW S SE
  std::vector<double> pq;  // phi, psi per visit (0, 0 without control functions)
  std::vector<int64_t> list;  // the visit's position in the stencil's list (anchor, radius)

  Visits(const Stencil& st, const double* phi, const double* psi) {
    const int64_t m = static_cast<int64_t>(st.free_nodes.size());
    ids.resize(9 * m);
    pq.resize(2 * m);
    list.resize(m);
    for (int64_t k = 0; k < m; ++k) {
      const int64_t i = k < (m + 1) / 2 ? 2 * k : 2 * (k - (m + 1) / 2) + 1;
      list[k] = i;
      ids[9 * k] = static_cast<Id>(st.free_nodes[i]);
      for (int t = 0; t < 8; ++t) ids[9 * k + 1 + t] = static_cast<Id>(st.nbr[8 * i + t]);
      pq[2 * k] = phi ? phi[i] : 0.0;
      pq[2 * k + 1] = psi ? psi[i] : 0.0;
    }
  }
};

// One sweep over all free nodes (Gauss-Seidel, in place); returns max (|dx|/h)^2.
template <class Id>
double sweep(double* xy, const Visits<Id>& v, const int64_t* anchor, const std::vector<double>& radius,
             const SmoothOptions& opt, bool valid, double jmin, double smin, const double* floors,
             SmoothResult& res) {
  double change2 = 0.0;
  const double uniform[4] = {smin, smin, smin, smin};
  const int64_t m = static_cast<int64_t>(v.list.size());
  for (int64_t k = 0; k < m; ++k) {
    const Id* s = v.ids.data() + 9 * k + 1;
    const int64_t c = v.ids[9 * k];
    RingSoA ring;
    ring_soa(xy, s, ring);
    const Local l = local_of(ring);
    double tx, ty, h2;
    target(l, v.pq[2 * k], v.pq[2 * k + 1], tx, ty, h2);
    const double x0 = xy[2 * c], y0 = xy[2 * c + 1];
    const double rx = opt.omega * (tx - x0), ry = opt.omega * (ty - y0);
    if (!std::isfinite(rx) || !std::isfinite(ry)) continue;
    const int64_t a = anchor ? anchor[v.list[k]] : -1;
    double dx = 0.0, dy = 0.0;
    int tries = 0;
    // The common case first, in straight-line code: no anchor, a valid grid, the whole step
    // (x0 + 1.0 * rx is x0 + rx exactly). Otherwise, or if it fails the guard, the general loop.
    bool done = false;
    if (a < 0 && valid && opt.guard) {
      const double px = x0 + rx, py = y0 + ry;
      if (valid_move(ring, px, py, jmin, floors ? floors + 4 * k : uniform)) {
        dx = px - x0;
        dy = py - y0;
        done = true;
      } else {
        tries = 1;
      }
    }
    for (double f = tries ? 0.5 : 1.0; !done && tries < 3; ++tries, f *= 0.5) {
      double px = x0 + f * rx, py = y0 + f * ry;
      if (a >= 0) {  // back onto the circle of the starting radius about the anchor
        const double vx = px - xy[2 * a], vy = py - xy[2 * a + 1];
        const double lv = std::hypot(vx, vy);
        if (lv > 0) {
          px = xy[2 * a] + radius[v.list[k]] * vx / lv;
          py = xy[2 * a + 1] + radius[v.list[k]] * vy / lv;
        }
      }
      dx = px - x0;
      dy = py - y0;
      if (!opt.guard) break;
      bool ok;
      if (valid) {
        ok = valid_move(ring, px, py, jmin, floors ? floors + 4 * k : uniform);
      } else {
        ok = untangle_move(ring, x0, y0, px, py);
      }
      if (ok) break;
    }
    if (tries == 3) {
      ++res.rejected;
      continue;
    }
    if (tries > 0) ++res.halved;
    xy[2 * c] = x0 + dx;
    xy[2 * c + 1] = y0 + dy;
    if (h2 > 0) change2 = std::max(change2, (dx * dx + dy * dy) / h2);
  }
  return change2;
}

template <class Id>
void sweeps(double* xy, const Stencil& st, const double* phi, const double* psi, const int64_t* anchor,
            const std::vector<double>& radius, const SmoothOptions& opt, double jmin, double smin,
            SmoothResult& res) {
  const Visits<Id> visits(st, phi, psi);
  bool valid = jmin > 0;
  std::vector<double> floors;
  auto make_floors = [&]() {
    const int64_t m = static_cast<int64_t>(visits.list.size());
    floors.resize(4 * m);
    for (int64_t k = 0; k < m; ++k) {
      RingSoA ring;
      ring_soa(xy, visits.ids.data() + 9 * k + 1, ring);
      const int64_t c = visits.ids[9 * k];
      for (int t = 0; t < 4; t += kLanes) {
        const Lanes f = splat(kCellSineKeep2) * cell_sines(ring, t, splat(xy[2 * c]), splat(xy[2 * c + 1]));
        const Lanes fl = select(f > splat(smin), f, splat(smin));
        for (int u = 0; u < kLanes; ++u) floors[4 * k + t + u] = lane(fl, u);
      }
    }
  };
  if (valid) make_floors();
  for (int k = 0; k < opt.max_sweeps; ++k) {
    if (!valid && opt.guard && k > 0) {
      // Still tangled: has the last sweep untangled it? Then smooth on under the valid-grid
      // guard, with the floors of the untangled grid.
      double j, s2;
      stencil_minima(xy, st, j, s2);
      if (j > 0) {
        valid = true;
        jmin = j;
        smin = s2;
        make_floors();
      }
    }
    const double change2 = sweep(xy, visits, anchor, radius, opt, valid, jmin, smin,
                                 floors.empty() ? nullptr : floors.data(), res);
    res.sweeps = k + 1;
    res.last_change = std::sqrt(change2);
    if (res.last_change < opt.tol) {
      res.converged = true;
      break;
    }
  }
}

}  // namespace

// The guard. Let Jmin and Smin be the smallest corner cross product and corner sine over the
// cells around free nodes before smoothing. If Jmin > 0 (a valid grid), a node move is accepted
// only if every corner it changes keeps J >= Jmin and sin >= Smin: neither minimum can then
// decrease, and no cell can invert. If the starting grid is already tangled (Jmin <= 0), a move
// is accepted if no corner it changes gets a smaller cross product than the smallest of the
// corners before the move, and no corner it changes crosses zero from positive (checked corner
// by corner: with one folded corner in the stencil, testing only the stencil's minimum let a
// valid neighbouring cell invert, block 211 of the automatic 30P-30N grid). A rejected move
// is retried with half and a quarter of the step, then dropped for this sweep. After the first sweep that leaves
// every corner positive, the valid-grid guard takes over with that grid's minima as floors, so
// from then on no corner sine drops below the untangled grid's least one (before, a tangled
// start left the sines unguarded for all 500 sweeps: the automatic 30P-30N grid's least corner
// sine went to 6.9e-8, 5.5e-6 with the switch).
SmoothResult smooth(double* xy, int64_t n_nodes, const Stencil& st, const double* phi,
                    const double* psi, const int64_t* anchor, const SmoothOptions& opt) {
  check_stencil(st, n_nodes);
  std::vector<double> radius;
  if (anchor) {
    radius.resize(st.free_nodes.size());
    for (std::size_t i = 0; i < st.free_nodes.size(); ++i) {
      const int64_t a = anchor[i], c = st.free_nodes[i];
      if (a >= n_nodes) throw ContractError("smooth: anchor node id out of range");
      radius[i] = a < 0 ? 0.0 : std::hypot(xy[2 * c] - xy[2 * a], xy[2 * c + 1] - xy[2 * a + 1]);
    }
  }
  if (!(opt.omega > 0.0 && opt.omega < 2.0))
    throw ContractError("smooth: omega must lie in (0, 2)");
  SmoothResult res;
  double jmin, smin;
  stencil_minima(xy, st, jmin, smin);
  if (st.free_nodes.empty()) {
    res.converged = true;
    return res;
  }
  res.floor_jacobian = jmin;
  res.floor_scaled = smin >= 0 ? std::sqrt(smin) : -std::sqrt(-smin);
  if (n_nodes <= std::numeric_limits<int32_t>::max())
    sweeps<int32_t>(xy, st, phi, psi, anchor, radius, opt, jmin, smin, res);
  else
    sweeps<int64_t>(xy, st, phi, psi, anchor, radius, opt, jmin, smin, res);
  return res;
}

double jacobi_sweep(const double* xy_in, double* xy_out, int64_t n_nodes, const Stencil& st,
                    const double* phi, const double* psi, double omega) {
  check_stencil(st, n_nodes);
  std::copy(xy_in, xy_in + 2 * n_nodes, xy_out);
  const int64_t m = static_cast<int64_t>(st.free_nodes.size());
  double change2 = 0.0;
  for (int64_t i = 0; i < m; ++i) {
    const int64_t c = st.free_nodes[i];
    const Local l = gather(xy_in, st.nbr.data() + 8 * i);
    double tx, ty, h2;
    target(l, phi ? phi[i] : 0.0, psi ? psi[i] : 0.0, tx, ty, h2);
    const double dx = omega * (tx - xy_in[2 * c]), dy = omega * (ty - xy_in[2 * c + 1]);
    xy_out[2 * c] = xy_in[2 * c] + dx;
    xy_out[2 * c + 1] = xy_in[2 * c + 1] + dy;
    if (h2 > 0) change2 = std::max(change2, (dx * dx + dy * dy) / h2);
  }
  return std::sqrt(change2);
}

namespace {
// Corner cross products j and sines s of the k cells of p (k x 4 corners x 2), each corner
// between the edges to the next and the previous node of its cell; NaN where an edge is zero
// long (0/0), as the numpy reference gives.
void ring_corners(const std::vector<double>& p, size_t k, std::vector<double>& j, std::vector<double>& s) {
  j.resize(4 * k);
  s.resize(4 * k);
  for (size_t c = 0; c < k; ++c)
    for (size_t i = 0; i < 4; ++i) {
      const double* a = &p[8 * c + 2 * i];
      const double* nx = &p[8 * c + 2 * ((i + 1) % 4)];
      const double* pv = &p[8 * c + 2 * ((i + 3) % 4)];
      const double ux = nx[0] - a[0], uy = nx[1] - a[1], vx = pv[0] - a[0], vy = pv[1] - a[1];
      const double cr = ux * vy - uy * vx;
      j[4 * c + i] = cr;
      s[4 * c + i] = cr / (std::hypot(ux, uy) * std::hypot(vx, vy));
    }
}

// Smallest value, NaN if any is NaN (numpy's min).
double min_of(const std::vector<double>& v) {
  double m = v[0];
  for (double x : v) {
    if (std::isnan(x)) return x;
    if (x < m) m = x;
  }
  return m;
}
}  // namespace

int64_t relax_irregular(double* xy, int64_t n_nodes, const int64_t* cells, int64_t n_cells,
                        const int64_t* nodes, int64_t n_vertices, const int64_t* ring_ptr,
                        const int64_t* ring_cells, double floor) {
  for (int64_t r = 0; r < n_vertices; ++r) {
    if (nodes[r] < 0 || nodes[r] >= n_nodes || ring_ptr[r] > ring_ptr[r + 1])
      throw ContractError("relax_irregular: bad vertex or ring");
    for (int64_t q = ring_ptr[r]; q < ring_ptr[r + 1]; ++q) {
      const int64_t c = ring_cells[q];
      if (c < 0 || c >= n_cells) throw ContractError("relax_irregular: ring cell out of range");
      for (int i = 0; i < 4; ++i)
        if (cells[4 * c + i] < 0 || cells[4 * c + i] >= n_nodes)
          throw ContractError("relax_irregular: cell node out of range");
    }
  }
  int64_t moved = 0;
  std::vector<double> p, j0, s0, j1, s1;
  std::vector<size_t> at;  // corners of the ring's cells that are the vertex
  for (int64_t r = 0; r < n_vertices; ++r) {
    const int64_t v = nodes[r];
    const size_t k = static_cast<size_t>(ring_ptr[r + 1] - ring_ptr[r]);
    if (k == 0) continue;
    p.resize(8 * k);
    at.clear();
    for (size_t c = 0; c < k; ++c) {
      const int64_t* cell = cells + 4 * ring_cells[ring_ptr[r] + static_cast<int64_t>(c)];
      for (size_t i = 0; i < 4; ++i) {
        p[8 * c + 2 * i] = xy[2 * cell[i]];
        p[8 * c + 2 * i + 1] = xy[2 * cell[i] + 1];
        if (cell[i] == v) at.push_back(4 * c + i);
      }
    }
    ring_corners(p, k, j0, s0);
    // the mean of the cells' centroids, summed in the reference's order
    double tx = 0.0, ty = 0.0;
    for (size_t c = 0; c < k; ++c) {
      double cx = p[8 * c], cy = p[8 * c + 1];
      for (size_t i = 1; i < 4; ++i) {
        cx += p[8 * c + 2 * i];
        cy += p[8 * c + 2 * i + 1];
      }
      tx = c == 0 ? cx / 4.0 : tx + cx / 4.0;
      ty = c == 0 ? cy / 4.0 : ty + cy / 4.0;
    }
    tx /= static_cast<double>(k);
    ty /= static_cast<double>(k);
    const double x0 = xy[2 * v], y0 = xy[2 * v + 1];
    const double smin0 = min_of(s0), jmin0 = min_of(j0);
    const double jlow = 0.0 < jmin0 ? 0.0 : jmin0;  // min(j0.min(), 0.0)
    for (double f : {1.0, 0.5, 0.25}) {
      const double nx = x0 + f * (tx - x0), ny = y0 + f * (ty - y0);
      for (size_t q : at) {
        p[2 * q] = nx;
        p[2 * q + 1] = ny;
      }
      ring_corners(p, k, j1, s1);
      if (min_of(s1) <= smin0) continue;
      const double jmin1 = min_of(j1);
      if (floor > 0 && jmin1 < floor) continue;
      if (floor <= 0) {
        // a tangled ring: invert no corner and deepen no fold
        bool refused = jmin1 < jlow;
        for (size_t q = 0; q < j0.size() && !refused; ++q) refused = j0[q] > 0 && j1[q] <= 0;
        if (refused) continue;
      }
      xy[2 * v] = nx;
      xy[2 * v + 1] = ny;
      ++moved;
      break;
    }
  }
  return moved;
}

}  // namespace mbtopo

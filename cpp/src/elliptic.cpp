// SPDX-License-Identifier: GPL-3.0-or-later
// Elliptic smoothing on the unstructured view of a multiblock grid. See elliptic.hpp.
#include "mbtopo/elliptic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "mbtopo/errors.hpp"

namespace mbtopo {
namespace {

struct Corner {  // one cell seen from one of its nodes, counter-clockwise: c -> a -> d -> b
  int64_t a, d, b;
};

inline double cross(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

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

// Corner Jacobians of the 4 cells around the free node c that change when c moves: in cell
// (c, p, q, r) (counter-clockwise) the corners at c, p and r (the corner at q does not use c).
// Cells: (c,E,NE,N), (c,N,NW,W), (c,W,SW,S), (c,S,SE,E).
struct CornerCheck {
  double min_j;      // smallest corner cross product
  double min_s2sgn;  // smallest signed sin^2 of a corner (sign of the cross product)
};

inline void corner(double px, double py, double ax, double ay, double bx, double by,
                   double& mj, double& ms) {
  // corner at p between edges p->a and p->b (a is the next node counter-clockwise).
  const double ux = ax - px, uy = ay - py, vx = bx - px, vy = by - py;
  const double c = cross(ux, uy, vx, vy);
  const double q = (ux * ux + uy * uy) * (vx * vx + vy * vy);
  mj = std::min(mj, c);
  const double s2 = q > 0 ? (c >= 0 ? c * c / q : -c * c / q) : -1.0;
  ms = std::min(ms, s2);
}

inline CornerCheck check(const double* xy, const int64_t* s, double cx, double cy) {
  double mj = std::numeric_limits<double>::infinity();
  double ms = std::numeric_limits<double>::infinity();
  static const int cyc[4][3] = {{0, 1, 2}, {2, 3, 4}, {4, 5, 6}, {6, 7, 0}};
  for (const auto& k : cyc) {
    const double px = xy[2 * s[k[0]]], py = xy[2 * s[k[0]] + 1];
    const double qx = xy[2 * s[k[1]]], qy = xy[2 * s[k[1]] + 1];
    const double rx = xy[2 * s[k[2]]], ry = xy[2 * s[k[2]] + 1];
    corner(cx, cy, px, py, rx, ry, mj, ms);  // at c: c->p and c->r
    corner(px, py, qx, qy, cx, cy, mj, ms);  // at p: p->q and p->c
    corner(rx, ry, cx, cy, qx, qy, mj, ms);  // at r: r->c and r->q
  }
  return {mj, ms};
}

// The 12 corner cross products of the 4 cells around c that change when c moves, in the
// order of check() (per cell: the corners at c, p and r).
inline void corners_of(const double* xy, const int64_t* s, double cx, double cy, double* out) {
  static const int cyc[4][3] = {{0, 1, 2}, {2, 3, 4}, {4, 5, 6}, {6, 7, 0}};
  int n = 0;
  for (const auto& k : cyc) {
    const double px = xy[2 * s[k[0]]], py = xy[2 * s[k[0]] + 1];
    const double qx = xy[2 * s[k[1]]], qy = xy[2 * s[k[1]] + 1];
    const double rx = xy[2 * s[k[2]]], ry = xy[2 * s[k[2]] + 1];
    out[n++] = cross(px - cx, py - cy, rx - cx, ry - cy);  // at c: c->p and c->r
    out[n++] = cross(qx - px, qy - py, cx - px, cy - py);  // at p: p->q and p->c
    out[n++] = cross(cx - rx, cy - ry, qx - rx, qy - ry);  // at r: r->c and r->q
  }
}

// The tangled-grid guard: no corner that is positive before the move may become <= 0 (a fold
// elsewhere in the stencil must not let a valid cell invert), and no corner may end below the
// smallest corner of the stencil before the move (the worst fold does not deepen).
inline bool untangle_move(const double* xy, const int64_t* s, double x0, double y0, double px,
                          double py) {
  double before[12], after[12];
  corners_of(xy, s, x0, y0, before);
  corners_of(xy, s, px, py, after);
  double floor_j = 0.0;
  for (double b : before) floor_j = std::min(floor_j, b);
  bool ok = true;
  for (int k = 0; k < 12; ++k) ok &= after[k] >= floor_j && (before[k] <= 0 || after[k] > 0);
  return ok;
}

// The valid-grid guard as a predicate. Around a free node c the 8 neighbours
// n0..n7 (E NE N NW W SW S SE) are fixed while c moves; the cells are (c, n2k, n2k+1, n2k+2).
// A move is accepted if every corner it changes keeps J >= jmin and sin^2 >= smin (smin >= 0
// in a valid grid), i.e. J >= jmin and J^2 >= smin |u|^2 |v|^2 for the corner's edges u, v.
struct Ring {  // what does not depend on c: the outer edges of the 4 cells
  double ex[4], ey[4], el[4];  // n2k -> n2k+1
  double fx[4], fy[4], fl[4];  // n2k+2 -> n2k+1
  double nx[8], ny[8];
};

inline void ring_of(const double* xy, const int64_t* s, Ring& r) {
  for (int k = 0; k < 8; ++k) {
    r.nx[k] = xy[2 * s[k]];
    r.ny[k] = xy[2 * s[k] + 1];
  }
  for (int k = 0; k < 4; ++k) {
    const int p = 2 * k, q = 2 * k + 1, t = (2 * k + 2) & 7;
    r.ex[k] = r.nx[q] - r.nx[p];
    r.ey[k] = r.ny[q] - r.ny[p];
    r.el[k] = r.ex[k] * r.ex[k] + r.ey[k] * r.ey[k];
    r.fx[k] = r.nx[q] - r.nx[t];
    r.fy[k] = r.ny[q] - r.ny[t];
    r.fl[k] = r.fx[k] * r.fx[k] + r.fy[k] * r.fy[k];
  }
}

inline Local local_of(const Ring& r) {
  Local l;
  l.xe = r.nx[0];
  l.ye = r.ny[0];
  l.xn = r.nx[2];
  l.yn = r.ny[2];
  l.xw = r.nx[4];
  l.yw = r.ny[4];
  l.xs = r.nx[6];
  l.ys = r.ny[6];
  l.xxe = 0.25 * (r.nx[1] - r.nx[7] - r.nx[3] + r.nx[5]);
  l.yxe = 0.25 * (r.ny[1] - r.ny[7] - r.ny[3] + r.ny[5]);
  return l;
}

inline bool ok_corner(double c, double lu, double lv, double jmin, double smin) {
  return c >= jmin && c * c >= smin * (lu * lv);
}

inline bool valid_move(const Ring& r, double cx, double cy, double jmin, double smin) {
  double dx[4], dy[4], dl[4];  // spokes c -> n0, n2, n4, n6
  for (int k = 0; k < 4; ++k) {
    dx[k] = r.nx[2 * k] - cx;
    dy[k] = r.ny[2 * k] - cy;
    dl[k] = dx[k] * dx[k] + dy[k] * dy[k];
  }
  bool ok = true;  // no early exit: the 12 tests are cheap and vectorise without branches
  for (int k = 0; k < 4; ++k) {
    const int m = (k + 1) & 3;
    // corner at c: c -> p (spoke k) and c -> r (spoke m)
    ok &= ok_corner(cross(dx[k], dy[k], dx[m], dy[m]), dl[k], dl[m], jmin, smin);
    // corner at p: p -> q (ring edge e) and p -> c (minus spoke k)
    ok &= ok_corner(cross(r.ex[k], r.ey[k], -dx[k], -dy[k]), r.el[k], dl[k], jmin, smin);
    // corner at r: r -> c (minus spoke m) and r -> q (ring edge f)
    ok &= ok_corner(cross(-dx[m], -dy[m], r.fx[k], r.fy[k]), dl[m], r.fl[k], jmin, smin);
  }
  return ok;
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
  jmin = std::numeric_limits<double>::infinity();
  smin = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < st.free_nodes.size(); ++i) {
    const int64_t c = st.free_nodes[i];
    const CornerCheck k = check(xy, st.nbr.data() + 8 * i, xy[2 * c], xy[2 * c + 1]);
    jmin = std::min(jmin, k.min_j);
    smin = std::min(smin, k.min_s2sgn);
  }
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
  const int64_t m = static_cast<int64_t>(st.free_nodes.size());
  double jmin, smin;
  stencil_minima(xy, st, jmin, smin);
  if (m == 0) {
    res.converged = true;
    return res;
  }
  res.floor_jacobian = jmin;
  res.floor_scaled = smin >= 0 ? std::sqrt(smin) : -std::sqrt(-smin);
  bool valid = jmin > 0;
  for (int sweep = 0; sweep < opt.max_sweeps; ++sweep) {
    double change2 = 0.0;
    if (!valid && opt.guard && sweep > 0) {
      // Still tangled: has the last sweep untangled it? Then smooth on under the valid-grid
      // guard, with the floors of the untangled grid.
      double j, s2;
      stencil_minima(xy, st, j, s2);
      if (j > 0) {
        valid = true;
        jmin = j;
        smin = s2;
      }
    }
    // Even list positions first, then odd: consecutive updates are then (for block-ordered
    // ids) not neighbours, so the CPU can overlap them instead of waiting on the last write.
    for (int64_t k = 0; k < m; ++k) {
      const int64_t i = k < (m + 1) / 2 ? 2 * k : 2 * (k - (m + 1) / 2) + 1;
      const int64_t* s = st.nbr.data() + 8 * i;
      const int64_t c = st.free_nodes[i];
      Ring ring;
      ring_of(xy, s, ring);
      const Local l = local_of(ring);
      double tx, ty, h2;
      target(l, phi ? phi[i] : 0.0, psi ? psi[i] : 0.0, tx, ty, h2);
      const double x0 = xy[2 * c], y0 = xy[2 * c + 1];
      const double rx = opt.omega * (tx - x0), ry = opt.omega * (ty - y0);
      if (!std::isfinite(rx) || !std::isfinite(ry)) continue;
      const int64_t a = anchor ? anchor[i] : -1;
      double dx = 0.0, dy = 0.0;
      int tries = 0;
      for (double f = 1.0; tries < 3; ++tries, f *= 0.5) {
        double px = x0 + f * rx, py = y0 + f * ry;
        if (a >= 0) {  // back onto the circle of the starting radius about the anchor
          const double vx = px - xy[2 * a], vy = py - xy[2 * a + 1];
          const double lv = std::hypot(vx, vy);
          if (lv > 0) {
            px = xy[2 * a] + radius[i] * vx / lv;
            py = xy[2 * a + 1] + radius[i] * vy / lv;
          }
        }
        dx = px - x0;
        dy = py - y0;
        if (!opt.guard) break;
        bool ok;
        if (valid) {
          ok = valid_move(ring, px, py, jmin, smin);
        } else {
          ok = untangle_move(xy, s, x0, y0, px, py);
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
    res.sweeps = sweep + 1;
    res.last_change = std::sqrt(change2);
    if (res.last_change < opt.tol) {
      res.converged = true;
      break;
    }
  }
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

}  // namespace mbtopo

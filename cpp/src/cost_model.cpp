// SPDX-License-Identifier: GPL-3.0-or-later
// CostModel: derived tables from the flat arrays, checked once per job.
#include <algorithm>
#include <cmath>
#include <string>

#include "mbtopo/cost.hpp"
#include "mbtopo/errors.hpp"

namespace mbtopo {

namespace {
std::string S(int64_t v) { return std::to_string(v); }
}  // namespace

CostModel::CostModel(TopologyArrays t) : t_(std::move(t)) {
  const int64_t nc = t_.nc, p = t_.p, nv = t_.nv, nb = t_.nb;
  if (p < 3) throw TopologyError("curves need at least p = 3 points for processing, got p = " + S(p));
  if (nc < 1 || nb < 1) throw TopologyError("topology has no curves or no blocks");
  if ((int64_t)t_.points.size() != nc * p * 2 || (int64_t)t_.curve_interior.size() != nc ||
      (int64_t)t_.curve_ends.size() != nc * 2 || (int64_t)t_.vertex_xy.size() != nv * 2 ||
      (int64_t)t_.vertex_free.size() != nv || (int64_t)t_.block_corners.size() != nb * 4 ||
      (int64_t)t_.block_sides.size() != nb * 8)
    throw ContractError("kernel arrays have inconsistent sizes");
  if (!t_.end_tangent.empty() && (int64_t)t_.end_tangent.size() != nc * 4)
    throw ContractError("kernel arrays: end_tangent must be (nc, 2, 2)");
  if (!t_.corner_target.empty() && (int64_t)t_.corner_target.size() != nb * 4)
    throw ContractError("kernel arrays: corner_target must be (nb, 4)");
  for (double a : t_.corner_target)
    if (!(a > 0.0 && a < 6.283185307179586))
      throw ContractError("kernel arrays: corner_target entries must lie in (0, 2 pi)");
  for (int64_t c = 0; c < (int64_t)t_.end_tangent.size() / 4 && c < nc; ++c)
    for (int e = 0; e < 2; ++e) {
      double tx = t_.end_tangent[4 * c + 2 * e], ty = t_.end_tangent[4 * c + 2 * e + 1];
      if (std::isnan(tx) && std::isnan(ty)) continue;
      if (t_.curve_interior[c]) throw ContractError("kernel arrays: end_tangent given for interior curve " + S(c));
      double n = std::hypot(tx, ty);
      if (!(std::fabs(n - 1.0) < 1e-9))
        throw ContractError("kernel arrays: end_tangent of curve " + S(c) + " is not a unit vector");
    }
  for (int64_t c = 0; c < nc; ++c)
    for (int e = 0; e < 2; ++e) {
      int64_t v = t_.curve_ends[2 * c + e];
      if (v < 0 || v >= nv) throw TopologyError("curve " + S(c) + " ends at vertex " + S(v) + ", out of range");
      const double* q = &t_.points[(c * p + (e ? p - 1 : 0)) * 2];
      if (q[0] != t_.vertex_xy[2 * v] || q[1] != t_.vertex_xy[2 * v + 1])
        throw TopologyError("curve " + S(c) + (e ? " last" : " first") + " point differs from vertex " + S(v));
    }
  std::vector<int> uses(nc, 0);
  cblk_.assign(nc, {});
  for (int64_t b = 0; b < nb; ++b)
    for (int s = 0; s < 4; ++s) {
      int64_t c = side_curve(b, s), r = t_.block_sides[(b * 4 + s) * 2 + 1];
      if (c < 0 || c >= nc) throw TopologyError("block " + S(b) + " side " + S(s) + ": curve " + S(c) + " out of range");
      if (r != 0 && r != 1) throw TopologyError("block " + S(b) + " side " + S(s) + ": reversed flag must be 0 or 1");
      int64_t v0 = t_.block_corners[b * 4 + s], v1 = t_.block_corners[b * 4 + (s + 1) % 4];
      int64_t c0 = t_.curve_ends[2 * c + (r ? 1 : 0)], c1 = t_.curve_ends[2 * c + (r ? 0 : 1)];
      if (v0 != c0 || v1 != c1)
        throw TopologyError("block " + S(b) + " side " + S(s) + ": curve " + S(c) + " runs from vertex " + S(c0) +
                            " to " + S(c1) + ", but the side runs from corner vertex " + S(v0) + " to " + S(v1));
      ++uses[c];
      cblk_[c].push_back({b, s});
    }
  opp_.assign(nc, {});
  dep_.assign(nc, {});
  for (int64_t c = 0; c < nc; ++c) {
    if (!interior(c)) continue;
    if (uses[c] != 2)
      throw TopologyError("interior curve " + S(c) + " is a side of " + S(uses[c]) + " block(s); it needs exactly 2");
    interior_.push_back(c);
    for (int k = 0; k < 2; ++k) {
      auto [b, s] = cblk_[c][k];
      int s2 = (int(s) + 2) % 4;
      Opposite o;
      o.curve = side_curve(b, s2);
      o.flip = !(side_reversed(b, int(s)) ^ side_reversed(b, s2));
      o.block = b;
      o.side = int(s);
      if (o.curve == c) throw TopologyError("interior curve " + S(c) + " is opposite itself in block " + S(b));
      opp_[c][k] = o;
    }
  }
  auto add_unique = [](std::vector<int64_t>& v, int64_t x) {
    if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
  };
  for (int64_t i : interior_) {
    add_unique(dep_[i], i);
    for (auto& o : opp_[i]) add_unique(dep_[o.curve], i);
  }
  endc_.assign(2 * nc, {});
  for (int64_t b = 0; b < nb; ++b)
    for (int c = 0; c < 4; ++c) {
      Corner k;
      k.block = b;
      k.corner = c;
      k.c_out = side_curve(b, c);
      k.out_start = !side_reversed(b, c);
      k.c_in = side_curve(b, (c + 3) % 4);
      k.in_start = side_reversed(b, (c + 3) % 4);
      if (!interior(k.c_out) && !interior(k.c_in)) continue;
      if (!t_.corner_target.empty()) k.target = t_.corner_target[b * 4 + c];
      if (!t_.end_tangent.empty()) {
        const double* to = &t_.end_tangent[4 * k.c_out + 2 * (k.out_start ? 0 : 1)];
        const double* ti = &t_.end_tangent[4 * k.c_in + 2 * (k.in_start ? 0 : 1)];
        if (!interior(k.c_out) && !std::isnan(to[0])) {
          k.out_exact = true;
          k.out_t[0] = to[0];
          k.out_t[1] = to[1];
        }
        if (!interior(k.c_in) && !std::isnan(ti[0])) {
          k.in_exact = true;
          k.in_t[0] = ti[0];
          k.in_t[1] = ti[1];
        }
      }
      int64_t id = int64_t(corners_.size());
      corners_.push_back(k);
      add_unique(endc_[2 * k.c_out + (k.out_start ? 0 : 1)], id);
      add_unique(endc_[2 * k.c_in + (k.in_start ? 0 : 1)], id);
    }
  strip_ok_.assign(2 * nb, 1);
  for (int64_t b = 0; b < nb; ++b)
    for (int k = 0; k < 4; ++k)
      if (t_.block_corners[b * 4 + k] == t_.block_corners[b * 4 + (k + 1) % 4]) strip_ok_[2 * b + (k + 1) % 2] = 0;
  vce_.assign(nv, {});
  for (int64_t c = 0; c < nc; ++c)
    for (int e = 0; e < 2; ++e) vce_[t_.curve_ends[2 * c + e]].push_back(2 * c + e);
  for (int64_t v = 0; v < nv; ++v) {
    if (!t_.vertex_free[v]) continue;
    for (int64_t ce : vce_[v])
      if (!interior(ce / 2))
        throw TopologyError("vertex " + S(v) + " is free but lies on exterior curve " + S(ce / 2));
    if (!vce_[v].empty()) freev_.push_back(v);
  }
  build_slide();
}

void CostModel::build_slide() {
  const int64_t nv = t_.nv, nc = t_.nc;
  if (t_.vertex_slide.empty()) return;
  const int64_t nl = int64_t(t_.loop_off.size()) - 1;
  if (nl < 1 || (int64_t)t_.vertex_slide.size() != nv || (int64_t)t_.vertex_loop.size() != nv ||
      (int64_t)t_.vertex_s.size() != nv || (int64_t)t_.slide_back.size() != nv ||
      (int64_t)t_.slide_fwd.size() != nv || (int64_t)t_.curve_min_arc.size() != nc ||
      (int64_t)t_.loop_xy.size() != 2 * t_.loop_off[nl] || (int64_t)t_.loop_s.size() != t_.loop_off[nl] + nl)
    throw ContractError("kernel arrays: sliding-boundary arrays have inconsistent sizes");
  for (int64_t k = 0; k < nl; ++k) {
    if (t_.loop_off[k + 1] - t_.loop_off[k] < 3) throw ContractError("kernel arrays: loop " + S(k) + " has fewer than 3 points");
    for (int64_t j = t_.loop_off[k] + k; j < t_.loop_off[k + 1] + k; ++j)
      if (!(t_.loop_s[j + 1] > t_.loop_s[j])) throw ContractError("kernel arrays: loop_s of loop " + S(k) + " is not increasing");
  }
  slide_idx_.assign(nv, -1);
  for (int64_t v = 0; v < nv; ++v) {
    if (!t_.vertex_slide[v]) continue;
    SlideVertex sv;
    sv.v = v;
    sv.loop = t_.vertex_loop[v];
    if (sv.loop < 0 || sv.loop >= nl || t_.vertex_free[v])
      throw ContractError("kernel arrays: sliding vertex " + S(v) + " is not a fixed vertex on a loop");
    if (!(t_.slide_back[v] >= 0.0 && t_.slide_fwd[v] >= 0.0))
      throw ContractError("kernel arrays: slide limits of vertex " + S(v) + " must be >= 0");
    int nb = 0, na = 0;
    for (int64_t ce : vce_[v]) {
      int64_t c = ce / 2;
      if (interior(c)) continue;
      if (ce % 2 == 1) {
        sv.before = c;
        sv.u = t_.curve_ends[2 * c];
        ++nb;
      } else {
        sv.after = c;
        sv.w = t_.curve_ends[2 * c + 1];
        ++na;
      }
    }
    if (nb != 1 || na != 1 || sv.u == v || sv.w == v)
      throw ContractError("kernel arrays: sliding vertex " + S(v) +
                          " needs exactly one exterior curve arriving and one leaving, to other vertices");
    for (int64_t c : {sv.before, sv.after})
      if (!(t_.curve_min_arc[c] > 0.0)) throw ContractError("kernel arrays: curve_min_arc of curve " + S(c) + " must be > 0");
    slide_idx_[v] = int64_t(slidev_.size());
    slidev_.push_back(sv);
  }
  if (slidev_.empty()) slide_idx_.clear();
}

double CostModel::loop_wrap(int64_t lp, double s) const {
  const double L = loop_length(lp);
  double r = std::fmod(s, L);
  if (r < 0.0) r += L;
  if (r >= L) r = 0.0;
  return r;
}

void CostModel::loop_point(int64_t lp, double s, double* out) const {
  const int64_t n = t_.loop_off[lp + 1] - t_.loop_off[lp];
  const double* ss = t_.loop_s.data() + t_.loop_off[lp] + lp;
  const double* q = t_.loop_xy.data() + 2 * t_.loop_off[lp];
  s = loop_wrap(lp, s);
  int64_t k = int64_t(std::upper_bound(ss, ss + n + 1, s) - ss) - 1;
  k = std::clamp<int64_t>(k, 0, n - 1);
  const double t = (s - ss[k]) / (ss[k + 1] - ss[k]);
  const double* a = q + 2 * k;
  const double* b = q + 2 * ((k + 1) % n);
  out[0] = a[0] + (b[0] - a[0]) * t;
  out[1] = a[1] + (b[1] - a[1]) * t;
}

void CostModel::loop_tangent(int64_t lp, double s, int side, double* out) const {
  const int64_t n = t_.loop_off[lp + 1] - t_.loop_off[lp];
  const double* ss = t_.loop_s.data() + t_.loop_off[lp] + lp;
  const double* q = t_.loop_xy.data() + 2 * t_.loop_off[lp];
  s = loop_wrap(lp, s);
  int64_t k = int64_t((side > 0 ? std::upper_bound(ss, ss + n + 1, s) : std::lower_bound(ss, ss + n + 1, s)) - ss) - 1;
  k = ((k % n) + n) % n;
  const double* a = q + 2 * k;
  const double* b = q + 2 * ((k + 1) % n);
  const double dx = b[0] - a[0], dy = b[1] - a[1], h = std::hypot(dx, dy);
  out[0] = dx / h;
  out[1] = dy / h;
}

}  // namespace mbtopo

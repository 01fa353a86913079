// SPDX-License-Identifier: GPL-3.0-or-later
// TrialEngine: cached terms, incremental deltas, local validity, refresh.
#include <algorithm>
#include <cmath>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "mbtopo/errors.hpp"
#include "mbtopo/validity.hpp"
#include "trial_engine.hpp"

namespace mbtopo {

namespace {
constexpr double kPi = 3.14159265358979323846;

// out[j] = |a_j - b_j| for j = 0 .. n-1, where a_j = a[2j..2j+1] and b_j = b[step*j..] (step 2,
// or -2 to walk b backwards). Two points per SSE2 step (x86-64 baseline): the same operations
// as the scalar form (dx*dx + dy*dy, one correctly rounded sqrt), so the same bits.
void point_distances(const double* a, const double* b, int64_t step, int64_t n, double* out) {
  int64_t j = 0;
#if defined(__SSE2__)
  for (; j + 1 < n; j += 2) {
    __m128d d0 = _mm_sub_pd(_mm_loadu_pd(a + 2 * j), _mm_loadu_pd(b + step * j));
    __m128d d1 = _mm_sub_pd(_mm_loadu_pd(a + 2 * j + 2), _mm_loadu_pd(b + step * (j + 1)));
    d0 = _mm_mul_pd(d0, d0);
    d1 = _mm_mul_pd(d1, d1);
    _mm_storeu_pd(out + j, _mm_sqrt_pd(_mm_add_pd(_mm_unpacklo_pd(d0, d1), _mm_unpackhi_pd(d0, d1))));
  }
#endif
  for (; j < n; ++j) {
    const double dx = a[2 * j] - b[step * j], dy = a[2 * j + 1] - b[step * j + 1];
    out[j] = std::sqrt(dx * dx + dy * dy);
  }
}

// s: scratch of p values (arclengths)
void resample(const double* q, int64_t p, double* out, double* s) {
  s[0] = 0.0;
  for (int64_t j = 1; j < p; ++j)
    s[j] = s[j - 1] + std::sqrt((q[2 * j] - q[2 * j - 2]) * (q[2 * j] - q[2 * j - 2]) +
                                (q[2 * j + 1] - q[2 * j - 1]) * (q[2 * j + 1] - q[2 * j - 1]));
  const double L = s[p - 1];
  out[0] = q[0];
  out[1] = q[1];
  out[2 * p - 2] = q[2 * p - 2];
  out[2 * p - 1] = q[2 * p - 1];
  int64_t seg = 0;
  for (int64_t k = 1; k + 1 < p; ++k) {
    double target = L * double(k) / double(p - 1);
    while (seg + 2 < p && s[seg + 1] < target) ++seg;
    double span = s[seg + 1] - s[seg];
    double f = span > 0 ? (target - s[seg]) / span : 0.0;
    f = std::clamp(f, 0.0, 1.0);
    out[2 * k] = q[2 * seg] + f * (q[2 * seg + 2] - q[2 * seg]);
    out[2 * k + 1] = q[2 * seg + 1] + f * (q[2 * seg + 3] - q[2 * seg + 1]);
  }
}
}  // namespace

TrialEngine::TrialEngine(const CostModel& model, const CostWeights& weights, std::vector<double> pts)
    : m(model), w(weights), x(std::move(pts)), p_(model.p()) {
  const int64_t nc = m.nc(), nb = m.arrays().nb;
  normal.assign(nc * p_ * 2, 0.0);
  spacing.assign(nc, 0.0);
  len_.assign(nc, 0.0);
  shoe_.assign(nc, 0.0);
  bbox_.assign(nc * 4, 0.0);
  ccs_.assign(nc, 0.0);
  cce_.assign(nc, 0.0);
  cee_.assign(size_t(2 * nc), 0.0);
  csf_.assign(size_t(4 * nc), 0.0);
  ccv_.assign(m.corners().size(), 0.0);
  area_.assign(nb, 0.0);
  nch_ = (p_ - 2) / kChunk + 1;
  cbox_.assign(size_t(nc * nch_ * 4), 0.0);
  pt_stamp_.assign(nc * p_, 0);
  pt_slot_.assign(nc * p_, 0);
  interior_mask_.assign(nc, 0);
  for (int64_t c : m.interior_curves()) interior_mask_[c] = 1;
  c_stamp_.assign(nc, 0);
  dep_stamp_.assign(nc, 0);
  cand_stamp_.assign(nc, 0);
  k_stamp_.assign(m.corners().size(), 0);
  b_stamp_.assign(nb, 0);
  strip_stamp_.assign(size_t(2 * nb), 0);
  strip_slot_.assign(size_t(2 * nb), 0);
  strips_.reserve(size_t(2 * nb));
  c_slot_.assign(nc, 0);
  dirty_.assign(nc, 1);
  dist_.assign(nc * 2 * p_, 0.0);
  sq_.assign(nc * 2, 0.0);
  sqa_.assign(nc * 2 * p_, 0.0);
  const int64_t wmax = std::max<int64_t>(1, p_ / 2);
  cos2_.assign(wmax * (p_ + 1), 0.0);
  seg_.assign(size_t(nc * (p_ - 1)), 0.0);
  vwt_.assign(size_t(p_), 0.0);
  for (int64_t k = 0; k < p_; ++k) vwt_[size_t(k)] = 1.0 - double(k) / double(p_ - 1);
  new_seg_.assign(size_t(nc * (p_ - 1)), 0.0);
  hair_buf_.assign(size_t(2 * p_), 0.0);
  // trial scratch, sized for the largest move (every point of every curve, at a refresh)
  saved_idx_.assign(size_t(nc * p_), 0);
  saved_xy_.assign(size_t(2 * nc * p_), 0.0);
  dscratch_.assign(size_t(2 * nc * p_), 0.0);  // at most p per pair
  ascratch_.assign(size_t(2 * nc * p_), 0.0);
  moved_.reserve(size_t(nc));
  aff_c_.reserve(size_t(nc));
  aff_k_.reserve(m.corners().size());
  aff_b_.reserve(size_t(nb));
  cand_.reserve(size_t(nc));
  visit_.assign(size_t(nc), 0u);
  upd_.reserve(size_t(2 * nc));
  for (int64_t hw = 1; hw <= wmax; ++hw)
    for (int64_t d = 0; d <= hw; ++d) {
      double c = std::cos(kPi * double(d) / (2.0 * double(hw + 1)));
      cos2_[(hw - 1) * (p_ + 1) + d] = c * c;
    }
  m.scales(x.data(), abar, bbar);
  const TopologyArrays& t = m.arrays();
  sl.xy = t.vertex_xy;
  sl.etan = t.end_tangent;
  sl.s = t.vertex_s.empty() ? std::vector<double>(t.nv, 0.0) : t.vertex_s;
  sl.d.assign(t.nv, 0.0);
  reflex_bound_ = reflex_bounds(m, x.data(), etan());
}

void TrialEngine::pair_distances(int64_t i, int k, int64_t jlo, int64_t jhi, double* out) const {
  const Opposite& o = m.opposites()[i][k];
  const double* xi = x.data() + i * p_ * 2;
  const double* xo = x.data() + o.curve * p_ * 2;
  if (o.flip)
    point_distances(xi + 2 * jlo, xo + 2 * (p_ - 1 - jlo), -2, jhi - jlo + 1, out);
  else
    point_distances(xi + 2 * jlo, xo + 2 * jlo, 2, jhi - jlo + 1, out);
}

void TrialEngine::set_scale_factors(int64_t i) {
  const double ab = abar[i], bb = bbar[i];
  double* f = &csf_[4 * i];
  f[0] = bb / (ab + bb);
  f[1] = ab * ab;
  f[2] = ab / (ab + bb);
  f[3] = bb * bb;
}

// The terms of interior curve i; the expansion part of side k is recomputed only if new_e[k]
// (else e[k] is kept: it was computed from the same lengths and scale). C_s is
// (bb / (ab + bb)) * sq0 / (ab * ab) + (ab / (ab + bb)) * sq1 / (bb * bb), with the factors
// of the scales computed once per refresh (set_scale_factors): the same operations.
TrialEngine::NewTerm TrialEngine::term_from(int64_t i, double sq0, double sq1, double li, double la, double lb,
                                            const bool* new_e, const double* e) const {
  const double* f = &csf_[4 * i];
  NewTerm r;
  r.cs = f[0] * sq0 / f[1] + f[2] * sq1 / f[3];
  r.e[0] = new_e[0] ? expansion_term(li, la, abar[i], w.expansion) : e[0];
  r.e[1] = new_e[1] ? expansion_term(li, lb, bbar[i], w.expansion) : e[1];
  r.ce = r.e[0] + r.e[1];
  return r;
}

double TrialEngine::curve_length(int64_t c) {
  const double* q = x.data() + c * p_ * 2;
  // segment lengths first (independent square roots, vectorisable), kept in seg_, then the sum
  // in order
  double* seg = &seg_[size_t(c * (p_ - 1))];
  point_distances(q + 2, q, 2, p_ - 1, seg);
  double len = 0.0;
  for (int64_t j = 0; j + 1 < p_; ++j) len += seg[j];
  return len;
}

// Length of moved slot s after the move: the square roots of the segments next to the moved
// points only (into new_seg_), the others from seg_; summed in the order of curve_length(), so
// the same bits as a full recomputation.
double TrialEngine::moved_length(size_t s) {
  const Range& r = moved_[s];
  const int64_t a = std::max<int64_t>(r.lo - 1, 0), b = std::min<int64_t>(r.hi, p_ - 2);
  const double* q = x.data() + r.c * p_ * 2;
  const double* old = &seg_[size_t(r.c * (p_ - 1))];
  double* seg = &new_seg_[s * size_t(p_ - 1)];
  point_distances(q + 2 * a + 2, q + 2 * a, 2, b - a + 1, seg + a);
  double len = 0.0;
  for (int64_t j = 0; j < a; ++j) len += old[j];
  for (int64_t j = a; j <= b; ++j) len += seg[j];
  for (int64_t j = b + 1; j + 1 < p_; ++j) len += old[j];
  return len;
}

void TrialEngine::curve_shape(int64_t c, double& shoe, double* bb, double* cb) const {
  const double* q = x.data() + c * p_ * 2;
  shoe = 0.0;
  for (int64_t j = 0; j + 1 < p_; ++j) shoe += q[2 * j] * q[2 * j + 3] - q[2 * j + 1] * q[2 * j + 2];
  curve_chunk_boxes(q, cb);
  std::copy(cb, cb + 4, bb);
  for (int64_t ch = 1; ch < nch_; ++ch) {
    bb[0] = std::min(bb[0], cb[4 * ch]);
    bb[1] = std::min(bb[1], cb[4 * ch + 1]);
    bb[2] = std::max(bb[2], cb[4 * ch + 2]);
    bb[3] = std::max(bb[3], cb[4 * ch + 3]);
  }
}

void TrialEngine::full_eval() { re_eval(true, false); }

// Rebuild the cached terms of everything that changed since the last refresh (all: everything):
// the curves moved (dirty_), the pairs, curve terms, corners and blocks that read them. Each
// cached value is recomputed from the points exactly as a full evaluation would, and a clean
// value was computed from the same points, so the result is the same bits as rebuilding all
// (the totals are summed in the same order). With rescale, abar/bbar are first set from the
// distances (the means of CostModel::scales, from the same square roots in the same order).
void TrialEngine::re_eval(bool all, bool rescale) {
  const int64_t nc = m.nc();
  auto changed = [&](int64_t c) { return all || dirty_[c] != 0; };
  for (int64_t c = 0; c < nc; ++c) {
    if (!changed(c)) continue;
    len_[c] = curve_length(c);
    curve_shape(c, shoe_[c], &bbox_[4 * c], &cbox_[c * nch_ * 4]);
  }
  for (int64_t i : m.interior_curves()) {
    const auto& o = m.opposites()[i];
    bool any = false;
    for (int k = 0; k < 2; ++k) {
      if (!changed(i) && !changed(o[k].curve)) continue;
      any = true;
      double* d = &dist_[(i * 2 + k) * p_];
      pair_distances(i, k, 0, p_ - 1, d);
      double* a2 = &sqa_[(i * 2 + k) * p_];
      double sq = 0.0;
      for (int64_t j = 1; j + 1 < p_; ++j) {
        double A = d[j + 1] - 2.0 * d[j] + d[j - 1];
        a2[j] = A * A;
        sq += a2[j];
      }
      sq_[i * 2 + k] = sq;
      if (rescale) {
        double sm = 0.0;
        for (int64_t j = 0; j < p_; ++j) sm += d[j];
        (k == 0 ? abar : bbar)[i] = sm / double(p_);
      }
    }
    if (!any) continue;
    if (rescale && (!(abar[i] > 0.0) || !(bbar[i] > 0.0)))
      throw TopologyError("interior curve " + std::to_string(i) + " coincides with an opposite side (mean distance 0)");
    set_scale_factors(i);
    const bool all_e[2] = {true, true};
    NewTerm t = term_from(i, sq_[i * 2], sq_[i * 2 + 1], len_[i], len_[o[0].curve], len_[o[1].curve], all_e, nullptr);
    ccs_[i] = t.cs;
    cce_[i] = t.ce;
    cee_[2 * i] = t.e[0];
    cee_[2 * i + 1] = t.e[1];
  }
  cs = ce = cv = 0.0;
  for (int64_t i : m.interior_curves()) {
    cs += ccs_[i];
    ce += cce_[i];
  }
  for (size_t k = 0; k < m.corners().size(); ++k) {
    const Corner& kk = m.corners()[k];
    if (changed(kk.c_out) || changed(kk.c_in))
      ccv_[k] = m.corner_cost(m.corner_theta(x.data(), kk, etan()), kk.target, w.degrees, 0.0);
    cv += ccv_[k];
  }
  for (int64_t b = 0; b < m.arrays().nb; ++b) {
    bool any = all;
    for (int sd = 0; sd < 4 && !any; ++sd) any = changed(m.side_curve(b, sd));
    if (any) area_[b] = block_area(m, x.data(), b);
  }
}

bool TrialEngine::refresh(bool respace) {
  bool kept = false;
  const bool all = all_dirty_;
  if (all) full_eval();  // x was set from outside: make the caches consistent first
  if (respace) {
    // re-spacing the curves changed since the last refresh is one trial move: the local
    // validity test applies, and it is kept only as a whole
    begin();
    std::vector<double>& y = resample_buf_;
    y.resize(size_t(p_ * 3));
    for (int64_t c : m.interior_curves()) {
      if (!all && !dirty_[c]) continue;
      double* q = x.data() + c * p_ * 2;
      resample(q, p_, y.data(), y.data() + 2 * p_);
      // displace(c, j, ...) for every point that changes (c is not yet moved in this trial)
      int64_t lo = -1, hi = -1;
      for (int64_t j = 1; j + 1 < p_; ++j) {
        double dx = y[2 * j] - q[2 * j], dy = y[2 * j + 1] - q[2 * j + 1];
        if (dx == 0.0 && dy == 0.0) continue;
        save_fresh(c * p_ + j);
        q[2 * j] += dx;
        q[2 * j + 1] += dy;
        if (lo < 0) lo = j;
        hi = j;
      }
      if (lo >= 0) touch_curve(c, lo, hi);
    }
    if (!moved_.empty()) {
      // kept on validity alone (its cost does not decide); no delta()/accept() bookkeeping:
      // re_eval() below rebuilds the cached terms of every curve it moved (all dirty) either way
      kept = valid_local();
      if (!kept) reject();
    }
  }
  // abar/bbar, normals and spacing change only where a curve moved (dirty_)
  for (int64_t c : m.interior_curves()) {
    if (!all && !dirty_[c]) continue;
    const double* q = x.data() + c * p_ * 2;
    double* n = normal.data() + c * p_ * 2;
    for (int64_t j = 1; j + 1 < p_; ++j) {
      double tx = q[2 * j + 2] - q[2 * j - 2], ty = q[2 * j + 3] - q[2 * j - 1];
      double l = std::sqrt(tx * tx + ty * ty);
      n[2 * j] = l > 0 ? -ty / l : 0.0;
      n[2 * j + 1] = l > 0 ? tx / l : 0.0;
    }
  }
  re_eval(all, true);
  for (int64_t c = 0; c < m.nc(); ++c)
    if (all || dirty_[c]) spacing[c] = len_[c] / double(p_ - 1);
  std::fill(dirty_.begin(), dirty_.end(), 0);
  all_dirty_ = false;
  return kept;
}

void TrialEngine::next_stamp() {
  if (++stamp_ == 0) {
    for (auto* v : {&pt_stamp_, &c_stamp_, &dep_stamp_, &k_stamp_, &b_stamp_, &cand_stamp_, &strip_stamp_})
      std::fill(v->begin(), v->end(), 0u);
    stamp_ = 1;
    shape_stamp_ = 0;
  }
}

void TrialEngine::begin() {
  next_stamp();
  moved_.clear();
  n_saved_ = 0;
  saved_v_.clear();
  saved_vval_.clear();
  saved_t_.clear();
  saved_tval_.clear();
  aff_c_.clear();
  aff_k_.clear();
  aff_b_.clear();
}

void TrialEngine::touch_curve(int64_t c, int64_t lo, int64_t hi) {
  if (c_stamp_[c] != stamp_) {
    c_stamp_[c] = stamp_;
    c_slot_[c] = int64_t(moved_.size());
    moved_.push_back({c, lo, hi});
  } else {
    Range& r = moved_[c_slot_[c]];
    r.lo = std::min(r.lo, lo);
    r.hi = std::max(r.hi, hi);
  }
}

void TrialEngine::displace(int64_t c, int64_t j, double dx, double dy) {
  int64_t pt = c * p_ + j;
  save_point(pt);
  x[2 * pt] += dx;
  x[2 * pt + 1] += dy;
  touch_curve(c, j, j);
}

void TrialEngine::place(int64_t c, int64_t j, double px, double py) {
  const double* q = &x[2 * (c * p_ + j)];
  double dx = px - q[0], dy = py - q[1];
  if (dx == 0.0 && dy == 0.0) return;
  displace(c, j, dx, dy);
  x[2 * (c * p_ + j)] = px;  // exactly, not old + (new - old)
  x[2 * (c * p_ + j) + 1] = py;
}

void TrialEngine::resample_exterior(int64_t c) {
  const TopologyArrays& t = m.arrays();
  const int64_t a = t.curve_ends[2 * c], b = t.curve_ends[2 * c + 1];
  const int64_t lp = t.vertex_loop[a];
  const double s0 = sl.s[a];
  const double arc = m.loop_wrap(lp, sl.s[b] - s0);
  double q[2];
  place(c, 0, sl.xy[2 * a], sl.xy[2 * a + 1]);
  for (int64_t k = 1; k + 1 < p_; ++k) {
    m.loop_point(lp, s0 + arc * double(k) / double(p_ - 1), q);
    place(c, k, q[0], q[1]);
  }
  place(c, p_ - 1, sl.xy[2 * b], sl.xy[2 * b + 1]);
}

void TrialEngine::slide_limits(int64_t iv, double& lo, double& hi) const {
  const SlideVertex& sv = m.slide_vertices()[iv];
  const TopologyArrays& t = m.arrays();
  const double arc_b = m.loop_wrap(sv.loop, sl.s[sv.v] - sl.s[sv.u]);
  const double arc_a = m.loop_wrap(sv.loop, sl.s[sv.w] - sl.s[sv.v]);
  lo = std::max(t.curve_min_arc[sv.before] - arc_b, -t.slide_back[sv.v] - sl.d[sv.v]);
  hi = std::min(arc_a - t.curve_min_arc[sv.after], t.slide_fwd[sv.v] - sl.d[sv.v]);
}

bool TrialEngine::slide(int64_t iv, double ds) {
  const SlideVertex& sv = m.slide_vertices()[iv];
  double lo, hi;
  slide_limits(iv, lo, hi);
  ds = std::clamp(ds, std::min(lo, 0.0), std::max(hi, 0.0));
  if (ds == 0.0) return false;
  const int64_t v = sv.v;
  saved_v_.push_back(v);
  saved_vval_.insert(saved_vval_.end(), {sl.s[v], sl.d[v], sl.xy[2 * v], sl.xy[2 * v + 1]});
  const double ox = sl.xy[2 * v], oy = sl.xy[2 * v + 1];
  sl.s[v] = m.loop_wrap(sv.loop, sl.s[v] + ds);
  sl.d[v] += ds;
  double P[2];
  m.loop_point(sv.loop, sl.s[v], P);
  sl.xy[2 * v] = P[0];
  sl.xy[2 * v + 1] = P[1];
  const double dx = P[0] - ox, dy = P[1] - oy;
  for (int64_t ce : m.vertex_curve_ends(v)) {
    int64_t c = ce / 2;
    if (!m.interior(c)) continue;
    bool at_end = (ce % 2) == 1;
    place(c, at_end ? p_ - 1 : 0, P[0], P[1]);
    for (int64_t k = 1; k + 1 < p_; ++k) {
      double wt = 1.0 - double(k) / double(p_ - 1);
      displace(c, at_end ? p_ - 1 - k : k, wt * dx, wt * dy);
    }
  }
  resample_exterior(sv.before);
  resample_exterior(sv.after);
  if (!sl.etan.empty()) {
    for (auto [idx, side] : {std::pair<int64_t, int>{4 * sv.after, +1}, {4 * sv.before + 2, -1}}) {
      if (std::isnan(sl.etan[idx])) continue;
      saved_t_.push_back(idx);
      saved_tval_.insert(saved_tval_.end(), {sl.etan[idx], sl.etan[idx + 1]});
      double T[2];
      m.loop_tangent(sv.loop, sl.s[v], side, T);
      sl.etan[idx] = side > 0 ? T[0] : -T[0];
      sl.etan[idx + 1] = side > 0 ? T[1] : -T[1];
    }
  }
  return true;
}

void TrialEngine::displace_vertex(int64_t v, double dx, double dy) {
  for (int64_t ce : m.vertex_curve_ends(v)) {
    int64_t c = ce / 2;
    bool at_end = (ce % 2) == 1;
    // as displace() for each point k = 0 .. p-2 from the vertex, with the range set once
    const bool fresh = c_stamp_[c] != stamp_;  // no point of c saved yet in this trial
    touch_curve(c, at_end ? 1 : 0, at_end ? p_ - 1 : p_ - 2);
    if (fresh) {  // save_point() without its check, in the same order
      for (int64_t k = 0; k + 1 < p_; ++k) {
        const double wt = vwt_[size_t(k)];
        const int64_t pt = c * p_ + (at_end ? p_ - 1 - k : k);
        save_fresh(pt);
        x[2 * pt] += wt * dx;
        x[2 * pt + 1] += wt * dy;
      }
      continue;
    }
    for (int64_t k = 0; k + 1 < p_; ++k) {
      double wt = 1.0 - double(k) / double(p_ - 1);
      int64_t pt = c * p_ + (at_end ? p_ - 1 - k : k);
      save_point(pt);
      x[2 * pt] += wt * dx;
      x[2 * pt + 1] += wt * dy;
    }
  }
}

double TrialEngine::cur_len(int64_t c) const {
  return c_stamp_[c] == stamp_ ? new_len_[c_slot_[c]] : len_[c];
}

// u.sq = sq_ - (sum over [tlo, thi] of A_t^2 before) + (the same after) for one or two pairs.
void TrialEngine::diff_sums(PairUpdate* u0, PairUpdate* u1) const {
  PairUpdate* us[2] = {u0, u1};
  const double* oa[2];
  const double* dn[2];
  double* na[2];
  int64_t n[2] = {0, 0};
  double so[2] = {0.0, 0.0}, sn[2] = {0.0, 0.0};
  const int np = u1 ? 2 : 1;
  for (int h = 0; h < np; ++h) {
    oa[h] = &sqa_[(us[h]->i * 2 + us[h]->k) * p_ + us[h]->tlo];  // oa[h][v]: A_{tlo+v}^2 before
    dn[h] = &dscratch_[us[h]->base + 1];                         // dn[h][v]: distance tlo + v after
    na[h] = &ascratch_[us[h]->base];                             // na[h][v]: A_{tlo+v}^2 after
    n[h] = us[h]->thi - us[h]->tlo + 1;
  }
  auto step = [&](int h, int64_t v) {
    double A1 = dn[h][v + 1] - 2.0 * dn[h][v] + dn[h][v - 1];
    na[h][v] = A1 * A1;
    so[h] += oa[h][v];
    sn[h] += na[h][v];
  };
  const int64_t both = np == 2 ? std::min(n[0], n[1]) : 0;
  for (int64_t v = 0; v < both; ++v) {
    step(0, v);
    step(1, v);
  }
  for (int h = 0; h < np; ++h) {
    for (int64_t v = both; v < n[h]; ++v) step(h, v);
    us[h]->sq = sq_[us[h]->i * 2 + us[h]->k] - so[h] + sn[h];
  }
}

double TrialEngine::delta() {
  const size_t nm = moved_.size();
  new_len_.resize(nm);
  for (size_t s = 0; s < nm; ++s) new_len_[s] = moved_length(s);
  for (const Range& r : moved_)
    for (int64_t i : m.dependents(r.c))
      if (dep_stamp_[i] != stamp_) {
        dep_stamp_[i] = stamp_;
        aff_c_.push_back(i);
      }
  new_ct_.resize(aff_c_.size());
  upd_.clear();
  size_t dscr_n = 0;
  d_cs_ = d_ce_ = d_cv_ = 0.0;
  // 1. the pairs (i, opposite k) whose distances changed: new distances on [jlo, jhi] (the hull
  // of both moved ranges), stored with the old ones next to them, on [tlo - 1, thi + 1]
  for (size_t a = 0; a < aff_c_.size(); ++a) {
    int64_t i = aff_c_[a];
    const auto& o = m.opposites()[i];
    for (int k = 0; k < 2; ++k) {
      int64_t jlo = p_, jhi = -1;
      if (c_stamp_[i] == stamp_) {
        const Range& r = moved_[c_slot_[i]];
        jlo = std::min(jlo, r.lo);
        jhi = std::max(jhi, r.hi);
      }
      int64_t oc = o[k].curve;
      if (c_stamp_[oc] == stamp_) {
        const Range& r = moved_[c_slot_[oc]];
        int64_t lo = o[k].flip ? p_ - 1 - r.hi : r.lo, hi = o[k].flip ? p_ - 1 - r.lo : r.hi;
        jlo = std::min(jlo, lo);
        jhi = std::max(jhi, hi);
      }
      if (jhi < jlo) continue;
      const int64_t tlo = std::max<int64_t>(1, jlo - 1), thi = std::min<int64_t>(p_ - 2, jhi + 1);
      const size_t base = dscr_n;  // dscratch_[base + j - (tlo - 1)]: distance j after the move
      dscr_n += size_t(thi - tlo + 3);
      double* dn = &dscratch_[base];
      const double* od = &dist_[(i * 2 + k) * p_];
      for (int64_t j = tlo - 1; j < jlo; ++j) dn[j - tlo + 1] = od[j];
      pair_distances(i, k, jlo, jhi, dn + (jlo - tlo + 1));
      for (int64_t j = jhi + 1; j <= thi + 1; ++j) dn[j - tlo + 1] = od[j];
      PairUpdate& u = upd_.emplace_back();  // fields one by one (no struct copy through the stack)
      u.i = i;
      u.jlo = jlo;
      u.jhi = jhi;
      u.k = k;
      u.off = base + size_t(jlo - tlo + 1);
      u.sq = 0.0;
      u.tlo = tlo;
      u.thi = thi;
      u.base = base;
      u.a = a;
    }
  }
  // 2. sums of the squared second differences before and after, over [tlo, thi]: two pairs at
  // a time (independent chains of additions; each sum keeps its own order)
  size_t u = 0;
  for (; u + 1 < upd_.size(); u += 2) diff_sums(&upd_[u], &upd_[u + 1]);
  if (u < upd_.size()) diff_sums(&upd_[u], nullptr);
  // 3. the terms of the affected curves
  u = 0;
  for (size_t a = 0; a < aff_c_.size(); ++a) {
    int64_t i = aff_c_[a];
    const auto& o = m.opposites()[i];
    double sq[2] = {sq_[i * 2], sq_[i * 2 + 1]};
    for (; u < upd_.size() && upd_[u].a == a; ++u) sq[upd_[u].k] = upd_[u].sq;
    const bool mi = c_stamp_[i] == stamp_;
    const bool new_e[2] = {mi || c_stamp_[o[0].curve] == stamp_, mi || c_stamp_[o[1].curve] == stamp_};
    new_ct_[a] = term_from(i, sq[0], sq[1], cur_len(i), cur_len(o[0].curve), cur_len(o[1].curve), new_e, &cee_[2 * i]);
    d_cs_ += new_ct_[a].cs - ccs_[i];
    d_ce_ += new_ct_[a].ce - cce_[i];
  }
  for (const Range& r : moved_)
    for (int e = 0; e < 2; ++e) {
      if ((e == 0 && r.lo > 2) || (e == 1 && r.hi < p_ - 3)) continue;
      for (int64_t k : m.end_corners(r.c, e))
        if (k_stamp_[k] != stamp_) {
          k_stamp_[k] = stamp_;
          aff_k_.push_back(k);
        }
    }
  new_cv_.resize(aff_k_.size());
  for (size_t a = 0; a < aff_k_.size(); ++a) {
    int64_t k = aff_k_[a];
    new_cv_[a] = m.corner_cost(m.corner_theta(x.data(), m.corners()[k], etan()), m.corners()[k].target, w.degrees, 0.0);
    d_cv_ += new_cv_[a] - ccv_[k];
  }
  return w.kv * d_cv_ + w.ks * d_cs_ + w.ke * d_ce_;
}

bool TrialEngine::valid_local() {
  const double* X = x.data();
  moved_shapes();
  // no new hairpin and no new kink: along an interior curve, the joints next to the moved
  // points may not turn back (consecutive segments with a negative dot product) nor turn by
  // more than 45 deg (is_kink) more often than before the move; and no new u-turn: a curve
  // monotone along its chord before the move stays so (chord_monotone; a moved end changes
  // the chord, so the whole curve is tested, before and after)
  double* old = hair_buf_.data();  // the curve's points before the move
  for (const Range& r : moved_) {
    if (!interior_mask_[r.c]) continue;
    const int64_t base = r.c * p_;
    const int64_t jlo = std::max<int64_t>(1, r.lo - 1), jhi = std::min<int64_t>(p_ - 2, r.hi + 1);
    const double* q = X + 2 * base;
    auto restore = [&](int64_t j0, int64_t j1) {  // old[j0..j1]: the points before the move
      for (int64_t j = j0; j <= j1; ++j) {
        const int64_t pt = base + j;
        const bool saved = pt_stamp_[pt] == stamp_;
        old[2 * j] = saved ? saved_xy_[size_t(2 * pt_slot_[pt])] : q[2 * j];
        old[2 * j + 1] = saved ? saved_xy_[size_t(2 * pt_slot_[pt] + 1)] : q[2 * j + 1];
      }
    };
    restore(jlo - 1, jhi + 1);
    const Turns now = joint_turns(q, jlo, jhi), before = joint_turns(old, jlo, jhi);
    if (now.hairpins > before.hairpins || now.kinks > before.kinks) return false;
    if (!chord_monotone(q, p_)) {  // rare: only then is the rest of the old curve needed
      restore(0, jlo - 2);
      restore(jhi + 2, p_ - 1);
      if (chord_monotone(old, p_)) return false;
    }
  }
  // no block corner opened to its reflex bound: the corners whose angle the moved points (the
  // three next to a curve end, as the C_v tangent takes them) or a slid vertex's tangents change
  for (const Range& r : moved_)
    for (int e = 0; e < 2; ++e) {
      if ((e == 0 && r.lo > 2) || (e == 1 && r.hi < p_ - 3)) continue;
      for (int64_t k : m.end_corners(r.c, e))
        if (corner_at_bound(m, X, m.corners()[k], reflex_bound_[k], etan())) return false;
    }
  // sub-quads next to the moved points, and the signed areas of the blocks touched. The ranges
  // of one strip (block, pair of opposite sides) that overlap or touch are checked as one (the
  // same sub-quads once instead of twice when both sides moved, as at a refresh); a range apart
  // from the strip's first is checked on its own.
  strips_.clear();
  for (size_t s = 0; s < moved_.size(); ++s) {
    const Range& r = moved_[s];
    for (const auto& bs : m.curve_blocks(r.c)) {
      int64_t b = bs[0];
      int side = int(bs[1]);
      bool rev = m.side_reversed(b, side);
      int64_t ulo = rev ? p_ - 1 - r.hi : r.lo, uhi = rev ? p_ - 1 - r.lo : r.hi;
      int64_t tlo = side < 2 ? ulo - 1 : p_ - 2 - uhi, thi = side < 2 ? uhi : p_ - 1 - ulo;
      tlo = std::max<int64_t>(tlo, 0);
      thi = std::min<int64_t>(thi, p_ - 2);
      if (b_stamp_[b] != stamp_) {
        b_stamp_[b] = stamp_;
        aff_b_.push_back(b);
      }
      if (tlo > thi) continue;
      const int64_t key = 2 * b + side % 2;
      if (strip_stamp_[key] != stamp_) {
        strip_stamp_[key] = stamp_;
        strip_slot_[key] = int64_t(strips_.size());
        strips_.push_back({key, tlo, thi});
        continue;
      }
      Range& st = strips_[size_t(strip_slot_[key])];
      if (tlo <= st.hi + 1 && st.lo <= thi + 1) {
        st.lo = std::min(st.lo, tlo);
        st.hi = std::max(st.hi, thi);
      } else if (!(strip_min_area(m, X, b, side % 2, tlo, thi) > 0.0)) {
        return false;
      }
    }
  }
  for (const Range& st : strips_)
    if (!(strip_min_area(m, X, st.c / 2, int(st.c % 2), st.lo, st.hi) > 0.0)) return false;
  for (int64_t b : aff_b_) {
    double a = area_[b];
    for (int s = 0; s < 4; ++s) {
      int64_t c = m.side_curve(b, s);
      if (c_stamp_[c] != stamp_) continue;
      double d = new_shoe_[c_slot_[c]] - shoe_[c];
      a += 0.5 * (m.side_reversed(b, s) ? -d : d);
    }
    if (!(a > 0.0)) return false;
  }
  // crossings: moved segments against every segment bounding the blocks touched
  cand_.clear();
  for (int64_t b : aff_b_)
    for (int sd = 0; sd < 4; ++sd) {
      int64_t cc = m.side_curve(b, sd);
      if (cand_stamp_[cc] != stamp_) {
        cand_stamp_[cc] = stamp_;
        cand_.push_back(cc);
      }
    }
  build_grid();
  for (size_t s = 0; s < moved_.size(); ++s)
    if (!crossing_free(s)) return false;
  return true;
}

namespace {
inline bool boxes_apart(const double* a, const double* b) {
  return a[2] < b[0] || a[0] > b[2] || a[3] < b[1] || a[1] > b[3];
}
}  // namespace

void TrialEngine::curve_chunk_boxes(const double* q, double* out) const {
  for (int64_t ch = 0; ch < nch_; ++ch) {
    const int64_t j0 = ch * kChunk, j1 = std::min(p_ - 1, j0 + kChunk);
    double* cb = out + 4 * ch;
    cb[0] = cb[2] = q[2 * j0];
    cb[1] = cb[3] = q[2 * j0 + 1];
    for (int64_t j = j0 + 1; j <= j1; ++j) {
      cb[0] = std::min(cb[0], q[2 * j]);
      cb[1] = std::min(cb[1], q[2 * j + 1]);
      cb[2] = std::max(cb[2], q[2 * j]);
      cb[3] = std::max(cb[3], q[2 * j + 1]);
    }
  }
}

void TrialEngine::moved_shapes() {
  if (shape_stamp_ == stamp_) return;
  shape_stamp_ = stamp_;
  const size_t nm = moved_.size();
  new_shoe_.resize(nm);
  new_bbox_.resize(4 * nm);
  new_cbox_.resize(nm * size_t(nch_ * 4));
  for (size_t s = 0; s < nm; ++s)
    curve_shape(moved_[s].c, new_shoe_[s], &new_bbox_[4 * s], &new_cbox_[s * size_t(nch_ * 4)]);
}

// Moved segments of slot s against every segment of the candidate curves (each curve once),
// culled by curve, chunk and segment bounding boxes (culling only what cannot cross). A pair
// of two moved segments is tested once: in the pass of the earlier slot.
TrialEngine::Span TrialEngine::span(size_t s) const {
  const Range& r = moved_[s];
  Span sp;
  sp.slo = std::max<int64_t>(r.lo - 1, 0);
  sp.shi = std::min<int64_t>(r.hi, p_ - 2);
  sp.mlo = sp.slo / kChunk;
  sp.mhi = sp.shi / kChunk;
  sp.q = x.data() + r.c * p_ * 2;
  sp.mb = &new_cbox_[s * size_t(nch_ * 4)];
  return sp;
}

bool TrialEngine::crossing_free(size_t s) {
  const Span sp = span(s);
  const int64_t mlo = sp.mlo, mhi = sp.mhi;
  const double* mb = sp.mb;
  double bb[4] = {mb[4 * mlo], mb[4 * mlo + 1], mb[4 * mlo + 2], mb[4 * mlo + 3]};
  for (int64_t ch = mlo + 1; ch <= mhi; ++ch) {
    bb[0] = std::min(bb[0], mb[4 * ch]);
    bb[1] = std::min(bb[1], mb[4 * ch + 1]);
    bb[2] = std::max(bb[2], mb[4 * ch + 2]);
    bb[3] = std::max(bb[3], mb[4 * ch + 3]);
  }
  int self_mono = -1;  // a curve whose segments all advance along its chord cannot cross itself
  if (grid_n_ == 0) {
    for (int64_t cc : cand_)
      if (!candidate_free(s, sp, cc, bb, self_mono)) return false;
    return true;
  }
  // many curves moved (a refresh): only the candidates in the grid cells that bb covers
  if (++visit_id_ == 0) {
    std::fill(visit_.begin(), visit_.end(), 0u);
    visit_id_ = 1;
  }
  const int64_t i0 = grid_cell(bb[0], 0), i1 = grid_cell(bb[2], 0), k0 = grid_cell(bb[1], 1), k1 = grid_cell(bb[3], 1);
  for (int64_t i = i0; i <= i1; ++i)
    for (int64_t k = k0; k <= k1; ++k)
      for (int64_t u = grid_start_[i * grid_n_ + k]; u < grid_start_[i * grid_n_ + k + 1]; ++u) {
        const int64_t cc = grid_items_[size_t(u)];
        if (visit_[cc] == visit_id_) continue;
        visit_[cc] = visit_id_;
        if (!candidate_free(s, sp, cc, bb, self_mono)) return false;
      }
  return true;
}

// Moved segments of slot s (bounding box bb) against every segment of candidate curve cc.
bool TrialEngine::candidate_free(size_t s, const Span& sp, int64_t cc, const double* bb, int& self_mono) const {
  const Range& r = moved_[s];
  const int64_t slo = sp.slo, shi = sp.shi, mlo = sp.mlo, mhi = sp.mhi;
  const double *q = sp.q, *mb = sp.mb;
  const bool cc_moved = c_stamp_[cc] == stamp_;
  const int64_t cslot = cc_moved ? c_slot_[cc] : -1;
  if (boxes_apart(cc_moved ? &new_bbox_[4 * cslot] : &bbox_[4 * cc], bb)) return true;
  if (cc == r.c) {
    if (self_mono < 0) self_mono = chord_monotone(q, p_) ? 1 : 0;
    if (self_mono) return true;
  }
  // segments of cc moved in an earlier slot were tested against all of r.c in its pass
  int64_t xlo = 1, xhi = 0;
  if (cc_moved && cslot < int64_t(s)) {
    xlo = std::max<int64_t>(moved_[cslot].lo - 1, 0);
    xhi = std::min<int64_t>(moved_[cslot].hi, p_ - 2);
  }
  const double* ob = cc_moved ? &new_cbox_[size_t(cslot) * size_t(nch_ * 4)] : &cbox_[cc * nch_ * 4];
  const double* o = x.data() + cc * p_ * 2;
  for (int64_t och = 0; och < nch_; ++och) {
    if (boxes_apart(ob + 4 * och, bb)) continue;
    const int64_t k0 = och * kChunk, k1 = std::min(p_ - 2, k0 + kChunk - 1);
    for (int64_t mch = mlo; mch <= mhi; ++mch) {
      const double* kb = mb + 4 * mch;
      if (boxes_apart(ob + 4 * och, kb)) continue;
      const int64_t j0 = std::max(slo, mch * kChunk), j1 = std::min(shi, mch * kChunk + kChunk - 1);
      for (int64_t k = k0; k <= k1; ++k) {
        if (k >= xlo && k <= xhi) continue;
        const double *e0 = o + 2 * k, *e1 = e0 + 2;
        const double sb[4] = {std::min(e0[0], e1[0]), std::min(e0[1], e1[1]), std::max(e0[0], e1[0]),
                              std::max(e0[1], e1[1])};
        if (boxes_apart(sb, kb)) continue;
        for (int64_t j = j0; j <= j1; ++j) {
          if (cc == r.c && k == j) continue;
          if (segments_cross(q + 2 * j, q + 2 * j + 2, e0, e1)) return false;
        }
      }
    }
  }
  return true;
}

int64_t TrialEngine::grid_cell(double v, int a) const {
  const double r = (v - grid_lo_[a]) / grid_h_[a];
  return r <= 0.0 ? 0 : std::min<int64_t>(grid_n_ - 1, int64_t(r));
}

// A uniform grid of the candidates' bounding boxes, used when many curves moved at once.
void TrialEngine::build_grid() {
  grid_n_ = 0;
  if (moved_.size() < kGridMoved) return;
  auto box = [&](int64_t cc) { return c_stamp_[cc] == stamp_ ? &new_bbox_[4 * c_slot_[cc]] : &bbox_[4 * cc]; };
  double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  double hi[2] = {-lo[0], -lo[1]};
  for (int64_t cc : cand_)
    for (int a = 0; a < 2; ++a) {
      lo[a] = std::min(lo[a], box(cc)[a]);
      hi[a] = std::max(hi[a], box(cc)[2 + a]);
    }
  grid_n_ = std::max<int64_t>(1, int64_t(std::sqrt(double(cand_.size()))));
  for (int a = 0; a < 2; ++a) {
    grid_lo_[a] = lo[a];
    grid_h_[a] = hi[a] > lo[a] ? (hi[a] - lo[a]) / double(grid_n_) : 1.0;
  }
  grid_start_.assign(size_t(grid_n_ * grid_n_ + 1), 0);
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      for (size_t k = 1; k < grid_start_.size(); ++k) grid_start_[k] += grid_start_[k - 1];
      grid_items_.resize(size_t(grid_start_.back()));
      grid_fill_.assign(grid_start_.begin(), grid_start_.end() - 1);
    }
    for (int64_t cc : cand_) {
      const double* b = box(cc);
      for (int64_t i = grid_cell(b[0], 0); i <= grid_cell(b[2], 0); ++i)
        for (int64_t k = grid_cell(b[1], 1); k <= grid_cell(b[3], 1); ++k) {
          if (pass == 0)
            ++grid_start_[i * grid_n_ + k + 1];
          else
            grid_items_[size_t(grid_fill_[i * grid_n_ + k]++)] = cc;
        }
    }
  }
}

void TrialEngine::accept() {
  moved_shapes();
  for (const Range& r : moved_) dirty_[r.c] = 1;
  for (int64_t idx : saved_t_) dirty_[size_t(idx / 4)] = 1;  // exact tangents (sliding) of a curve
  for (size_t s = 0; s < moved_.size(); ++s) {
    int64_t c = moved_[s].c;
    double d = new_shoe_[s] - shoe_[c];
    for (const auto& bs : m.curve_blocks(c)) area_[bs[0]] += 0.5 * (m.side_reversed(bs[0], int(bs[1])) ? -d : d);
    len_[c] = new_len_[s];
    const int64_t a = std::max<int64_t>(moved_[s].lo - 1, 0), b = std::min<int64_t>(moved_[s].hi, p_ - 2);
    std::copy(&new_seg_[s * size_t(p_ - 1) + size_t(a)], &new_seg_[s * size_t(p_ - 1) + size_t(b + 1)],
              &seg_[size_t(c * (p_ - 1) + a)]);
    shoe_[c] = new_shoe_[s];
    std::copy(&new_bbox_[4 * s], &new_bbox_[4 * s] + 4, &bbox_[4 * c]);
    std::copy(&new_cbox_[s * size_t(nch_ * 4)], &new_cbox_[(s + 1) * size_t(nch_ * 4)], &cbox_[c * nch_ * 4]);
  }
  for (size_t a = 0; a < aff_c_.size(); ++a) {
    ccs_[aff_c_[a]] = new_ct_[a].cs;
    cce_[aff_c_[a]] = new_ct_[a].ce;
    cee_[2 * aff_c_[a]] = new_ct_[a].e[0];
    cee_[2 * aff_c_[a] + 1] = new_ct_[a].e[1];
  }
  for (size_t a = 0; a < aff_k_.size(); ++a) ccv_[aff_k_[a]] = new_cv_[a];
  for (const PairUpdate& u : upd_) {
    std::copy(&dscratch_[u.off], &dscratch_[u.off] + (u.jhi - u.jlo + 1), &dist_[(u.i * 2 + u.k) * p_ + u.jlo]);
    sq_[u.i * 2 + u.k] = u.sq;
    std::copy(&ascratch_[u.base], &ascratch_[u.base] + (u.thi - u.tlo + 1), &sqa_[(u.i * 2 + u.k) * p_ + u.tlo]);
  }
  cs += d_cs_;
  ce += d_ce_;
  cv += d_cv_;
}

void TrialEngine::reject() {
  for (int64_t s = 0; s < n_saved_; ++s) {
    x[2 * saved_idx_[s]] = saved_xy_[2 * s];
    x[2 * saved_idx_[s] + 1] = saved_xy_[2 * s + 1];
  }
  for (size_t k = saved_v_.size(); k-- > 0;) {  // newest first: the oldest saved value wins
    int64_t v = saved_v_[k];
    sl.s[v] = saved_vval_[4 * k];
    sl.d[v] = saved_vval_[4 * k + 1];
    sl.xy[2 * v] = saved_vval_[4 * k + 2];
    sl.xy[2 * v + 1] = saved_vval_[4 * k + 3];
  }
  for (size_t k = saved_t_.size(); k-- > 0;) {
    sl.etan[saved_t_[k]] = saved_tval_[2 * k];
    sl.etan[saved_t_[k] + 1] = saved_tval_[2 * k + 1];
  }
}

int64_t TrialEngine::n_targets() const {
  return int64_t(m.interior_curves().size()) * (p_ - 2) + int64_t(m.free_vertices().size()) +
         int64_t(m.slide_vertices().size());
}

TrialEngine::MoveType TrialEngine::pick_type(Rng& rng) const {
  double u = rng.uniform();
  if (!m.slide_vertices().empty()) {  // a fifth of the trials slide a boundary vertex
    if (u < 0.2 || (m.interior_curves().empty() && m.free_vertices().empty())) return kSlide;
    u = (u - 0.2) / 0.8;
  }
  if (m.free_vertices().empty()) return u < 1.0 / 3.0 ? kPoint : kSection;
  if (m.interior_curves().empty()) return kVertex;
  return u < 0.25 ? kPoint : (u < 0.75 ? kSection : kVertex);
}

void TrialEngine::random_move(Rng& rng, MoveType type, double scale) {
  const auto& ic = m.interior_curves();
  if (type == kSlide) {
    const auto& sv = m.slide_vertices();
    int64_t iv = rng.below(int64_t(sv.size()));
    double h = std::numeric_limits<double>::infinity();
    for (int64_t ce : m.vertex_curve_ends(sv[iv].v)) h = std::min(h, spacing[ce / 2]);
    slide(iv, scale * h * rng.symmetric());
    return;
  }
  if (type == kVertex) {
    const auto& fv = m.free_vertices();
    int64_t v = fv[rng.below(int64_t(fv.size()))];
    double h = std::numeric_limits<double>::infinity();
    for (int64_t ce : m.vertex_curve_ends(v)) h = std::min(h, spacing[ce / 2]);
    double dx = scale * h * rng.symmetric(), dy = scale * h * rng.symmetric();
    displace_vertex(v, dx, dy);
    return;
  }
  int64_t i = ic[rng.below(int64_t(ic.size()))];
  int64_t jc = 1 + rng.below(p_ - 2);
  double d = scale * spacing[i] * rng.symmetric();
  const double* n = normal.data() + i * p_ * 2;
  if (type == kPoint) {
    displace(i, jc, d * n[2 * jc], d * n[2 * jc + 1]);
    return;
  }
  int64_t hw = 1 + rng.below(std::max<int64_t>(1, p_ / 2));
  for (int64_t j = std::max<int64_t>(1, jc - hw); j <= std::min<int64_t>(p_ - 2, jc + hw); ++j) {
    double wt = cos2_[(hw - 1) * (p_ + 1) + (j > jc ? j - jc : jc - j)];
    displace(i, j, d * wt * n[2 * j], d * wt * n[2 * j + 1]);
  }
}

}  // namespace mbtopo

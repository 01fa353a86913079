// SPDX-License-Identifier: GPL-3.0-or-later
// Validity of a processed topology: no crossing curves, no folded block, positive sub-quads.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "mbtopo/cost.hpp"

namespace mbtopo {

struct Diagnostics {
  int64_t crossings = 0;          // pairs of curve segments that meet where they should not (segments_cross)
  int64_t hairpins = 0;           // consecutive segments of one curve with a negative dot product
  int64_t kinks = 0;              // joints of interior curves turning more than 45 deg (is_kink)
  int64_t uturns = 0;             // interior curves not monotone along their chord (chord_monotone)
  double min_block_area = 0.0;    // smallest signed block area (CCW positive)
  double min_subquad_area = 0.0;  // smallest signed area of the ruled sub-quads of any block
  int64_t min_block = -1;         // the block with the smallest area
  int64_t min_subquad_block = -1, min_subquad_side = -1;  // where the smallest sub-quad is
};

// Signed area of block b (shoelace over its four sides, CCW positive).
double block_area(const CostModel& m, const double* x, int64_t b);
// Point t (CCW order, 0..p-1) of side s of block b.
inline const double* side_point(const CostModel& m, const double* x, int64_t b, int s, int64_t t) {
  const int64_t p = m.p();
  return x + (m.side_curve(b, s) * p + (m.side_reversed(b, s) ? p - 1 - t : t)) * 2;
}
// Smallest signed area of the sub-quads (P_t, P_t+1, Q_p-2-t, Q_p-1-t) between side `pair` and
// side `pair`+2 of block b, for t in [tlo, thi] (clipped to 0..p-2); +inf for a strip that
// is not checked (CostModel::strip_checked).
double strip_min_area(const CostModel& m, const double* x, int64_t b, int pair, int64_t tlo, int64_t thi);
// Whether segments ab and cd meet: a proper crossing, or an end point of one lying on the other
// (a touch, orientation exactly 0). Segments that cross share a point, so their boxes overlap:
// the box test keeps the round-off of the orientations of nearly collinear, disjoint segments
// from reading as a crossing.
inline bool segments_meet(const double* a, const double* b, const double* c, const double* d) {
  auto orient = [](const double* u, const double* v, const double* w) {
    return (v[0] - u[0]) * (w[1] - u[1]) - (v[1] - u[1]) * (w[0] - u[0]);
  };
  auto within = [](const double* u, const double* v, const double* q) {
    return std::min(u[0], v[0]) <= q[0] && q[0] <= std::max(u[0], v[0]) && std::min(u[1], v[1]) <= q[1] &&
           q[1] <= std::max(u[1], v[1]);
  };
  auto boxes = [&]() {
    return std::min(a[0], b[0]) <= std::max(c[0], d[0]) && std::min(c[0], d[0]) <= std::max(a[0], b[0]) &&
           std::min(a[1], b[1]) <= std::max(c[1], d[1]) && std::min(c[1], d[1]) <= std::max(a[1], b[1]);
  };
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)) && boxes())
    return true;
  // a touch: a collinear end point inside the other segment's box is on it
  return (o1 == 0.0 && within(a, b, c)) || (o2 == 0.0 && within(a, b, d)) || (o3 == 0.0 && within(c, d, a)) ||
         (o4 == 0.0 && within(c, d, b));
}
// Whether two segments sharing the end point q, their other ends r1 and r2, overlap along a line
// (r1 and r2 on one ray from q).
inline bool overlap_from(const double* q, const double* r1, const double* r2) {
  const double u[2] = {r1[0] - q[0], r1[1] - q[1]}, v[2] = {r2[0] - q[0], r2[1] - q[1]};
  return u[0] * v[1] - u[1] * v[0] == 0.0 && u[0] * v[0] + u[1] * v[1] > 0.0;
}
// Whether segments ab and cd meet where they should not: segments_meet, or, for two segments
// sharing an end point, overlap_from. Sharing an end point is otherwise the legitimate joint of
// consecutive segments or of curves at a vertex. The contacts of the Python check
// (mbtopo.topology.validate.find_crossings, find_contacts below) but for a shared point, which
// that check allows only at those joints, so an optimiser can never return a topology it rejects.
inline bool segments_cross(const double* a, const double* b, const double* c, const double* d) {
  if (std::max(a[0], b[0]) < std::min(c[0], d[0]) || std::max(c[0], d[0]) < std::min(a[0], b[0]) ||
      std::max(a[1], b[1]) < std::min(c[1], d[1]) || std::max(c[1], d[1]) < std::min(a[1], b[1]))
    return false;
  auto same = [](const double* u, const double* v) { return u[0] == v[0] && u[1] == v[1]; };
  const double* shared = same(a, c) || same(a, d) ? a : (same(b, c) || same(b, d) ? b : nullptr);
  if (shared != nullptr) return overlap_from(shared, shared == a ? b : a, same(shared, c) ? d : c);
  return segments_meet(a, b, c, d);
}
// The pairs of segments of the nc curves of p points at x (curve-major, x of (nc, p, 2)) that
// meet where they should not, by the rules of mbtopo.topology.validate.find_crossings: a proper
// crossing (boxes overlapping), an end point of one on the other (orientation exactly 0), and,
// where two segments share the joint of consecutive segments of one curve (closed[c]: across
// its seam too) or the end point of two curves' end segments, an overlap along a line; any other
// shared point is a touch. Flattened (s1, s2) with s1 < s2, segment id c * (p - 1) + k; stops
// after `limit` pairs, in the order of the two-level grid search (deterministic).
std::vector<int64_t> find_contacts(const double* x, int64_t nc, int64_t p, const uint8_t* closed, int64_t limit);
// Whole-topology diagnostics (segment crossings via a two-level uniform grid).
Diagnostics diagnose(const CostModel& m, const double* x);
// True iff no crossing, every block area and every sub-quad area is positive.
bool is_valid(const CostModel& m, const double* x);
// The curves taking part in what makes is_valid false, sorted, each once: the four sides of a
// block whose area is not positive, the two sides of a strip with a sub-quad whose area is not
// positive, both curves of every crossing. Empty iff is_valid.
std::vector<int64_t> invalid_curves(const CostModel& m, const double* x);
// The angle (as C_v measures it: corner_theta, with the exact tangents etan if given) each
// corner of CostModel::corners() may not reach, from the corners at x (the start of a run):
// 180 deg for a corner whose target is below 180 deg, its angle at x if it is already reflex
// there (it may open no further), +inf for a corner whose target is 180 deg or more. A Coons
// patch folds next to a reflex corner and elliptic smoothing cannot open it (the corner node
// is fixed or shared), so the optimisers refuse any move that takes a corner to its bound.
std::vector<double> reflex_bounds(const CostModel& m, const double* x, const double* etan);
// Whether corner k's angle at x is at or beyond its bound (as reflex_bounds gives it): for
// the bound 180 deg from the sign of the tangents' cross product, without the arctangent.
bool corner_at_bound(const CostModel& m, const double* x, const Corner& k, double bound, const double* etan);
// The corners at x at or beyond their bound; with `corners`, their indices are appended.
int64_t reflex_violations(const CostModel& m, const double* x, const std::vector<double>& bound, const double* etan,
                          std::vector<int64_t>* corners = nullptr);
// A kink: a joint of a curve where the next segment turns by more than 45 deg from the last
// (segments a and b). Grid lines that follow a curve through kinks fold: annealing the
// Williams sections made their slot curves meander, joint after joint turning just under the
// hairpin limit (90 deg), and the grids of those blocks folded (docs/cost-function.md).
inline bool is_kink(double ax, double ay, double bx, double by) {
  const double d = ax * bx + ay * by;  // d < cos45 |a| |b|, without the square root
  return d < 0.0 || 2.0 * d * d < (ax * ax + ay * ay) * (bx * bx + by * by);
}
// Hairpins (consecutive segments with a negative dot product) and kinks (is_kink) at the
// joints jlo..jhi of the polyline q (joint j: points j - 1, j, j + 1); for whole curves
// (curve_turns, interior_turns) also u-turns: curves not monotone along their chord.
struct Turns {
  int64_t hairpins = 0, kinks = 0, uturns = 0;
};
// Whether every segment of the polyline q of n points advances along its chord (a positive dot
// product with last point - first point). A curve that is not has turned back on itself over
// several joints: annealing the Williams sections at the paper's trial counts bent the short
// slot curve from the main element's trailing edge to the flap into a U of nine joints, each
// just under the kink limit, 155 deg of net turning and five times the curve's length, and
// the grid of its block folded. Such a curve also cannot cross itself.
inline bool chord_monotone(const double* q, int64_t n) {
  const double dx = q[2 * n - 2] - q[0], dy = q[2 * n - 1] - q[1];
  for (int64_t j = 0; j + 1 < n; ++j)
    if (!((q[2 * j + 2] - q[2 * j]) * dx + (q[2 * j + 3] - q[2 * j + 1]) * dy > 0.0)) return false;
  return true;
}
inline Turns joint_turns(const double* q, int64_t jlo, int64_t jhi) {
  Turns n;
  for (int64_t j = jlo; j <= jhi; ++j) {
    const double ax = q[2 * j] - q[2 * j - 2], ay = q[2 * j + 1] - q[2 * j - 1];
    const double bx = q[2 * j + 2] - q[2 * j], by = q[2 * j + 3] - q[2 * j + 1];
    if (ax * bx + ay * by < 0.0) ++n.hairpins;
    if (is_kink(ax, ay, bx, by)) ++n.kinks;
  }
  return n;
}
// joint_turns over every joint of curve c, and whether it is a u-turn (not chord_monotone).
Turns curve_turns(const CostModel& m, const double* x, int64_t c);
// Hairpins, kinks and u-turns summed over the interior curves (exterior curves never move).
// Optimisers refuse any step that makes one of them larger than at the start.
Turns interior_turns(const CostModel& m, const double* x);

}  // namespace mbtopo

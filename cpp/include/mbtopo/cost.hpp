// SPDX-License-Identifier: GPL-3.0-or-later
// The topology-processing cost C_t = k_v C_v + k_s C_s + k_e C_e (paper eqs. 1-6, with the
// interpretations of docs/cost-function.md). No Python, no CGAL: flat arrays in, numbers out.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace mbtopo {

// The flat-array contract of Topology.kernel_arrays(), owned copies.
struct TopologyArrays {
  int64_t nc = 0, p = 0, nv = 0, nb = 0;
  std::vector<double> points;          // nc*p*2, curve i from its v0 to v1
  std::vector<uint8_t> curve_interior; // nc
  std::vector<int64_t> curve_ends;     // nc*2
  std::vector<double> vertex_xy;       // nv*2
  std::vector<uint8_t> vertex_free;    // nv
  std::vector<int64_t> block_corners;  // nb*4
  std::vector<int64_t> block_sides;    // nb*4*2: [curve, reversed]
  // Optional (empty: not given). end_tangent nc*2*2: the exact geometry unit tangent of an
  // exterior curve at its start (e=0) and end (e=1), pointing into the curve; NaN for interior
  // curves. C_v uses it for the fixed side of a corner instead of the polyline tangent.
  std::vector<double> end_tangent;
  // corner_target nb*4: the target angle (radians) of each block corner; pi/2 if empty.
  std::vector<double> corner_target;
  // Optional sliding boundary vertices (slide_boundary=True; empty: none slides). The loops of
  // the domain as closed polylines: loop k has points loop_xy[2*loop_off[k] .. 2*loop_off[k+1])
  // and cumulative arclengths loop_s[loop_off[k] + k .. loop_off[k+1] + k] (n_k + 1 values,
  // the last the perimeter). vertex_loop/vertex_s: loop and arclength of each vertex (-1/NaN
  // off the geometry). vertex_slide: 1 for a vertex that slides; slide_back/slide_fwd: how far
  // (arclength) it may go back/forward from its start s (the nearest features, with a margin).
  // curve_min_arc: the least arclength an exterior curve with a sliding end may shrink to.
  std::vector<double> loop_xy, loop_s;
  std::vector<int64_t> loop_off;
  std::vector<int64_t> vertex_loop;
  std::vector<double> vertex_s;
  std::vector<uint8_t> vertex_slide;
  std::vector<double> slide_back, slide_fwd, curve_min_arc;
};

// A sliding vertex: its loop, and the exterior curve arriving at it (`before`, from vertex `u`)
// and leaving it (`after`, to vertex `w`) along that loop.
struct SlideVertex {
  int64_t v = 0, loop = 0, before = 0, after = 0, u = 0, w = 0;
};

// Form of the block-expansion term of one side: the paper's (l - l_o)^2 / (l * sep), or
// log^2(l / l_o), whose optimum is a geometric progression of lengths (ALGORITHMS.md §13.4).
enum class Expansion { paper = 0, log = 1 };

struct CostWeights {
  double kv = 1e-3, ks = 1.0, ke = 1e-3;
  bool degrees = false;  // C_v on angles in degrees instead of radians
  Expansion expansion = Expansion::paper;
};

// One side's expansion term; with dl/dlo non-null, also its derivatives wrt l and l_o.
inline double expansion_term(double l, double lo, double sep, Expansion e, double* dl = nullptr,
                             double* dlo = nullptr) {
  if (e == Expansion::log) {
    double r = std::log(l / lo);
    if (dl) *dl = 2.0 * r / l;
    if (dlo) *dlo = -2.0 * r / lo;
    return r * r;
  }
  if (dl) *dl = (l * l - lo * lo) / (l * l * sep);
  if (dlo) *dlo = -2.0 * (l - lo) / (l * sep);
  return (l - lo) * (l - lo) / (l * sep);
}

// One block corner that carries a C_v term (at least one of its two curves is interior).
struct Corner {
  int64_t block = 0, corner = 0;
  int64_t c_out = 0;  // curve of side `corner` (leaves the corner, CCW)
  bool out_start = true;  // the corner is at the storage start of c_out
  int64_t c_in = 0;   // curve of side `corner - 1` (arrives at the corner)
  bool in_start = true;
  // Exact geometry tangents of exterior sides (TopologyArrays::end_tangent), if given.
  bool out_exact = false, in_exact = false;
  double out_t[2] = {0.0, 0.0}, in_t[2] = {0.0, 0.0};
  double target = 1.57079632679489661923;  // radians
};

// The opposite side of an interior curve in one of its two blocks.
struct Opposite {
  int64_t curve = 0;  // the opposite curve
  bool flip = false;  // point k of the curve pairs with point p-1-k of `curve` (else k)
  int64_t block = 0;
  int side = 0;       // the side of `block` the curve itself occupies
};

struct CurveTerm {
  double cs = 0.0, ce = 0.0;
};

// Derived tables (built once per job) and the cost evaluated on any point array of the same
// shape. Lagged scales abar/bbar are arguments: the caller decides when to refresh them.
class CostModel {
 public:
  explicit CostModel(TopologyArrays t);  // checks the contract; throws TopologyError/ContractError

  const TopologyArrays& arrays() const { return t_; }
  int64_t nc() const { return t_.nc; }
  int64_t p() const { return t_.p; }
  bool interior(int64_t c) const { return t_.curve_interior[c] != 0; }

  const std::vector<std::array<Opposite, 2>>& opposites() const { return opp_; }
  const std::vector<Corner>& corners() const { return corners_; }
  const std::vector<int64_t>& interior_curves() const { return interior_; }
  // Interior curves whose C_s/C_e read curve c (c itself if interior, and those opposite c).
  const std::vector<int64_t>& dependents(int64_t c) const { return dep_[c]; }
  // Active corners that read the first (end=0) or last (end=1) three points of curve c.
  const std::vector<int64_t>& end_corners(int64_t c, int end) const { return endc_[2 * c + end]; }
  // (block, side) pairs of curve c.
  const std::vector<std::array<int64_t, 2>>& curve_blocks(int64_t c) const { return cblk_[c]; }
  // Curves incident to vertex v, as curve*2 + end.
  const std::vector<int64_t>& vertex_curve_ends(int64_t v) const { return vce_[v]; }
  const std::vector<int64_t>& free_vertices() const { return freev_; }
  // False for the strip between the two sides next to a pinch (a closed side from a vertex to
  // itself, as in a C-block): those sides face each other across the closed side's loop, so
  // their ruled sub-quads do not describe the block.
  bool strip_checked(int64_t b, int pair) const { return strip_ok_[2 * b + pair] != 0; }

  // Storage index in curve c of CCW point t of side s of block b.
  int64_t side_curve(int64_t b, int s) const { return t_.block_sides[(b * 4 + s) * 2]; }
  bool side_reversed(int64_t b, int s) const { return t_.block_sides[(b * 4 + s) * 2 + 1] != 0; }

  // --- evaluation on a point array x (nc*p*2) ----------------------------------------------
  void scales(const double* x, std::vector<double>& abar, std::vector<double>& bbar) const;
  double length(const double* x, int64_t c) const;
  CurveTerm curve_term(const double* x, int64_t i, double abar, double bbar, double len_i,
                       double len_a, double len_b, Expansion e) const;
  double corner_theta(const double* x, const Corner& k) const { return corner_theta(x, k, nullptr); }
  // With etan non-null (nc*2*2, as TopologyArrays::end_tangent) the exact tangents of exterior
  // sides are read from it instead of the corner (their values after boundary vertices slid).
  double corner_theta(const double* x, const Corner& k, const double* etan) const;
  // The cross and dot products of corner_theta's two tangents (out, then in): theta is
  // atan2(cross, dot) taken into [0, 2 pi).
  void corner_turn(const double* x, const Corner& k, const double* etan, double& cross, double& dot) const;
  // |theta - target|^1.1 in the chosen unit; eps > 0 smooths the cusp: (d^2+eps^2)^0.55 - eps^1.1.
  double corner_cost(double theta, double target, bool degrees, double eps) const;

  struct Totals {
    double cv = 0, cs = 0, ce = 0, total = 0;
  };
  Totals evaluate(const double* x, const CostWeights& w, const std::vector<double>& abar,
                  const std::vector<double>& bbar, double eps, std::vector<double>* curve_cs,
                  std::vector<double>* curve_ce, std::vector<double>* corner_cost,
                  std::vector<double>* corner_theta, const double* etan = nullptr) const;
  // Smoothed total (eps > 0) and its gradient with respect to every entry of x.
  double gradient(const double* x, const CostWeights& w, const std::vector<double>& abar,
                  const std::vector<double>& bbar, double eps, double* g, const double* etan = nullptr) const;

  // --- sliding boundary vertices --------------------------------------------------------
  const std::vector<SlideVertex>& slide_vertices() const { return slidev_; }
  // Index into slide_vertices() of vertex v, or -1.
  int64_t slide_index(int64_t v) const { return slide_idx_.empty() ? -1 : slide_idx_[v]; }
  double loop_length(int64_t lp) const { return t_.loop_s[t_.loop_off[lp + 1] + lp]; }
  double loop_wrap(int64_t lp, double s) const;
  // Point at arclength s of loop lp (the polyline, linear on its segment; wraps).
  void loop_point(int64_t lp, double s, double* out) const;
  // Unit tangent of the loop segment after (side > 0) or before (side < 0) arclength s.
  void loop_tangent(int64_t lp, double s, int side, double* out) const;

 private:
  void build_slide();
  TopologyArrays t_;
  std::vector<std::array<Opposite, 2>> opp_;
  std::vector<Corner> corners_;
  std::vector<int64_t> interior_, freev_;
  std::vector<SlideVertex> slidev_;
  std::vector<int64_t> slide_idx_;
  std::vector<uint8_t> strip_ok_;
  std::vector<std::vector<int64_t>> dep_, endc_, vce_;
  std::vector<std::vector<std::array<int64_t, 2>>> cblk_;
};

}  // namespace mbtopo

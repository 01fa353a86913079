// SPDX-License-Identifier: GPL-3.0-or-later
// Incremental evaluation of trial moves: the current point array, cached per-curve and
// per-corner terms, frozen normals, and a local validity test. Private to the optimisers.
#pragma once
#include <cstdint>
#include <vector>

#include "mbtopo/cost.hpp"
#include "rng.hpp"

namespace mbtopo {

class TrialEngine {
 public:
  TrialEngine(const CostModel& m, const CostWeights& w, std::vector<double> x);

  const CostModel& m;
  CostWeights w;
  std::vector<double> x;                // current points, nc*p*2
  std::vector<double> abar, bbar;       // lagged scales
  std::vector<double> normal;           // frozen unit normals, nc*p*2
  std::vector<double> spacing;          // frozen l/(p-1) per curve
  double cv = 0, cs = 0, ce = 0;
  // Sliding boundary vertices: current arclength s and offset from the start s of every vertex
  // (used only for sliding ones), current vertex coordinates, and the current exact wall
  // tangents (a copy of TopologyArrays::end_tangent, empty if not given).
  struct SlideState {
    std::vector<double> s, d, xy, etan;
  };
  SlideState sl;
  const double* etan() const { return sl.etan.empty() ? nullptr : sl.etan.data(); }
  double total() const { return w.kv * cv + w.ks * cs + w.ke * ce; }

  // Re-space interior curves (kept only if the result is valid), refresh abar/bbar, normals
  // and spacing, and re-evaluate everything. Returns true if the re-spacing was kept.
  bool refresh(bool respace);
  // Call after changing x from outside (all caches and spacing are rebuilt at the next refresh).
  void mark_all_dirty() { all_dirty_ = true; }
  void full_eval();  // every cached term from the points (lagged scales as they are)

  // --- one trial move: begin, displace points, delta, then accept or reject ---------------
  void begin();
  void displace(int64_t c, int64_t j, double dx, double dy);
  void displace_vertex(int64_t v, double dx, double dy);  // carries curve points by (1 - s)
  void place(int64_t c, int64_t j, double px, double py);  // set one point exactly
  // Slide sliding vertex v (index into CostModel::slide_vertices()) by ds along its loop,
  // clamped to its limits; re-samples its two exterior curves, carries its interior curves and
  // updates the exact tangents. Returns false (nothing moved) if the clamped ds is 0.
  bool slide(int64_t iv, double ds);
  // Limits [lo, hi] of ds for sliding vertex iv in the current state.
  void slide_limits(int64_t iv, double& lo, double& hi) const;
  double delta();       // change of C_t (lagged scales); call once per trial
  bool valid_local();   // after delta(): no fold, no crossing near the moved points
  void accept();
  void reject();

  // random moves of the paper, along frozen normals (used by random search and annealing)
  enum MoveType { kPoint = 0, kSection = 1, kVertex = 2, kSlide = 3 };
  void random_move(Rng& rng, MoveType type, double scale);
  MoveType pick_type(Rng& rng) const;
  int64_t n_targets() const;

 private:
  struct Range {
    int64_t c, lo, hi;
  };
  int64_t p_;
  std::vector<double> len_, shoe_, bbox_, ccs_, cce_, ccv_, area_;
  // trial scratch
  uint32_t stamp_ = 1;
  std::vector<uint32_t> pt_stamp_, c_stamp_, dep_stamp_, k_stamp_, b_stamp_, cand_stamp_, strip_stamp_;
  std::vector<int64_t> strip_slot_;  // per strip (2 b + pair): index into strips_ in this trial
  std::vector<Range> strips_;        // strips to check in valid_local(): c = 2 b + pair, lo..hi
  std::vector<int64_t> c_slot_;
  std::vector<int64_t> pt_slot_;      // index into saved_idx_ of a point moved in this trial
  std::vector<uint8_t> interior_mask_;
  std::vector<Range> moved_;
  std::vector<uint8_t> dirty_;  // curves moved since the last refresh
  bool all_dirty_ = true;
  std::vector<double> resample_buf_;
  std::vector<int64_t> saved_idx_;  // points saved in this trial: the first n_saved_ entries
  int64_t n_saved_ = 0;
  void save_point(int64_t pt) {  // keep the value before the trial, once per point
    if (pt_stamp_[pt] != stamp_) save_fresh(pt);
  }
  void save_fresh(int64_t pt) {  // save_point() of a point not yet saved (its curve not yet moved)
    pt_stamp_[pt] = stamp_;
    pt_slot_[pt] = n_saved_;
    saved_idx_[size_t(n_saved_)] = pt;
    saved_xy_[size_t(2 * n_saved_)] = x[2 * pt];
    saved_xy_[size_t(2 * n_saved_ + 1)] = x[2 * pt + 1];
    ++n_saved_;
  }
  void touch_curve(int64_t c, int64_t lo, int64_t hi);  // mark points lo..hi of c as moved
  std::vector<int64_t> saved_v_, saved_t_;
  std::vector<double> saved_vval_, saved_tval_;
  void resample_exterior(int64_t c);
  std::vector<double> saved_xy_;
  // per moved slot: length (delta), shoelace sum, bounding box, chunk boxes (moved_shapes)
  std::vector<double> new_len_, new_shoe_, new_bbox_;
  std::vector<int64_t> aff_c_, aff_k_, aff_b_;
  struct NewTerm {
    double cs = 0.0, ce = 0.0, e[2] = {0.0, 0.0};  // e: the expansion parts of the two sides
  };
  std::vector<NewTerm> new_ct_;
  std::vector<double> cee_;  // nc*2: the expansion parts of cce_ (side 0, side 1)
  std::vector<double> csf_;  // nc*4: bb/(ab+bb), ab^2, ab/(ab+bb), bb^2 of the current scales
  // cached distances a_j (k = 0) and b_j (k = 1) of each interior curve, and sum of A_j^2
  std::vector<double> dist_, sq_;
  std::vector<double> sqa_;       // A_j^2 of each pair (nc*2*p, j = 1 .. p-2), the terms of sq_
  mutable std::vector<double> ascratch_;  // A_j^2 after the move, per PairUpdate at [base ..]: tlo .. thi
  struct PairUpdate {
    int64_t i, jlo, jhi;
    int k;
    size_t off;  // dscratch_[off ..]: new distances jlo..jhi
    double sq;   // sum of A_j^2 after the move
    int64_t tlo, thi;  // the second differences that changed
    size_t base;       // dscratch_[base ..]: distances tlo-1 .. thi+1 after the move
    size_t a;          // index into aff_c_
  };
  void diff_sums(PairUpdate* u0, PairUpdate* u1) const;
  std::vector<PairUpdate> upd_;
  std::vector<double> dscratch_;  // distances of the pairs in upd_ after the move (2 nc p: p a pair at most)
  std::vector<double> vwt_;      // p: 1 - k/(p-1), the share of a vertex move at point k from it
  std::vector<double> seg_;      // nc*(p-1): current segment lengths of every curve
  std::vector<double> new_seg_;  // per moved slot, p-1: segment lengths after the move (moved_length)
  std::vector<double> reflex_bound_;  // per corner: the angle no move may take it to (reflex_bounds)
  std::vector<double> hair_buf_;         // 2p: one curve's points before the move (valid_local)
  std::vector<double> cos2_;  // cos^2 section weights, [(w - 1) * (p + 1) + |j - j_c|]
  void pair_distances(int64_t i, int k, int64_t jlo, int64_t jhi, double* out) const;
  void set_scale_factors(int64_t i);  // csf_ of curve i from abar, bbar
  NewTerm term_from(int64_t i, double sq0, double sq1, double li, double la, double lb, const bool* new_e,
                    const double* e) const;
  std::vector<double> new_cv_, new_area_;
  // Crossing test: bounding boxes of fixed chunks of kChunk segments of every curve (current
  // state), and of the moved curves after the move (per moved slot).
  static constexpr int64_t kChunk = 6;
  int64_t nch_ = 1;  // chunks per curve
  std::vector<double> cbox_, new_cbox_;
  uint32_t shape_stamp_ = 0;  // stamp_ of the trial new_shoe_, new_bbox_, new_cbox_ are for
  std::vector<int64_t> cand_;
  void curve_chunk_boxes(const double* q, double* out) const;
  // new_shoe_, new_bbox_, new_cbox_ of the moved curves (only needed once a move is wanted)
  void moved_shapes();
  bool crossing_free(size_t s);  // moved slot s against the curves bounding the touched blocks
  struct Span {  // the moved segments slo..shi of a slot, their chunks mlo..mhi and boxes mb
    int64_t slo, shi, mlo, mhi;
    const double *q, *mb;
  };
  Span span(size_t s) const;
  bool candidate_free(size_t s, const Span& sp, int64_t cc, const double* bb, int& self_mono) const;
  // moves of at least kGridMoved curves (refreshes) find their candidates in a uniform grid
  static constexpr size_t kGridMoved = 8;
  int64_t grid_n_ = 0;  // cells per axis, 0: no grid for this trial
  double grid_lo_[2] = {0.0, 0.0}, grid_h_[2] = {1.0, 1.0};
  std::vector<int64_t> grid_start_, grid_fill_, grid_items_;
  std::vector<uint32_t> visit_;
  uint32_t visit_id_ = 0;
  void build_grid();
  int64_t grid_cell(double v, int a) const;
  double d_cv_ = 0, d_cs_ = 0, d_ce_ = 0;
  void next_stamp();
  void re_eval(bool all, bool rescale);
  double curve_length(int64_t c);  // from the points; also sets seg_ of c
  double moved_length(size_t s);   // moved slot s, after the move
  void curve_shape(int64_t c, double& shoe, double* bb, double* cb) const;  // shoelace, boxes
  double cur_len(int64_t c) const;
};

}  // namespace mbtopo

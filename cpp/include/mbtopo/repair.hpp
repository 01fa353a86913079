// SPDX-License-Identifier: GPL-3.0-or-later
// Local repair of the worst node orthogonality after elliptic smoothing (mbtopo.grid.repair,
// docs/grid.md "Repairing the worst orthogonality"). One node at a time, a compass search
// lowers the largest |angle(r_xi, r_eta) - 90| among the nodes whose difference stencils use
// the node, never lowering a cell's least corner cross product or sine below the lesser of its
// value before the move and a floor.
//
// Flat-array contract (checked by the bindings):
//   xy       (n_nodes, 2) float64, row-major, moved in place
//   onode    (n_occ) int64: the node of each stencil row (a node has one row per block)
//   four     (n_occ, 4) int64: the nodes at (i+1, j), (i-1, j), (i, j+1), (i, j-1), clipped at
//            the block edges (one-sided differences)
//   cells    (n_cells, 4) int64, counter-clockwise
//   movable  (n_nodes) uint8
//   pivot    (n_nodes) int64: a node a movable node keeps its distance from (it turns about
//            it), or -1
#pragma once
#include <cstdint>

namespace mbtopo {

struct RepairOptions {
  double limit_free = 90.0;  // a movable node at or above this deviation (degrees) offends
  double limit_all = 90.0;   // any node above this offends
  double floor_jacobian = 0.0;
  double floor_sine = 0.0;
  int rounds = 20;
  int iterations = 40;      // compass steps per node search
  double min_step = 1e-6;   // a search stops once its step is below this times its first
};

struct RepairResult {
  int64_t moves = 0;   // node searches that moved their node
  int rounds = 0;      // rounds run
  bool cleared = false;  // no node offends at the end
};

RepairResult repair_orthogonality(double* xy, int64_t n_nodes, const int64_t* onode,
                                  const int64_t* four, int64_t n_occ, const int64_t* cells,
                                  int64_t n_cells, const uint8_t* movable, const int64_t* pivot,
                                  const RepairOptions& opt);

}  // namespace mbtopo

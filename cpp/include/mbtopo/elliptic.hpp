// SPDX-License-Identifier: GPL-3.0-or-later
// Elliptic (Winslow / Thompson-Thames-Mastin) smoothing of a whole multiblock grid, seen as ONE
// unstructured quad mesh with global node ids (ALGORITHMS.md 6.3, implementation 1).
//
// Flat-array contract (checked by the Python layer, re-checked cheaply here):
//   xy      (n_nodes, 2) float64, row-major
//   cells   (n_cells, 4) int64, node ids counter-clockwise
//   fixed   (n_nodes) uint8, 1 = Dirichlet node (geometry, irregular vertex)
//   stencil (n_free, 8) int64, neighbours of each free node in logical order
//           E, NE, N, NW, W, SW, S, SE  (xi to the east, eta to the north)
#pragma once
#include <cstdint>
#include <vector>

namespace mbtopo {

// Logical 3x3 stencils of the free nodes. A node is free when it is not fixed and is regular:
// exactly four incident cells that close into one cycle around it. Non-fixed nodes that are
// not regular are reported in `irregular` and treated as fixed.
struct Stencil {
  std::vector<int64_t> free_nodes;  // global id of each free node
  std::vector<int64_t> nbr;         // 8 per free node, see the contract above
  std::vector<int64_t> irregular;   // non-fixed nodes left fixed because they are irregular
};

Stencil build_stencil(const int64_t* cells, int64_t n_cells, int64_t n_nodes,
                      const uint8_t* fixed);

// Thomas-Middlecoff-type control functions taken from the algebraic grid at every free node:
// phi = -(r_xi . r_xixi)/|r_xi|^2,  psi = -(r_eta . r_etaeta)/|r_eta|^2, clipped to
// [-clip, clip] (|phi| < 2 keeps the point update a positive combination of neighbours).
// With J^2 P = alpha phi and J^2 Q = gamma psi the equations become
//   alpha (r_xixi + phi r_xi) - 2 beta r_xieta + gamma (r_etaeta + psi r_eta) = 0,
// of which a grid that is a product of 1-D stretchings is an exact discrete solution.
void control_functions(const double* xy, const Stencil& st, double clip, double* phi,
                       double* psi);

struct SmoothOptions {
  int max_sweeps = 200;
  double omega = 1.0;   // SOR factor of the point update
  double tol = 1e-6;    // stop when max |dx| / h of a sweep is below this
  bool guard = true;    // reject node moves that lower the corner-Jacobian minima (see .cpp)
};

struct SmoothResult {
  int sweeps = 0;
  double last_change = 0.0;  // max |dx|/h of the last sweep
  int64_t rejected = 0;      // node updates rejected by the guard (after halving twice)
  int64_t halved = 0;        // node updates accepted only with a halved step
  bool converged = false;
  double floor_jacobian = 0.0;  // initial min corner Jacobian over cells touching free nodes
  double floor_scaled = 0.0;    // initial min scaled Jacobian (sine of the corner angle)
};

// Gauss-Seidel/SOR sweeps over the free nodes, in place on xy. phi/psi may be null (Winslow).
// anchor (may be null): per free node, a node id or -1. An anchored node keeps its starting
// distance from its anchor (it may only turn about it): with the wall node below a first-layer
// node as anchor, the first-cell height is kept exactly while the line may turn orthogonal.
SmoothResult smooth(double* xy, int64_t n_nodes, const Stencil& st, const double* phi,
                    const double* psi, const int64_t* anchor, const SmoothOptions& opt);

// Same equations, one Jacobi sweep (all updates from the old positions), no guard: the
// reference the benchmark compares a numpy sweep against. Returns max |dx|/h.
double jacobi_sweep(const double* xy_in, double* xy_out, int64_t n_nodes, const Stencil& st,
                    const double* phi, const double* psi, double omega);

// The guarded move of the irregular vertices between rounds of smooth() (the loop of
// mbtopo.grid.smooth._IrregularRing, whose numpy version is the reference): each vertex
// nodes[r] in turn moves toward the mean of the centroids of its cells ring_cells[ring_ptr[r] ..
// ring_ptr[r + 1]) by 1, 1/2 or 1/4 of the way, the first that raises the least corner sine of
// those cells and keeps every corner cross product of them at or above floor (> 0) or, with
// floor <= 0 (a tangled grid), inverts none and deepens no fold. In place on xy; returns the
// number of vertices moved.
int64_t relax_irregular(double* xy, int64_t n_nodes, const int64_t* cells, int64_t n_cells,
                        const int64_t* nodes, int64_t n_vertices, const int64_t* ring_ptr,
                        const int64_t* ring_cells, double floor);

}  // namespace mbtopo

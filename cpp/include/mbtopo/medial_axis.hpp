// SPDX-License-Identifier: GPL-3.0-or-later
// Medial axis of a multiply connected polygonal domain, from CGAL's segment Delaunay graph.
// Only cpp/src/medial_axis.cpp includes CGAL; this header does not.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mbtopo {

// "5.5.1" etc., from CGAL_VERSION_STR.
std::string cgal_version();

struct SdgSummary {
  bool valid = false;               // CGAL's own is_valid() on the built graph
  std::size_t n_sites = 0;          // point + segment sites
  std::size_t n_voronoi_vertices = 0;  // finite faces of the Delaunay graph
  std::size_t n_finite_edges = 0;      // finite Delaunay edges (= bounded or unbounded Voronoi edges)
};

// Build the segment Delaunay graph of closed polygon loops and summarise it.
// xy: n_points * 2 doubles; loop_offsets: n_loops + 1 ascending indices into the points, each
// loop closed implicitly (last point joins the first). Throws MedialAxisError on CGAL failure.
SdgSummary sdg_summary(const double* xy, std::size_t n_points, const std::int64_t* loop_offsets,
                       std::size_t n_loops);

// Boundary sites are numbered 0 .. 2n-1 for n input points: site k < n is the point site of
// vertex k, site n + k the (open) segment site from vertex k to the next vertex of its loop.
//
// The raw medial axis: Voronoi vertices and the Voronoi edges kept by the rules of
// docs/medial-axis.md (ALGORITHMS.md section 3.3), not yet merged or contracted.
// All arrays are flat, row-major.
struct RawMedialAxis {
  // Voronoi vertices used by a kept edge or normal (V of them).
  std::vector<double> vertex_xy;         // V * 2
  std::vector<double> vertex_radius;     // V
  std::vector<double> vertex_touch_xy;   // V * 3 * 2: closest point on each of the 3 sites
  std::vector<std::int64_t> vertex_site; // V * 3: boundary site of each touching point
  // Kept medial pieces (E of them), each a Voronoi edge between two vertices.
  std::vector<std::int64_t> edge_vertices;  // E * 2: source, target vertex
  std::vector<std::int64_t> edge_sites;     // E * 2: the two boundary sites it separates
  std::vector<std::int8_t> edge_kind;       // E: 0 line, 1 parabola
  std::vector<std::int64_t> edge_offsets;   // E + 1 into the samples
  std::vector<double> sample_xy;            // S * 2, first/last sample = the edge's vertices
  std::vector<double> sample_radius;        // S
  // Normals at reflex vertices (segment / own endpoint bisectors inside the domain).
  std::vector<std::int64_t> normal_vertices;  // N * 2: Voronoi vertex ids (source, target)
  std::vector<std::int64_t> normal_point;     // N: the reflex vertex (point index)
  std::vector<std::int64_t> normal_segment;   // N: the segment (segment index k = site - n)
  bool valid = false;                         // CGAL's is_valid()
};

// Build the SDG of the loops (domain on the left of every loop: outer CCW, holes CW) and
// extract the medial axis. samples_per_edge >= 2 samples on every kept piece (line or
// parabola, evaluated in closed form); if sample_tol > 0, parabolic arcs get more samples, so
// that every chord between samples stays within sample_tol of the arc. Throws ContractError on a broken array contract,
// MedialAxisError when CGAL fails.
RawMedialAxis medial_axis_raw(const double* xy, std::size_t n_points,
                              const std::int64_t* loop_offsets, std::size_t n_loops,
                              std::size_t samples_per_edge, double sample_tol = 0.0);

}  // namespace mbtopo

// SPDX-License-Identifier: GPL-3.0-or-later
// Medial axis of a multiply connected polygonal domain, from CGAL's segment Delaunay graph.
// Only cpp/src/medial_axis.cpp includes CGAL; this header does not.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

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

}  // namespace mbtopo

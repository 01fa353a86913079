// SPDX-License-Identifier: GPL-3.0-or-later
// The only translation unit of mbtopo that includes CGAL (GPL-3.0-or-later).
#include "mbtopo/medial_axis.hpp"

#include <CGAL/Segment_Delaunay_graph_2.h>
#include <CGAL/Segment_Delaunay_graph_filtered_traits_2.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/assertions_behaviour.h>
#include <CGAL/exceptions.h>
#include <CGAL/version.h>

#include <utility>
#include <vector>

#include "mbtopo/errors.hpp"

namespace mbtopo {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Gt = CGAL::Segment_Delaunay_graph_filtered_traits_without_intersections_2<K, CGAL::Field_with_sqrt_tag>;
using SDG = CGAL::Segment_Delaunay_graph_2<Gt>;

// CGAL's default is to abort the process on a failed assertion; make it throw instead, once.
struct ThrowOnCgalFailure {
  ThrowOnCgalFailure() {
    CGAL::set_error_behaviour(CGAL::THROW_EXCEPTION);
    CGAL::set_warning_behaviour(CGAL::CONTINUE);
  }
};
const ThrowOnCgalFailure throw_on_cgal_failure;

void check_loops(std::size_t n_points, const std::int64_t* off, std::size_t n_loops) {
  if (n_loops == 0) throw ContractError("sdg: no loops given");
  if (off[0] != 0 || static_cast<std::size_t>(off[n_loops]) != n_points)
    throw ContractError("sdg: loop offsets must start at 0 and end at the point count");
  for (std::size_t l = 0; l < n_loops; ++l)
    if (off[l + 1] - off[l] < 3) throw ContractError("sdg: every loop needs at least 3 points");
}

}  // namespace

std::string cgal_version() { return CGAL_VERSION_STR; }

SdgSummary sdg_summary(const double* xy, std::size_t n_points, const std::int64_t* off,
                       std::size_t n_loops) {
  check_loops(n_points, off, n_loops);
  std::vector<Gt::Point_2> pts;
  pts.reserve(n_points);
  for (std::size_t k = 0; k < n_points; ++k) pts.emplace_back(xy[2 * k], xy[2 * k + 1]);
  std::vector<std::pair<std::size_t, std::size_t>> segs;
  segs.reserve(n_points);
  for (std::size_t l = 0; l < n_loops; ++l) {
    const auto a = static_cast<std::size_t>(off[l]), b = static_cast<std::size_t>(off[l + 1]);
    for (std::size_t k = a; k < b; ++k) segs.emplace_back(k, k + 1 < b ? k + 1 : a);
  }
  SdgSummary out;
  try {
    SDG sdg;
    sdg.insert_segments(pts.begin(), pts.end(), segs.begin(), segs.end());
    out.valid = sdg.is_valid();
    out.n_sites = sdg.number_of_input_sites();
    out.n_voronoi_vertices = sdg.number_of_faces();
    for (auto e = sdg.finite_edges_begin(); e != sdg.finite_edges_end(); ++e) ++out.n_finite_edges;
  } catch (const CGAL::Failure_exception& e) {
    throw MedialAxisError(std::string("CGAL failed while building the segment Delaunay graph: ") +
                          e.what());
  }
  return out;
}

}  // namespace mbtopo

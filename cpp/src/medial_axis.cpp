// SPDX-License-Identifier: GPL-3.0-or-later
// The only translation unit of mbtopo that includes CGAL (GPL-3.0-or-later).
//
// Medial axis extraction from the segment Delaunay graph (SDG) of closed polygon loops,
// oriented with the domain on the left. The rules that select the medial Voronoi edges are
// explained in docs/medial-axis.md; they are numbered R1-R4 below.
#include "mbtopo/medial_axis.hpp"

#include <CGAL/Gmpzf.h>
#include <CGAL/Segment_Delaunay_graph_2.h>
#include <CGAL/Segment_Delaunay_graph_filtered_traits_2.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/assertions_behaviour.h>
#include <CGAL/exceptions.h>
#include <CGAL/version.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>
#include <utility>
#include <vector>

#include "mbtopo/errors.hpp"

namespace mbtopo {
namespace {

using K = CGAL::Simple_cartesian<double>;
// Predicates are filtered: interval arithmetic first, exact arithmetic when the interval cannot
// decide (degenerate, e.g. co-circular, configurations). The exact kernel evaluates with ring
// operations only (Integral_domain_without_division_tag, which CGAL also picks for its default
// Gmpq kernel), so any exact ring number type gives the same predicate values; Gmpzf (a GMP
// float: integer mantissa and exponent, no gcd normalisation) is about twice as fast as Gmpq
// on those fallbacks (docs/medial-axis.md, "Speed").
using EK = CGAL::Simple_cartesian<CGAL::Gmpzf>;
using Gt = CGAL::Segment_Delaunay_graph_filtered_traits_without_intersections_2<
    K, CGAL::Field_with_sqrt_tag, EK, CGAL::Integral_domain_without_division_tag>;
using SDG = CGAL::Segment_Delaunay_graph_2<Gt>;
using Point = Gt::Point_2;
using Site = Gt::Site_2;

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

// The input loops: points, the successor/predecessor of every vertex in its loop, and a map
// from exact coordinates back to the vertex index.
struct Boundary {
  std::vector<Point> pts;
  std::vector<std::size_t> next, prev, loop;
  std::vector<std::pair<std::size_t, std::size_t>> segs;  // segment k: (k, next[k])
  struct PairHash {
    std::size_t operator()(const std::pair<double, double>& p) const {
      const std::size_t a = std::hash<double>()(p.first), b = std::hash<double>()(p.second);
      return a ^ (b + 0x9e3779b97f4a7c15ULL + (a << 6) + (a >> 2));
    }
  };
  std::unordered_map<std::pair<double, double>, std::size_t, PairHash> index;
  std::unordered_map<std::uint64_t, std::size_t> seg_index;  // key a * n + b -> k

  Boundary(const double* xy, std::size_t n, const std::int64_t* off, std::size_t n_loops)
      : next(n), prev(n), loop(n) {
    pts.reserve(n);
    index.reserve(2 * n);
    seg_index.reserve(4 * n);
    segs.reserve(n);
    for (std::size_t k = 0; k < n; ++k) {
      if (!std::isfinite(xy[2 * k]) || !std::isfinite(xy[2 * k + 1]))
        throw GeometryError("medial axis: point " + std::to_string(k) + " is not finite");
      pts.emplace_back(xy[2 * k], xy[2 * k + 1]);
      auto ins = index.emplace(std::make_pair(xy[2 * k], xy[2 * k + 1]), k);
      if (!ins.second)
        throw GeometryError("medial axis: point " + std::to_string(k) + " (" + std::to_string(xy[2 * k]) +
                            ", " + std::to_string(xy[2 * k + 1]) + ") repeats point " +
                            std::to_string(ins.first->second) + "; loops must be simple and disjoint");
    }
    for (std::size_t l = 0; l < n_loops; ++l) {
      const auto a = static_cast<std::size_t>(off[l]), b = static_cast<std::size_t>(off[l + 1]);
      for (std::size_t k = a; k < b; ++k) {
        next[k] = k + 1 < b ? k + 1 : a;
        prev[k] = k > a ? k - 1 : b - 1;
        loop[k] = l;
        segs.emplace_back(k, next[k]);
        seg_index[key(k, next[k])] = k;
        seg_index[key(next[k], k)] = k;
      }
    }
  }
  std::uint64_t key(std::size_t a, std::size_t b) const {
    return static_cast<std::uint64_t>(a) * pts.size() + b;
  }
  std::size_t n() const { return pts.size(); }
  std::size_t point_of(const Point& p) const {
    auto it = index.find({p.x(), p.y()});
    if (it == index.end()) throw MedialAxisError("medial axis: CGAL returned a point site not in the input");
    return it->second;
  }
  // Site number: vertex k -> k, segment k -> n + k.
  std::size_t site_of(const Site& s) const {
    if (s.is_point()) return point_of(s.point());
    const std::size_t a = point_of(s.source()), b = point_of(s.target());
    auto it = seg_index.find(key(a, b));
    if (it == seg_index.end()) throw MedialAxisError("medial axis: CGAL returned a segment site not in the input");
    return n() + it->second;
  }
  // Interior angle > pi, seen from the domain on the left (exact predicate).
  bool reflex(std::size_t k) const {
    return CGAL::orientation(pts[prev[k]], pts[k], pts[next[k]]) == CGAL::RIGHT_TURN;
  }
  // Closest point of site s to x (segment sites clamped to their closed segment).
  Point foot(std::size_t s, const Point& x) const {
    if (s < n()) return pts[s];
    const Point& a = pts[segs[s - n()].first];
    const Point& b = pts[segs[s - n()].second];
    const double dx = b.x() - a.x(), dy = b.y() - a.y();
    double t = ((x.x() - a.x()) * dx + (x.y() - a.y()) * dy) / (dx * dx + dy * dy);
    t = std::min(1.0, std::max(0.0, t));
    return Point(a.x() + t * dx, a.y() + t * dy);
  }
  double dist(std::size_t s, const Point& x) const {
    const Point f = foot(s, x);
    return std::hypot(x.x() - f.x(), x.y() - f.y());
  }
};

// CGAL constructs Voronoi vertices in double precision; far from the boundary (radius ~ 0.5
// chord) they can be ~1e-9 off the exact equidistant point. Polish with Newton steps on
// F(x) = (d0 - d1, d0 - d2), d_k the distance to site k, keeping a step only if |F| drops.
Point refine_vertex(const Boundary& bd, const std::size_t (&site)[3], Point x) {
  auto residual = [&](const Point& y, double (&d)[3], double (&gx)[3], double (&gy)[3]) {
    for (int k = 0; k < 3; ++k) {
      const Point f = bd.foot(site[k], y);
      d[k] = std::hypot(y.x() - f.x(), y.y() - f.y());
      gx[k] = d[k] > 0 ? (y.x() - f.x()) / d[k] : 0.0;
      gy[k] = d[k] > 0 ? (y.y() - f.y()) / d[k] : 0.0;
    }
    return std::hypot(d[0] - d[1], d[0] - d[2]);
  };
  double d[3], gx[3], gy[3];
  double res = residual(x, d, gx, gy);
  for (int it = 0; it < 4 && res > 0; ++it) {
    if (d[0] == 0 || d[1] == 0 || d[2] == 0) break;  // a vertex on the boundary (a corner)
    const double a = gx[0] - gx[1], b = gy[0] - gy[1], c = gx[0] - gx[2], e = gy[0] - gy[2];
    const double det = a * e - b * c;
    if (!(std::fabs(det) > 1e-12)) break;
    const double f0 = d[0] - d[1], f1 = d[0] - d[2];
    const Point y(x.x() - (e * f0 - b * f1) / det, x.y() - (a * f1 - c * f0) / det);
    double d2[3], gx2[3], gy2[3];
    const double res2 = residual(y, d2, gx2, gy2);
    if (!(res2 < res)) break;
    x = y;
    res = res2;
    std::copy(d2, d2 + 3, d);
    std::copy(gx2, gx2 + 3, gx);
    std::copy(gy2, gy2 + 3, gy);
  }
  return x;
}

void build(SDG& sdg, const Boundary& bd) {
  sdg.insert_segments(bd.pts.begin(), bd.pts.end(), bd.segs.begin(), bd.segs.end());
}

// Samples of a parabolic arc with focus f (a point site) and directrix the line of segment
// s0-s1, between the Voronoi vertices a and b: X(u) = s0 + u tau + h(u) nrm with
// h(u) = ((u - u_f)^2 + d^2) / (2 d). Falls back to the chord when f is (almost) on the line.
void sample_parabola(const Point& f, const Point& s0, const Point& s1, const Point& a, const Point& b,
                     std::size_t m, double sample_tol, std::vector<double>& out) {
  const double tx0 = s1.x() - s0.x(), ty0 = s1.y() - s0.y();
  const double len = std::hypot(tx0, ty0);
  const double tx = tx0 / len, ty = ty0 / len;
  double nx = -ty, ny = tx;
  double d = nx * (f.x() - s0.x()) + ny * (f.y() - s0.y());
  if (d < 0) { nx = -nx; ny = -ny; d = -d; }
  const double uf = tx * (f.x() - s0.x()) + ty * (f.y() - s0.y());
  const double ua = tx * (a.x() - s0.x()) + ty * (a.y() - s0.y());
  const double ub = tx * (b.x() - s0.x()) + ty * (b.y() - s0.y());
  const bool flat = !(d > 1e-14 * len);
  // Uniform steps du keep the chord within du^2 max|h''| / 8 = du^2 / (8 d) of the arc.
  if (!flat && sample_tol > 0) {
    const double need = std::ceil(std::fabs(ub - ua) / std::sqrt(8.0 * d * sample_tol)) + 1.0;
    m = std::max(m, static_cast<std::size_t>(std::min(need, 1.0e6)));
  }
  for (std::size_t j = 1; j + 1 < m; ++j) {
    const double t = static_cast<double>(j) / static_cast<double>(m - 1);
    if (flat) {
      out.push_back(a.x() + t * (b.x() - a.x()));
      out.push_back(a.y() + t * (b.y() - a.y()));
      continue;
    }
    const double u = ua + t * (ub - ua);
    const double h = ((u - uf) * (u - uf) + d * d) / (2.0 * d);
    out.push_back(s0.x() + u * tx + h * nx);
    out.push_back(s0.y() + u * ty + h * ny);
  }
}

}  // namespace

std::string cgal_version() { return CGAL_VERSION_STR; }

SdgSummary sdg_summary(const double* xy, std::size_t n_points, const std::int64_t* off,
                       std::size_t n_loops) {
  check_loops(n_points, off, n_loops);
  const Boundary bd(xy, n_points, off, n_loops);
  SdgSummary out;
  try {
    SDG sdg;
    build(sdg, bd);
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

RawMedialAxis medial_axis_raw(const double* xy, std::size_t n_points, const std::int64_t* off,
                              std::size_t n_loops, std::size_t samples_per_edge, double sample_tol) {
  check_loops(n_points, off, n_loops);
  if (samples_per_edge < 2) throw ContractError("medial_axis_raw: samples_per_edge must be >= 2");
  const Boundary bd(xy, n_points, off, n_loops);
  const std::size_t n = bd.n();
  RawMedialAxis out;
  try {
    SDG sdg;
    build(sdg, bd);
    out.valid = sdg.is_valid();

    // Every finite face once: its Voronoi vertex as CGAL constructs it (for the side tests).
    std::unordered_map<const void*, std::size_t> face_index;
    std::vector<Point> centre;
    face_index.reserve(2 * sdg.number_of_faces());
    centre.reserve(sdg.number_of_faces());
    for (auto f = sdg.finite_faces_begin(); f != sdg.finite_faces_end(); ++f) {
      face_index.emplace(static_cast<const void*>(&*f), centre.size());
      centre.push_back(sdg.primal(f));
    }
    auto centre_of = [&](SDG::Face_handle f) -> const Point& { return centre[face_index.at(&*f)]; };
    std::vector<std::int64_t> vid(centre.size(), -1);  // face -> compact output vertex id
    auto vertex_id = [&](SDG::Face_handle f) -> std::int64_t {
      const std::size_t fi = face_index.at(&*f);
      if (vid[fi] >= 0) return vid[fi];
      const auto id = static_cast<std::int64_t>(out.vertex_radius.size());
      vid[fi] = id;
      std::size_t site[3];
      for (int k = 0; k < 3; ++k) site[k] = bd.site_of(f->vertex(k)->site());
      const Point x = refine_vertex(bd, site, centre[fi]);
      out.vertex_xy.push_back(x.x());
      out.vertex_xy.push_back(x.y());
      double r = 0.0;
      for (int k = 0; k < 3; ++k) {
        const std::size_t s = site[k];
        const Point t = bd.foot(s, x);
        out.vertex_touch_xy.push_back(t.x());
        out.vertex_touch_xy.push_back(t.y());
        out.vertex_site.push_back(static_cast<std::int64_t>(s));
        r += std::hypot(x.x() - t.x(), x.y() - t.y()) / 3.0;
      }
      out.vertex_radius.push_back(r);
      return id;
    };

    out.edge_offsets.push_back(0);
    for (auto e = sdg.finite_edges_begin(); e != sdg.finite_edges_end(); ++e) {
      const SDG::Face_handle f = e->first;
      const int i = e->second;
      const SDG::Face_handle g = f->neighbor(i);
      if (sdg.is_infinite(f) || sdg.is_infinite(g)) continue;  // R1: unbounded, never medial
      const Site& sp = f->vertex(SDG::ccw(i))->site();
      const Site& sq = f->vertex(SDG::cw(i))->site();
      const std::size_t p = bd.site_of(sp), q = bd.site_of(sq);

      // R2: a segment and its own endpoint: the normal at that endpoint, never medial.
      std::size_t pt = n, sg = n;
      if (p < n && q >= n) { pt = p; sg = q - n; }
      if (q < n && p >= n) { pt = q; sg = p - n; }
      if (pt < n && (bd.segs[sg].first == pt || bd.segs[sg].second == pt)) {
        if (bd.reflex(pt)) {
          out.normal_vertices.push_back(vertex_id(f));
          out.normal_vertices.push_back(vertex_id(g));
          out.normal_point.push_back(static_cast<std::int64_t>(pt));
          out.normal_segment.push_back(static_cast<std::int64_t>(sg));
        }
        continue;
      }
      const Point& a0 = centre_of(f);
      const Point& b0 = centre_of(g);
      const Point mid((a0.x() + b0.x()) / 2, (a0.y() + b0.y()) / 2);
      bool keep;
      if (p >= n || q >= n) {
        // R3: on the domain side (left) of a segment site.
        const std::size_t s = (p >= n ? p : q) - n;
        keep = CGAL::orientation(bd.pts[bd.segs[s].first], bd.pts[bd.segs[s].second], mid) == CGAL::LEFT_TURN;
      } else {
        keep = bd.reflex(p);  // R4: two point sites: inside iff the vertices are reflex
      }
      if (!keep) continue;

      const bool parabola = (p < n) != (q < n);
      std::int64_t va = vertex_id(f), vb = vertex_id(g);
      std::size_t ep = p, eq = q;  // the sites left and right of the edge as it is written
      {  // each edge from its lexicographically smaller end: CGAL lists its faces in an order
         // that changes from run to run (handles compared by address), and the samples along an
         // edge depend on the end they start from; reversed, the left and right sites swap
        const double ax = out.vertex_xy[2 * va], ay = out.vertex_xy[2 * va + 1];
        const double bx = out.vertex_xy[2 * vb], by = out.vertex_xy[2 * vb + 1];
        if (bx < ax || (bx == ax && by < ay)) {
          std::swap(va, vb);
          std::swap(ep, eq);
        }
      }
      out.edge_vertices.push_back(va);
      out.edge_vertices.push_back(vb);
      const Point a(out.vertex_xy[2 * va], out.vertex_xy[2 * va + 1]);
      const Point b(out.vertex_xy[2 * vb], out.vertex_xy[2 * vb + 1]);
      out.edge_sites.push_back(static_cast<std::int64_t>(ep));
      out.edge_sites.push_back(static_cast<std::int64_t>(eq));
      out.edge_kind.push_back(parabola ? 1 : 0);
      const std::size_t first = out.sample_xy.size();
      out.sample_xy.push_back(a.x());
      out.sample_xy.push_back(a.y());
      if (parabola) {
        const std::size_t fp = p < n ? p : q, sq_ = (p < n ? q : p) - n;
        sample_parabola(bd.pts[fp], bd.pts[bd.segs[sq_].first], bd.pts[bd.segs[sq_].second], a, b,
                        samples_per_edge, sample_tol, out.sample_xy);
      } else {
        for (std::size_t j = 1; j + 1 < samples_per_edge; ++j) {
          const double t = static_cast<double>(j) / static_cast<double>(samples_per_edge - 1);
          out.sample_xy.push_back(a.x() + t * (b.x() - a.x()));
          out.sample_xy.push_back(a.y() + t * (b.y() - a.y()));
        }
      }
      out.sample_xy.push_back(b.x());
      out.sample_xy.push_back(b.y());
      for (std::size_t j = first; j < out.sample_xy.size(); j += 2) {
        const Point x(out.sample_xy[j], out.sample_xy[j + 1]);
        out.sample_radius.push_back(0.5 * (bd.dist(p, x) + bd.dist(q, x)));
      }
      out.edge_offsets.push_back(static_cast<std::int64_t>(out.sample_radius.size()));
    }
  } catch (const CGAL::Failure_exception& e) {
    throw MedialAxisError(std::string("CGAL failed while building the medial axis: ") + e.what());
  }
  return out;
}

}  // namespace mbtopo

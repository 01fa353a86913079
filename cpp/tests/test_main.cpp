// SPDX-License-Identifier: GPL-3.0-or-later
// C++ unit tests of the core, built with -DMBTOPO_BUILD_TESTS=ON and run by ctest.
#include <cmath>
#include <cstdio>
#include <vector>

#include "mbtopo/medial_axis.hpp"
#include "mbtopo/medial_graph.hpp"
#include "mbtopo/version.hpp"

static int failures = 0;
#define CHECK(cond)                                                    \
  do {                                                                 \
    if (!(cond)) {                                                     \
      std::fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                      \
    }                                                                  \
  } while (0)

int main() {
  CHECK(!mbtopo::core_version().empty());
  CHECK(mbtopo::cgal_version().rfind("5.", 0) == 0 || mbtopo::cgal_version().rfind("6.", 0) == 0);
  // A unit square: 4 point sites + 4 segment sites.
  std::vector<double> sq = {0, 0, 1, 0, 1, 1, 0, 1};
  std::vector<std::int64_t> off = {0, 4};
  auto s = mbtopo::sdg_summary(sq.data(), 4, off.data(), 1);
  CHECK(s.valid);
  CHECK(s.n_sites == 8);
  // Chain contraction: a path 0-1-2 into a branch point 2 with leaves 3 and 4, a dead piece,
  // and a closed loop 5-6-7 of degree-2 nodes only.
  const std::vector<std::int64_t> pn = {0, 1, 1, 2, 2, 3, 4, 2, 0, 3, 5, 6, 7, 6, 7, 5};
  const std::vector<std::uint8_t> alive = {1, 1, 1, 1, 0, 1, 1, 1};
  const auto c = mbtopo::contract_chains(pn.data(), alive.data(), 8, 8);
  CHECK((c.nodes == std::vector<std::int64_t>{0, 2, 2, 3, 2, 4, 5, 5}));
  CHECK((c.piece_offsets == std::vector<std::int64_t>{0, 2, 3, 4, 7}));
  CHECK((c.pieces == std::vector<std::int64_t>{0, 1, 2, 3, 5, 6, 7}));
  CHECK((c.reversed == std::vector<std::int8_t>{0, 0, 0, 1, 0, 1, 0}));
  CHECK((c.degree == std::vector<std::int64_t>{1, 2, 3, 1, 1, 2, 2, 2}));
  std::printf("%d passed, %d failed\n", failures ? 0 : 1, failures ? 1 : 0);
  return failures ? 1 : 0;
}

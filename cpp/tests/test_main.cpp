// SPDX-License-Identifier: GPL-3.0-or-later
// C++ unit tests of the core, built with -DMBTOPO_BUILD_TESTS=ON and run by ctest.
#include <cmath>
#include <cstdio>
#include <vector>

#include "mbtopo/medial_axis.hpp"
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
  std::printf("%d passed, %d failed\n", failures ? 0 : 1, failures ? 1 : 0);
  return failures ? 1 : 0;
}

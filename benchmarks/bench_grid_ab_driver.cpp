// SPDX-License-Identifier: GPL-3.0-or-later
// Driver of benchmarks/bench_grid_ab.py: runs mbtopo::smooth on a case written by it and prints
// the CPU time of each repeat and what the smoothing did (counts, a hash of every coordinate).
//
// Case file (little-endian): int64 n_nodes, n_free, has_control, has_anchor; float64 xy[2 n];
// int64 free[n_free]; int64 nbr[8 n_free]; float64 phi[n_free], psi[n_free] (if has_control);
// int64 anchor[n_free] (if has_anchor).
// Usage: drv CASE SWEEPS OMEGA TOL GUARD REPEATS
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <vector>

#include "mbtopo/elliptic.hpp"

namespace {

template <class T>
std::vector<T> take(FILE* f, int64_t n) {
  std::vector<T> v(static_cast<std::size_t>(n));
  if (n > 0 && std::fread(v.data(), sizeof(T), v.size(), f) != v.size()) {
    std::fprintf(stderr, "bench_grid_ab_driver: short case file\n");
    std::exit(2);
  }
  return v;
}

double thread_cpu() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

uint64_t fnv1a(const void* data, std::size_t n) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  uint64_t h = 1469598103934665603ull;
  for (std::size_t k = 0; k < n; ++k) h = (h ^ p[k]) * 1099511628211ull;
  return h;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 7) {
    std::fprintf(stderr, "usage: %s CASE SWEEPS OMEGA TOL GUARD REPEATS\n", argv[0]);
    return 2;
  }
  FILE* f = std::fopen(argv[1], "rb");
  if (!f) {
    std::fprintf(stderr, "bench_grid_ab_driver: cannot open %s\n", argv[1]);
    return 2;
  }
  const std::vector<int64_t> head = take<int64_t>(f, 4);
  const int64_t n = head[0], m = head[1];
  const std::vector<double> xy0 = take<double>(f, 2 * n);
  mbtopo::Stencil st;
  st.free_nodes = take<int64_t>(f, m);
  st.nbr = take<int64_t>(f, 8 * m);
  std::vector<double> phi, psi;
  if (head[2]) {
    phi = take<double>(f, m);
    psi = take<double>(f, m);
  }
  std::vector<int64_t> anchor;
  if (head[3]) anchor = take<int64_t>(f, m);
  std::fclose(f);
  mbtopo::SmoothOptions opt;
  opt.max_sweeps = std::atoi(argv[2]);
  opt.omega = std::atof(argv[3]);
  opt.tol = std::atof(argv[4]);
  opt.guard = std::atoi(argv[5]) != 0;
  const int repeats = std::atoi(argv[6]);
  std::vector<double> xy;
  mbtopo::SmoothResult r;
  std::printf("cpu");
  for (int k = 0; k < repeats; ++k) {
    xy = xy0;
    const double t0 = thread_cpu();
    r = mbtopo::smooth(xy.data(), n, st, head[2] ? phi.data() : nullptr, head[2] ? psi.data() : nullptr,
                       head[3] ? anchor.data() : nullptr, opt);
    std::printf(" %.6f", thread_cpu() - t0);
  }
  std::printf("\nsweeps %d rejected %lld halved %lld converged %d last_change %.17g hash %016llx\n", r.sweeps,
              static_cast<long long>(r.rejected), static_cast<long long>(r.halved), r.converged ? 1 : 0,
              r.last_change, static_cast<unsigned long long>(fnv1a(xy.data(), xy.size() * sizeof(double))));
  return 0;
}

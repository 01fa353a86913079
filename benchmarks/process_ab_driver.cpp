// SPDX-License-Identifier: GPL-3.0-or-later
// A/B driver of the random-search kernel (benchmarks/process_ab.py): reads kernel arrays written
// by process_ab.py, runs mbtopo::process() once and prints the trial rate per CPU-second of this
// thread with what identifies the result (accepted moves, refreshes, final C_t, a hash of every
// coordinate and vertex arclength), so that two builds can be compared run against run.
//   process_ab_driver ARRAYS N_PER_CURVE SEED [random|anneal] [STEP_FACTOR]
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "mbtopo/cost.hpp"
#include "mbtopo/optimise.hpp"

using namespace mbtopo;

namespace {

// One array: int64 kind (-1 absent, 0 float64, 1 int64, 2 uint8), int64 size, then the values.
template <class T>
bool read_array(FILE* f, std::vector<T>& v) {
  int64_t kind = 0, n = 0;
  if (fread(&kind, 8, 1, f) != 1) return false;
  v.clear();
  if (kind < 0) return true;
  if (fread(&n, 8, 1, f) != 1) return false;
  const size_t width = kind == 2 ? 1 : 8;
  std::vector<unsigned char> raw(size_t(n) * width);
  if (fread(raw.data(), 1, raw.size(), f) != raw.size()) return false;
  v.resize(size_t(n));
  for (int64_t k = 0; k < n; ++k) {
    if (kind == 0) {
      double d;
      std::memcpy(&d, &raw[size_t(k) * 8], 8);
      v[size_t(k)] = T(d);
    } else if (kind == 1) {
      int64_t i;
      std::memcpy(&i, &raw[size_t(k) * 8], 8);
      v[size_t(k)] = T(i);
    } else {
      v[size_t(k)] = T(raw[size_t(k)]);
    }
  }
  return true;
}

double thread_cpu() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

void mix(uint64_t& h, double v) {
  uint64_t b;
  std::memcpy(&b, &v, 8);
  h = (h ^ b) * 1099511628211ull;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s ARRAYS N_PER_CURVE SEED [random|anneal] [STEP_FACTOR]\n", argv[0]);
    return 2;
  }
  FILE* f = std::fopen(argv[1], "rb");
  if (!f) {
    std::fprintf(stderr, "process_ab_driver: cannot open %s\n", argv[1]);
    return 2;
  }
  TopologyArrays t;
  int64_t head[4], flags = 0;
  double wk[3];
  bool ok = fread(head, 8, 4, f) == 4 && fread(wk, 8, 3, f) == 3 && fread(&flags, 8, 1, f) == 1;
  t.nc = head[0];
  t.p = head[1];
  t.nv = head[2];
  t.nb = head[3];
  ok = ok && read_array(f, t.points) && read_array(f, t.vertex_xy) && read_array(f, t.curve_interior) &&
       read_array(f, t.curve_ends) && read_array(f, t.vertex_free) && read_array(f, t.block_corners) &&
       read_array(f, t.block_sides) && read_array(f, t.end_tangent) && read_array(f, t.corner_target) &&
       read_array(f, t.vertex_slide) && read_array(f, t.vertex_loop) && read_array(f, t.vertex_s) &&
       read_array(f, t.slide_back) && read_array(f, t.slide_fwd) && read_array(f, t.curve_min_arc) &&
       read_array(f, t.loop_off) && read_array(f, t.loop_xy) && read_array(f, t.loop_s);
  std::fclose(f);
  if (!ok) {
    std::fprintf(stderr, "process_ab_driver: %s is truncated or not written by process_ab.py\n", argv[1]);
    return 2;
  }
  CostModel model(t);
  CostWeights w{wk[0], wk[1], wk[2], (flags & 1) != 0, (flags & 2) ? Expansion::log : Expansion::paper};
  ProcessOptions opt;
  opt.method = argc > 4 && std::string(argv[4]) == "anneal" ? Method::anneal : Method::random;
  opt.seed = std::strtoull(argv[3], nullptr, 10);
  opt.early_stop = false;
  if (argc > 5) opt.d_scale *= std::atof(argv[5]);
  opt.trials = std::atoll(argv[2]) * std::max<int64_t>(1, int64_t(model.interior_curves().size()));
  const double c0 = thread_cpu();
  const ProcessResult r = process(model, w, opt, nullptr);
  const double cpu = thread_cpu() - c0;
  uint64_t h = 1469598103934665603ull;
  for (double v : r.vertex_s) mix(h, v);
  for (double v : r.points) mix(h, v);
  std::printf("trials %lld cpu %.4f rate %.1f accepted %lld refreshes %lld invalid %lld ct %.17g hash %016llx\n",
              (long long)r.trials, cpu, double(r.trials) / cpu, (long long)r.accepted, (long long)r.refreshes,
              (long long)r.rejected_invalid, r.history.back().total, (unsigned long long)h);
  return 0;
}

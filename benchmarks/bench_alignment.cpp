// What the alignment of the hot arrays costs the impulse passes: one step pass and two
// spike passes (the kernels of the active instruction-set level, network_kernels.hpp)
// over a decoder panel, voltages, rates, thresholds and noise that start on a cache line
// (offset 0) or 16 bytes after one (what malloc may give), alternating round by round in
// one process so that the machine's drifts hit both alike.
//
//   bench_alignment [N] [ROUNDS] [REPEATS]     defaults 350 15 2000
//
// Prints one JSON line: per offset the median and minimum time of one step + two spikes
// (microseconds), and the paired per-round ratios offset 16 / offset 0.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "snnctrl/aligned_vector.hpp"
#include "snnctrl/network_kernels.hpp"

namespace {

using snnctrl::kernels::kLanes;

// The arrays of one configuration, each `offset` bytes (a multiple of 8) past a cache line.
struct Arrays {
  std::vector<snnctrl::AlignedVector<double>> storage;  // moving one keeps its buffer
  double *panel = nullptr, *V = nullptr, *r = nullptr, *T = nullptr, *noise = nullptr, *w = nullptr, *g = nullptr;

  double* take(std::size_t n, int offset) {
    const std::size_t skip = static_cast<std::size_t>(offset) / sizeof(double);
    storage.emplace_back(n + skip);
    return storage.back().data() + skip;
  }

  Arrays(long N, int m, int offset) {
    const long blocks = (N + kLanes - 1) / kLanes;
    panel = take(blocks * m * kLanes, offset);
    V = take(N, offset);
    r = take(N, offset);
    T = take(N, offset);
    noise = take(N, offset);
    w = take(m, 0);
    g = take(m, 0);
    unsigned x = 1;
    auto uniform = [&] {
      x = x * 1664525u + 1013904223u;
      return (x >> 8) / double(1 << 24) - 0.5;
    };
    for (long b = 0; b < blocks; ++b)
      for (int j = 0; j < m; ++j)
        for (int l = 0; l < kLanes; ++l) panel[(b * m + j) * kLanes + l] = b * kLanes + l < N ? uniform() : 0.0;
    for (long i = 0; i < N; ++i) {
      V[i] = uniform();
      r[i] = uniform();
      T[i] = 1.0;
      noise[i] = uniform();
    }
    for (int j = 0; j < m; ++j) {
      w[j] = 1e-3 * uniform();
      g[j] = 1e-3 * uniform();
    }
  }
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string list(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

}  // namespace

int main(int argc, char** argv) {
  const long N = argc > 1 ? std::atol(argv[1]) : 350;
  const int rounds = argc > 2 ? std::atoi(argv[2]) : 15;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 2000;
  if (N < 1 || rounds < 1 || repeats < 1) {
    std::fprintf(stderr, "usage: bench_alignment [N >= 1] [ROUNDS >= 1] [REPEATS >= 1]\n");
    return 2;
  }
  const int m = 12;
  const auto& K = snnctrl::kernels::active_kernels();
  const int offsets[2] = {0, 16};
  std::vector<Arrays> sets;
  for (int o : offsets) sets.emplace_back(N, m, o);
  std::vector<double> us[2];
  long sink = 0;
  for (int round = 0; round < rounds; ++round)
    for (int c = 0; c < 2; ++c) {
      const Arrays& s = sets[static_cast<std::size_t>(c)];
      const snnctrl::kernels::Panel<double> p{s.panel, N, m};
      snnctrl::kernels::StepPass<double> step;
      step.V = s.V;
      step.r = s.r;
      step.T = s.T;
      step.noise = s.noise;
      step.w = s.w;
      step.decay = 0.999;
      step.rate_gain = 1e-3;
      step.noise_gain = 1e-4;
      step.rate_decay = 0.999;
      step.use_rate_gain = true;
      snnctrl::kernels::SpikePass<double> spike;
      spike.V = s.V;
      spike.T = s.T;
      spike.g = s.g;
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < repeats; ++k) sink += K.step_f64(p, step) + K.spike_f64(p, spike) + K.spike_f64(p, spike);
      const auto t1 = std::chrono::steady_clock::now();
      us[c].push_back(std::chrono::duration<double>(t1 - t0).count() / repeats * 1e6);
    }
  std::vector<double> ratio;
  for (int round = 0; round < rounds; ++round) ratio.push_back(us[1][round] / us[0][round]);
  std::printf(
      "{\"isa\": \"%s\", \"N\": %ld, \"rounds\": %d, \"repeats\": %d, \"offset0_us\": {\"median\": %.4f, \"min\": %.4f}, "
      "\"offset16_us\": {\"median\": %.4f, \"min\": %.4f}, \"ratio_16_over_0\": {\"median\": %.4f, \"rounds\": %s}, "
      "\"checksum\": %ld}\n",
      K.name, N, rounds, repeats, median(us[0]), *std::min_element(us[0].begin(), us[0].end()), median(us[1]),
      *std::min_element(us[1].begin(), us[1].end()), median(ratio), list(ratio).c_str(), sink);
}

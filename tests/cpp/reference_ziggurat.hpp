// Test helpers for the normal generators: an independent one-at-a-time ziggurat and
// the kernel levels this CPU can run.
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "snnctrl/rng.hpp"

namespace snnctrl::test {

// The ziggurat one normal at a time, written out here as it was before fill_normal
// worked in blocks: Rng::fill_normal must give these numbers and leave the same state.
struct ReferenceZiggurat {
  static constexpr int kLayers = 128;
  static constexpr double kR = 3.442619855899, kV = 9.91256303526217e-3;
  double x[kLayers + 1], ratio[kLayers];
  ReferenceZiggurat() {
    double f = std::exp(-0.5 * kR * kR);
    x[0] = kV / f;
    x[1] = kR;
    x[kLayers] = 0.0;
    for (int i = 2; i < kLayers; ++i) {
      x[i] = std::sqrt(-2.0 * std::log(kV / x[i - 1] + f));
      f = std::exp(-0.5 * x[i] * x[i]);
    }
    for (int i = 0; i < kLayers; ++i) ratio[i] = x[i + 1] / x[i];
  }
  // The wedge or tail test of a draw (layer, u) outside its box, uniforms from rng;
  // false if rejected.
  bool slow(int layer, double u, Rng& rng, double& out) const {
    if (layer == 0) {
      double a, b;
      do {
        a = std::log(rng.uniform()) / kR;
        b = std::log(rng.uniform());
      } while (-2.0 * b < a * a);
      out = u < 0 ? a - kR : kR - a;
      return true;
    }
    const double xx = u * x[layer];
    const double f_here = std::exp(-0.5 * (x[layer] * x[layer] - xx * xx));
    const double f_next = std::exp(-0.5 * (x[layer + 1] * x[layer + 1] - xx * xx));
    out = xx;
    return f_next + rng.uniform() * (f_here - f_next) < 1.0;
  }
  double operator()(Rng& rng) const {
    for (;;) {
      const std::uint64_t bits = rng.next_u64();
      const int layer = static_cast<int>(bits & 0x7F);
      const double u = 2.0 * ((static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53) - 1.0;
      if (std::abs(u) < ratio[layer]) return u * x[layer];
      double out;
      if (slow(layer, u, rng, out)) return out;
    }
  }
};

inline std::vector<SimdLevel> available_levels() {
  std::vector<SimdLevel> out;
  const SimdLevel before = normal_kernel_level();
  for (SimdLevel l : {SimdLevel::Scalar, SimdLevel::Avx2})
    if (set_normal_kernel_level(l)) out.push_back(l);
  set_normal_kernel_level(before);
  return out;
}

// Sets a kernel level for a scope, then puts the previous one back.
struct ForcedLevel {
  SimdLevel before = normal_kernel_level();
  explicit ForcedLevel(SimdLevel l) { EXPECT_TRUE(set_normal_kernel_level(l)); }
  ~ForcedLevel() { set_normal_kernel_level(before); }
};

}  // namespace snnctrl::test

namespace snnctrl::test {

// Kolmogorov-Smirnov statistic sqrt(n) D_n of sorted draws against N(0, scale^2).
inline double ks_statistic(const std::vector<double>& sorted, double scale = 1.0) {
  const double n = static_cast<double>(sorted.size());
  double d = 0;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const double F = 0.5 * std::erfc(-sorted[i] / scale / std::sqrt(2.0));
    d = std::max({d, (i + 1.0) / n - F, F - double(i) / n});
  }
  return std::sqrt(n) * d;
}

// Mean, variance, fourth moment and two tail fractions of N(0, 1) draws, each within
// 5 standard errors.
inline void expect_standard_normal(const std::vector<double>& v) {
  const double n = static_cast<double>(v.size());
  double m1 = 0, m2 = 0, m4 = 0;
  long beyond2 = 0, beyond35 = 0;
  for (double x : v) {
    m1 += x;
    m2 += x * x;
    m4 += x * x * x * x;
    beyond2 += std::abs(x) > 2.0;
    beyond35 += std::abs(x) > 3.5;
  }
  m1 /= n;
  m2 /= n;
  m4 /= n;
  EXPECT_NEAR(m1, 0.0, 5 * std::sqrt(1.0 / n));
  EXPECT_NEAR(m2, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_NEAR(m4, 3.0, 5 * std::sqrt(96.0 / n));
  const double p2 = std::erfc(2.0 / std::sqrt(2.0)), p35 = std::erfc(3.5 / std::sqrt(2.0));
  EXPECT_NEAR(beyond2 / double(n), p2, 5 * std::sqrt(p2 / n));
  EXPECT_NEAR(beyond35 / double(n), p35, 5 * std::sqrt(p35 / n));  // the tail branch
}

// At every kernel level, n normals of Generator(seed) and its state afterwards equal
// those at the first level, bit for bit.
template <class Generator>
void expect_levels_agree(std::uint64_t seed, long n) {
  std::vector<double> first;
  decltype(Generator(seed, Stream::NetworkNoise).state()) first_state{};
  for (SimdLevel level : available_levels()) {
    ForcedLevel forced(level);
    Generator r(seed, Stream::NetworkNoise);
    std::vector<double> v(n);
    r.fill_normal(v.data(), n);
    if (first.empty()) {
      first = v;
      first_state = r.state();
      continue;
    }
    EXPECT_EQ(r.state(), first_state);
    for (long i = 0; i < n; ++i) ASSERT_EQ(v[i], first[i]) << "level " << int(level) << ", i = " << i;
  }
}

}  // namespace snnctrl::test

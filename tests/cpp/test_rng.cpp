#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "snnctrl/rng.hpp"

using namespace snnctrl;

TEST(Rng, StreamsAreReproducibleAndDistinct) {
  Rng a(5, Stream::PlantNoise), b(5, Stream::PlantNoise), c(5, Stream::SensorNoise), d(6, Stream::PlantNoise);
  for (int i = 0; i < 100; ++i) {
    const auto x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    EXPECT_NE(x, c.next_u64());
    EXPECT_NE(x, d.next_u64());
  }
}

TEST(Rng, ZigguratNormalMomentsAndTails) {
  Rng r(123, Stream::NetworkNoise);
  const long n = 2000000;
  std::vector<double> v(n);
  r.fill_normal(v.data(), n);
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

TEST(Rng, BoxMullerNormalMoments) {
  Rng r(9, Stream::DecoderD);
  const long n = 400000;
  double m1 = 0, m2 = 0;
  for (long i = 0; i < n; ++i) {
    const double x = r.normal();
    m1 += x;
    m2 += x * x;
  }
  EXPECT_NEAR(m1 / n, 0.0, 5 * std::sqrt(1.0 / n));
  EXPECT_NEAR(m2 / n, 1.0, 5 * std::sqrt(2.0 / n));
}

namespace {

// The ziggurat one normal at a time, written out here as it was before fill_normal
// worked in blocks: fill_normal must give these numbers and leave the same state.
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
  double operator()(Rng& rng) const {
    for (;;) {
      const std::uint64_t bits = rng.next_u64();
      const int layer = static_cast<int>(bits & 0x7F);
      const double u = 2.0 * ((static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53) - 1.0;
      if (std::abs(u) < ratio[layer]) return u * x[layer];
      if (layer == 0) {
        double a, b;
        do {
          a = std::log(rng.uniform()) / kR;
          b = std::log(rng.uniform());
        } while (-2.0 * b < a * a);
        return u < 0 ? a - kR : kR - a;
      }
      const double xx = u * x[layer];
      const double f_here = std::exp(-0.5 * (x[layer] * x[layer] - xx * xx));
      const double f_next = std::exp(-0.5 * (x[layer + 1] * x[layer + 1] - xx * xx));
      if (f_next + rng.uniform() * (f_here - f_next) < 1.0) return xx;
    }
  }
};

std::vector<SimdLevel> available_levels() {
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

}  // namespace

TEST(Rng, FillNormalIsTheOneAtATimeStreamAtEveryLevel) {
  const ReferenceZiggurat ref;
  // Sizes around the 4-wide kernel, the 64-bit accept words and the 256-draw blocks.
  const long sizes[] = {1, 2, 3, 4, 5, 7, 63, 64, 65, 127, 255, 256, 257, 350, 511, 513, 1000, 4096, 100003};
  for (SimdLevel level : available_levels()) {
    ForcedLevel forced(level);
    Rng a(77, Stream::NetworkNoise), b(77, Stream::NetworkNoise);
    long slow_paths = 0;
    for (int round = 0; round < 3; ++round)
      for (long n : sizes) {
        std::vector<double> v(n);
        a.fill_normal(v.data(), n);
        for (long i = 0; i < n; ++i) {
          const auto before = b.state();
          const double expected = ref(b);
          Rng probe(0, Stream::NetworkNoise);
          probe.set_state(before);
          probe.next_u64();
          slow_paths += probe.state() != b.state();  // more than one draw taken
          ASSERT_EQ(v[i], expected) << "level " << int(level) << ", n = " << n << ", i = " << i;
        }
        ASSERT_EQ(a.state(), b.state()) << "level " << int(level) << ", n = " << n;
      }
    EXPECT_GT(slow_paths, 1000);  // the walk's slow path (wedges, tail) was exercised
    // normal_ziggurat() is the same stream one at a time.
    for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.normal_ziggurat(), ref(b));
  }
}

TEST(Rng, KernelLevelsAgreeBitForBit) {
  const auto levels = available_levels();
  ASSERT_FALSE(levels.empty());
  EXPECT_EQ(levels.front(), SimdLevel::Scalar);  // the portable kernel always exists
  const long n = 1000003;
  std::vector<double> first;
  std::array<std::uint64_t, 4> first_state{};
  for (SimdLevel level : levels) {
    ForcedLevel forced(level);
    Rng r(2024, Stream::NetworkNoise);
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

TEST(Rng, ZigguratKolmogorovSmirnov) {
  // D_n = sup |F_n - Phi| on 10^6 draws; P(sqrt(n) D_n > 1.95) = 0.001 under the null.
  Rng r(31, Stream::NetworkNoise);
  const long n = 1000000;
  std::vector<double> v(n);
  r.fill_normal(v.data(), n);
  std::sort(v.begin(), v.end());
  double d = 0;
  for (long i = 0; i < n; ++i) {
    const double F = 0.5 * std::erfc(-v[i] / std::sqrt(2.0));
    d = std::max({d, (i + 1.0) / n - F, F - double(i) / n});
  }
  EXPECT_LT(std::sqrt(double(n)) * d, 1.95);
  // A normal of sd 1.02 fails it: the test has the power to see a 2 % error in the scale.
  double d_off = 0;
  for (long i = 0; i < n; ++i) {
    const double F = 0.5 * std::erfc(-v[i] / 1.02 / std::sqrt(2.0));
    d_off = std::max({d_off, (i + 1.0) / n - F, F - double(i) / n});
  }
  EXPECT_GT(std::sqrt(double(n)) * d_off, 1.95);
}

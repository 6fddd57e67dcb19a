#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "reference_ziggurat.hpp"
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
  test::expect_standard_normal(v);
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


TEST(Rng, FillNormalIsTheOneAtATimeStreamAtEveryLevel) {
  const test::ReferenceZiggurat ref;
  // Sizes around the 4-wide kernel, the 64-bit accept words and the 256-draw blocks.
  const long sizes[] = {1, 2, 3, 4, 5, 7, 63, 64, 65, 127, 255, 256, 257, 350, 511, 513, 1000, 4096, 100003};
  for (SimdLevel level : test::available_levels()) {
    test::ForcedLevel forced(level);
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
  const auto levels = test::available_levels();
  ASSERT_FALSE(levels.empty());
  EXPECT_EQ(levels.front(), SimdLevel::Scalar);  // the portable kernel always exists
  test::expect_levels_agree<Rng>(2024, 1000003);
}

TEST(Rng, ZigguratKolmogorovSmirnov) {
  // D_n = sup |F_n - Phi| on 10^6 draws; P(sqrt(n) D_n > 1.95) = 0.001 under the null.
  Rng r(31, Stream::NetworkNoise);
  const long n = 1000000;
  std::vector<double> v(n);
  r.fill_normal(v.data(), n);
  std::sort(v.begin(), v.end());
  EXPECT_LT(test::ks_statistic(v), 1.95);
  // A normal of sd 1.02 fails it: the test has the power to see a 2 % error in the scale.
  EXPECT_GT(test::ks_statistic(v, 1.02), 1.95);
}

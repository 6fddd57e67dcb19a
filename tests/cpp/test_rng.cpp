#include <gtest/gtest.h>

#include <cmath>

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

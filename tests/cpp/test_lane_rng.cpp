// The network's voltage-noise stream (LaneRng): against an independent one-lane-at-a-time
// reference, across kernel levels, its distribution, its state, and the jump it seeds from.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "reference_ziggurat.hpp"
#include "snnctrl/lane_rng.hpp"

using namespace snnctrl;

namespace {

// The stream as documented in lane_rng.hpp, one normal at a time: four scalar lanes
// (the seed's state jumped 1..4 times) and the tail generator (the seed's state).
struct ReferenceLanes {
  std::array<Rng, 4> lanes;
  Rng tail;
  long slow_paths = 0;
  ReferenceLanes(std::uint64_t seed, Stream stream)
      : lanes{Rng(seed, stream), Rng(seed, stream), Rng(seed, stream), Rng(seed, stream)}, tail(seed, stream) {
    for (int l = 0; l < 4; ++l)
      for (int k = 0; k <= l; ++k) lanes[l].jump();
  }
  void fill(const test::ReferenceZiggurat& z, double* out, long n) {
    const long groups = (n + 3) / 4;
    for (long j = 0; j < 4 * groups; ++j) {
      const std::uint64_t w = lanes[j % 4].next_u64();
      if (j >= n) continue;  // dropped: the rest of the call's last group
      const int layer = static_cast<int>(w & 0x7F);
      // u = (2 m + 1 - 2^52) 2^-52 for the top 52 bits m: an odd multiple of 2^-52 in (-1, 1).
      const auto m = static_cast<std::int64_t>(w >> 12);
      const double u = std::ldexp(static_cast<double>(2 * m + 1 - (std::int64_t{1} << 52)), -52);
      if (std::abs(u) < z.ratio[layer]) {
        out[j] = u * z.x[layer];
        continue;
      }
      ++slow_paths;
      if (!z.slow(layer, u, tail, out[j])) out[j] = z(tail);
    }
  }
  LaneRng::State state() const {
    LaneRng::State s{};
    for (int l = 0; l < 5; ++l) {
      const auto st = l < 4 ? lanes[l].state() : tail.state();
      std::copy(st.begin(), st.end(), s.begin() + 4 * l);
    }
    return s;
  }
};

}  // namespace

TEST(LaneRng, FillNormalIsTheDocumentedStreamAtEveryLevel) {
  const test::ReferenceZiggurat z;
  // Sizes around the 4-lane groups, the 64-bit accept words and the 256-normal blocks.
  const long sizes[] = {1, 2, 3, 4, 5, 7, 63, 64, 65, 127, 255, 256, 257, 350, 511, 513, 1000, 1400, 4096, 100003};
  for (SimdLevel level : test::available_levels()) {
    test::ForcedLevel forced(level);
    LaneRng a(77, Stream::NetworkNoise);
    ReferenceLanes b(77, Stream::NetworkNoise);
    for (int round = 0; round < 3; ++round)
      for (long n : sizes) {
        std::vector<double> got(n), want(n);
        a.fill_normal(got.data(), n);
        b.fill(z, want.data(), n);
        for (long i = 0; i < n; ++i) ASSERT_EQ(got[i], want[i]) << "level " << int(level) << ", n = " << n << ", i = " << i;
        ASSERT_EQ(a.state(), b.state()) << "level " << int(level) << ", n = " << n;
      }
    EXPECT_GT(b.slow_paths, 1000);  // the wedge and tail paths were exercised
  }
}

TEST(LaneRng, KernelLevelsAgreeBitForBit) { test::expect_levels_agree<LaneRng>(2024, 1000003); }

TEST(LaneRng, NormalMomentsTailsAndKolmogorovSmirnov) {
  LaneRng r(123, Stream::NetworkNoise);
  std::vector<double> v(2000000);
  for (long done = 0; done < static_cast<long>(v.size()); done += 350)  // the network's call size
    r.fill_normal(v.data() + done, std::min<long>(350, static_cast<long>(v.size()) - done));
  test::expect_standard_normal(v);
  std::sort(v.begin(), v.end());
  EXPECT_LT(test::ks_statistic(v), 1.95);       // P = 0.001 under the null
  EXPECT_GT(test::ks_statistic(v, 1.02), 1.95);  // and it sees a 2 % error in the scale
}

TEST(LaneRng, LanesAreIndependentOfEachOther) {
  // Lag-1 to lag-8 autocorrelation of the interleaved output (lag 4 pairs a lane with
  // itself, the others pair different lanes), each within 5 standard errors of 0.
  LaneRng r(9, Stream::NetworkNoise);
  std::vector<double> v(1 << 20);
  r.fill_normal(v.data(), static_cast<long>(v.size()));
  const double n = static_cast<double>(v.size());
  for (int lag = 1; lag <= 8; ++lag) {
    double c = 0;
    for (std::size_t i = lag; i < v.size(); ++i) c += v[i] * v[i - lag];
    EXPECT_NEAR(c / n, 0.0, 5.0 / std::sqrt(n)) << "lag " << lag;
  }
}

TEST(LaneRng, SavedStateContinuesTheStream) {
  LaneRng a(5, Stream::NetworkNoise);
  std::vector<double> skip(1001), x(777), y(777);
  a.fill_normal(skip.data(), 1001);
  LaneRng b(6, Stream::NetworkNoise);
  b.set_state(a.state());
  a.fill_normal(x.data(), 777);
  b.fill_normal(y.data(), 777);
  EXPECT_EQ(x, y);
  EXPECT_EQ(a.state(), b.state());
  LaneRng c(5, Stream::PlantNoise);  // another stream gives other numbers
  c.fill_normal(y.data(), 777);
  EXPECT_NE(x, y);
}

namespace {

// 256-bit vectors over GF(2) (the xoshiro256 state as 4 words) and linear maps as their
// 256 columns: an independent way to take the transition 2^128 times.
using Bits = std::array<std::uint64_t, 4>;
using Map = std::vector<Bits>;

Bits transform(const Map& m, const Bits& v) {
  Bits out{};
  for (int k = 0; k < 256; ++k)
    if ((v[k / 64] >> (k % 64)) & 1)
      for (int w = 0; w < 4; ++w) out[w] ^= m[k][w];
  return out;
}

}  // namespace

TEST(LaneRng, JumpIsTwoToThe128Steps) {
  Map t(256);  // column k: one generator step of the unit state e_k (the step is linear)
  for (int k = 0; k < 256; ++k) {
    Bits e{};
    e[k / 64] = std::uint64_t{1} << (k % 64);
    Rng r(0, Stream::PlantNoise);
    r.set_state(e);
    r.next_u64();
    t[k] = r.state();
  }
  for (int square = 0; square < 128; ++square) {  // t <- t^2, 128 times: t = step^(2^128)
    Map t2(256);
    for (int k = 0; k < 256; ++k) t2[k] = transform(t, t[k]);
    t = std::move(t2);
  }
  Rng r(42, Stream::NetworkNoise);
  const Bits start = r.state();
  r.jump();
  EXPECT_EQ(r.state(), transform(t, start));
  EXPECT_NE(r.state(), start);
}

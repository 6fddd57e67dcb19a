// The fused kernels of network_kernels.hpp at every instruction-set level against a
// plain scalar loop doing the documented operations in the documented order: bit for bit.
#include <algorithm>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "snnctrl/network_isa.hpp"
#include "snnctrl/network_kernels.hpp"
#include "snnctrl/types.hpp"

using namespace snnctrl;
using kernels::kLanes;

namespace {

template <class S>
struct Case {
  long N;
  int m;
  std::vector<S> G;  // m x N, column k = neuron k
  std::vector<S> panel, V, T, w;
  std::vector<double> r, noise;

  Case(long n, int rows, unsigned seed) : N(n), m(rows) {
    std::mt19937_64 gen(seed);
    std::normal_distribution<double> normal;
    G.resize(static_cast<std::size_t>(m * N));
    for (auto& g : G) g = static_cast<S>(normal(gen));
    for (long k = 0; k < N; ++k) {
      V.push_back(static_cast<S>(normal(gen)));
      T.push_back(static_cast<S>(0.5 + 0.1 * normal(gen)));
      r.push_back(std::abs(normal(gen)));
      noise.push_back(normal(gen));
    }
    for (int j = 0; j < m; ++j) w.push_back(static_cast<S>(normal(gen)));
    if (N > 3) T[N / 3] = std::numeric_limits<S>::infinity();  // a silenced neuron
    // Ties: three identical neurons far above threshold, the smallest index must win.
    if (N > 6) {
      for (long k : {N - 1, N / 2 + 1, long(2)}) {
        for (int j = 0; j < m; ++j) G[k * m + j] = G[2 * m + j];
        V[k] = S(50);
        T[k] = S(1);
        r[k] = r[2];
        noise[k] = noise[2];
      }
    }
    panel.assign(static_cast<std::size_t>((N + kLanes - 1) / kLanes * m * kLanes), S(0));
    for (long k = 0; k < N; ++k)
      for (int j = 0; j < m; ++j) panel[((k / kLanes) * m + j) * kLanes + k % kLanes] = G[k * m + j];
  }
  kernels::Panel<S> view() const { return {panel.data(), N, m}; }
  S column_sum(long k, const S* x) const {
    S c = 0;
    for (int j = 0; j < m; ++j) c = c + G[k * m + j] * x[j];
    return c;
  }
};

template <class S>
S from_f64(double x) {
  return static_cast<S>(x);
}

template <class S>
long argmax(const std::vector<S>& V, const std::vector<S>& T) {
  long best = -1;
  S margin = 0;
  for (std::size_t k = 0; k < V.size(); ++k)
    if (V[k] - T[k] > margin) margin = V[k] - T[k], best = static_cast<long>(k);
  return best;
}

template <class S>
void check_level(const kernels::KernelSet& ks, long N, int m, bool with_extras) {
  Case<S> c(N, m, static_cast<unsigned>(N * 31 + m));
  // Reference step.
  std::vector<S> V = c.V;
  std::vector<double> r = c.r;
  const S decay = S(0.93);
  const double rate_gain = 0.37, noise_gain = 0.21, rate_decay = 0.99;
  for (long k = 0; k < N; ++k) {
    S v = V[k] * decay;
    v = v + c.column_sum(k, c.w.data());
    if (with_extras) v = v + from_f64<S>(rate_gain * r[k]);
    if (with_extras) v = v + from_f64<S>(noise_gain * c.noise[k]);
    V[k] = v;
    r[k] = r[k] * rate_decay;
  }
  const long expect_step = argmax(V, c.T);
  kernels::StepPass<S> a;
  a.V = c.V.data();
  a.r = c.r.data();
  a.T = c.T.data();
  a.noise = with_extras ? c.noise.data() : nullptr;
  a.w = c.w.data();
  a.decay = decay;
  a.use_rate_gain = with_extras;
  a.rate_gain = rate_gain;
  a.noise_gain = noise_gain;
  a.rate_decay = rate_decay;
  long got;
  if constexpr (sizeof(S) == 8)
    got = ks.step_f64(c.view(), a);
  else
    got = ks.step_f32(c.view(), a);
  EXPECT_EQ(got, expect_step) << ks.name << " N " << N << " m " << m;
  EXPECT_EQ(c.V, V) << ks.name << " N " << N;
  EXPECT_EQ(c.r, r) << ks.name << " N " << N;
  if (N > 6) EXPECT_EQ(got, 2) << "ties go to the smallest index";
  // Reference spike of neuron 0's column.
  std::vector<S> g(c.G.begin(), c.G.begin() + m);
  for (long k = 0; k < N; ++k) V[k] = V[k] - c.column_sum(k, g.data());
  kernels::SpikePass<S> s;
  s.V = c.V.data();
  s.T = c.T.data();
  s.g = g.data();
  const std::vector<S> V_before_spike = c.V;
  if constexpr (sizeof(S) == 8)
    got = ks.spike_f64(c.view(), s);
  else
    got = ks.spike_f32(c.view(), s);
  EXPECT_EQ(got, argmax(V, c.T)) << ks.name << " N " << N;
  EXPECT_EQ(c.V, V) << ks.name << " N " << N;
  if constexpr (sizeof(S) == 8) {
    // The same spike from the stored Gram column: the column is the spike pass's sums,
    // and the pass from it gives the same voltages and the same next neuron.
    std::vector<double> col(static_cast<std::size_t>(N), -1.0), expect_col;
    for (long k = 0; k < N; ++k) expect_col.push_back(c.column_sum(k, g.data()));
    ks.gram_column_f64(c.view(), g.data(), col.data());
    EXPECT_EQ(col, expect_col) << ks.name << " N " << N << " m " << m;
    std::vector<double> Vg = V_before_spike;
    kernels::GramSpikePass gs;
    gs.V = Vg.data();
    gs.T = c.T.data();
    gs.col = col.data();
    gs.N = N;
    EXPECT_EQ(ks.spike_gram_f64(gs), got) << ks.name << " N " << N;
    EXPECT_EQ(Vg, V) << ks.name << " N " << N;
  }
}

class NetworkKernels : public ::testing::Test {
 protected:
  std::string before_ = isa_level();
  ~NetworkKernels() override { set_isa_level(before_); }
};

}  // namespace

TEST_F(NetworkKernels, EveryLevelMatchesTheScalarDefinitionBitForBit) {
  ASSERT_FALSE(isa_levels().empty());
  for (const std::string& level : isa_levels()) {
    set_isa_level(level);
    const kernels::KernelSet& ks = kernels::active_kernels();
    ASSERT_EQ(std::string(ks.name), level);
    for (long N : {1L, 5L, 8L, 9L, 16L, 23L, 40L, 67L, 350L})
      for (int m : {2, 6, 12})
        for (bool extras : {false, true}) {
          check_level<double>(ks, N, m, extras);
          check_level<float>(ks, N, m, extras);
        }
  }
}

// The Gram spike pass keeps several arg-max chains side by side: a tie between neurons in
// different chains and lanes must still go to the smallest index, as one chain gives.
TEST_F(NetworkKernels, GramSpikeTiesAcrossChainsGoToTheSmallestIndex) {
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> uniform(-1.0, 0.5);
  for (const std::string& level : isa_levels()) {
    set_isa_level(level);
    const kernels::KernelSet& ks = kernels::active_kernels();
    for (long N : {16L, 17L, 35L, 64L, 350L}) {
      const std::vector<std::vector<long>> ties = {{5, 2}, {13, 6, 9}, {N - 1, 3}, {N - 1, N - 2}, {11, 7, 15, 4}};
      for (const std::vector<long>& tie : ties) {
        std::vector<double> V(N), T(N, 1.0), col(N);
        for (long k = 0; k < N; ++k) V[k] = 1.0 + uniform(gen), col[k] = 0.25 * uniform(gen);
        for (long k : tie) V[k] = 3.0, col[k] = 0.5;  // the same largest margin, 1.5
        std::vector<double> expect_V(N);
        for (long k = 0; k < N; ++k) expect_V[k] = V[k] - col[k];
        kernels::GramSpikePass a;
        a.V = V.data();
        a.T = T.data();
        a.col = col.data();
        a.N = N;
        EXPECT_EQ(ks.spike_gram_f64(a), *std::min_element(tie.begin(), tie.end())) << level << " N " << N;
        EXPECT_EQ(V, expect_V) << level << " N " << N;
      }
    }
  }
}

TEST_F(NetworkKernels, NoNeuronAboveThresholdGivesMinusOne) {
  for (const std::string& level : isa_levels()) {
    set_isa_level(level);
    Case<double> c(20, 6, 1);
    for (auto& t : c.T) t = 1e9;
    kernels::SpikePass<double> s;
    s.V = c.V.data();
    s.T = c.T.data();
    s.g = c.w.data();
    EXPECT_EQ(kernels::active_kernels().spike_f64(c.view(), s), -1) << level;
  }
}

TEST_F(NetworkKernels, UnknownLevelIsAnInvalidArgument) {
  EXPECT_THROW(set_isa_level("avx9"), InvalidArgument);
  EXPECT_EQ(isa_level(), before_);
}

// gemv_add against Eigen's own product, which it replaces: the same bits, column blocks
// (128 columns and more, taken two at a time) and the row tails (rows not a multiple of
// the lanes) included.
TEST_F(NetworkKernels, GemvAddEqualsEigensProductAtEveryLevel) {
  std::mt19937_64 gen(11);
  std::normal_distribution<double> normal;
  for (const std::string& level : isa_levels()) {
    set_isa_level(level);
    const kernels::KernelSet& ks = kernels::active_kernels();
    // Row counts for every remainder after the eight-vector chunks at each width; column
    // counts with an even and an odd number of blocks (16 columns each; 4 from 4000 rows).
    for (long rows : {2L, 3L, 5L, 9L, 12L, 17L, 29L, 33L, 64L, 350L, 4001L})
      for (long cols : {0L, 1L, 4L, 12L, 127L, 128L, 136L, 144L, 350L}) {
        if (rows > 1000 && cols > 12 && cols < 136) continue;  // keep the large case small
        Mat A(rows, cols);
        Vec x(cols), out(rows);
        for (long k = 0; k < A.size(); ++k) A.data()[k] = normal(gen);
        for (long k = 0; k < cols; ++k) x(k) = normal(gen);
        for (long k = 0; k < rows; ++k) out(k) = normal(gen);
        for (double alpha : {1.0, -0.7}) {
          Vec expect = out;
          expect.noalias() += alpha * A * x;
          Vec got = out;
          kernels::ColumnMajorProduct p;
          p.A = A.data();
          p.rows = rows;
          p.cols = cols;
          p.x = x.data();
          p.alpha = alpha;
          p.out = got.data();
          ks.gemv_add(p);
          for (long i = 0; i < rows; ++i)
            ASSERT_EQ(got(i), expect(i)) << level << " rows " << rows << " cols " << cols << " alpha " << alpha
                                         << " row " << i;
        }
      }
  }
}

// transposed_gemv against Eigen's G.transpose() * x (row-major dot products in packets
// of two, as this file is compiled): the same bits at every level, for odd and even m
// and neuron counts that leave every tail, signed zeros included.
TEST_F(NetworkKernels, TransposedGemvEqualsEigensProductAtEveryLevel) {
  if (Eigen::internal::packet_traits<double>::size != 2)  // then the network keeps Eigen's own product
    GTEST_SKIP() << "this build's Eigen packets are not two doubles: the kernel is not used";
  std::mt19937_64 gen(17);
  std::normal_distribution<double> normal;
  for (const std::string& level : isa_levels()) {
    set_isa_level(level);
    const kernels::KernelSet& ks = kernels::active_kernels();
    for (long m : {1L, 2L, 3L, 4L, 7L, 12L, 13L})
      for (long N : {2L, 3L, 5L, 8L, 9L, 17L, 350L}) {
        Mat G(m, N);
        Vec x(m);
        for (long k = 0; k < G.size(); ++k) G.data()[k] = k % 11 == 3 ? -0.0 : normal(gen);
        for (long k = 0; k < m; ++k) x(k) = k == 1 ? -0.0 : normal(gen);
        const Vec expect = G.transpose() * x;
        const Mat Gt = G.transpose();
        Vec got(N);
        kernels::TransposedProduct p;
        p.Gt = Gt.data();
        p.N = N;
        p.m = m;
        p.x = x.data();
        p.out = got.data();
        ks.transposed_gemv(p);
        for (long i = 0; i < N; ++i)
          ASSERT_EQ(std::memcmp(&got(i), &expect(i), sizeof(double)), 0)
              << level << " m " << m << " N " << N << " neuron " << i << ": " << got(i) << " vs " << expect(i);
      }
  }
}

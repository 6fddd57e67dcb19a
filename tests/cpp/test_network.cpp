#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include "scenarios.hpp"
#include "snnctrl/closed_loop.hpp"
#include "snnctrl/network.hpp"
#include "snnctrl/network_isa.hpp"

using namespace snnctrl;

TEST(PaperWeights, LowRankIdentities) {
  const Scenario s = fixtures::rendezvous(10, 30);
  const Decoders d = draw_decoders(s, 3);
  Mat K = Mat::Random(6, 3), Kc = Mat::Random(3, 6);
  const double lam = 0.01, mu = 0.5;
  const auto w = paper_weights(s.model.A, s.model.B, s.model.C, K, Kc, d.D, d.Dbar, lam, mu);
  const Mat Dt = d.D.transpose();
  EXPECT_LT((w.Omega_s - Dt * (s.model.A + lam * Mat::Identity(6, 6)) * d.D).norm(), 1e-12);
  // The regrouped slow drive of docs/theory.md section 6 equals the sum of the paper's terms.
  Mat G(12, 30);
  G << d.D, d.Dbar;
  Mat L = Mat::Zero(12, 12);
  L.topLeftCorner(6, 6) = s.model.A + lam * Mat::Identity(6, 6) - K * s.model.C - s.model.B * Kc;
  L.topRightCorner(6, 6) = s.model.B * Kc;
  const Mat lowrank = G.transpose() * L * G;
  const Mat paper = w.Omega_s + w.Omega_c + w.Omega_bar + w.Omega_k;
  EXPECT_LT((lowrank - paper).norm(), 1e-12 * paper.norm());
  // Fast weights of the stacked decoder: Omega_f + Omegabar_f with a single mu lambda^2.
  const Mat fast = -(G.transpose() * G + mu * lam * lam * Mat::Identity(30, 30));
  EXPECT_LT((fast - (w.Omega_f + w.Omega_bar_f + mu * lam * lam * Mat::Identity(30, 30))).norm(), 1e-12);
  EXPECT_LT((w.D_u - (-Kc * (d.D - d.Dbar))).norm(), 1e-14);
  EXPECT_LT((w.F_k - Dt * K).norm(), 1e-14);
  EXPECT_LT((w.F - Dt * s.model.B).norm(), 1e-14);
}

TEST(Thresholds, Equation7) {
  Mat G(2, 3);
  G << 1, 0, 2, 0, 3, 1;
  const Vec T = spike_thresholds(G, 0.1, 0.5, 0.2, 2.0);
  EXPECT_NEAR(T(0), (1 + 0.2 * 0.1 + 0.5 * 0.01) / 2, 1e-15);
  EXPECT_NEAR(T(1), (9 + 0.02 + 0.005) / 2, 1e-15);
  EXPECT_NEAR(T(2), (5 + 0.02 + 0.005) / 2, 1e-15);
  EXPECT_NEAR(spike_thresholds(G, 0.1, 0.5, 0.2, 6.0)(0), (1 + 0.025) / 6, 1e-15);
}

namespace {
void expect_same_run(const SimulationResult& a, const SimulationResult& b, double tol) {
  ASSERT_EQ(a.x.rows(), b.x.rows());
  EXPECT_LT((a.x - b.x).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((a.x_hat - b.x_hat).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((a.u - b.u).cwiseAbs().maxCoeff(), tol);
}
}  // namespace

class FastEqualsDense : public ::testing::TestWithParam<std::tuple<std::string, SpikeMode>> {};

namespace {
void expect_fast_equals_dense(Scenario s, const std::string& method) {
  const auto fast = simulate(s, method, 11);
  s.network.dense_reference = true;
  const auto dense = simulate(s, method, 11);
  expect_same_run(fast, dense, 1e-9);
  EXPECT_EQ(fast.spike_steps, dense.spike_steps);
  EXPECT_EQ(fast.spike_neurons, dense.spike_neurons);
  EXPECT_GT(fast.spike_steps.size(), 10u);
}
}  // namespace

TEST_P(FastEqualsDense, SameTrajectoryAndSpikes) {
  const auto [method, mode] = GetParam();
  Scenario s = fixtures::workbench(250, 40);
  s.network.spike_mode = mode;
  if (mode == SpikeMode::PaperCode) {
    s.network.fast_weights = FastWeights::PaperCode;
    s.network.D_scale = 0.25;
    s.network.threshold_divisor = 6;
  }
  expect_fast_equals_dense(s, method);
}

// The desired state as an input: the held control current (Drive::L_held) also matches.
TEST(FastEqualsDenseInput, SameTrajectoryAndSpikes) {
  Scenario s = fixtures::workbench(250, 40);
  s.network.desired_state = DesiredState::Input;
  expect_fast_equals_dense(s, "snn-lqr-msif");
}

INSTANTIATE_TEST_SUITE_P(Methods, FastEqualsDense,
                         ::testing::Combine(::testing::Values("snn-lqr-msif", "snn-msif+lqr"),
                                            ::testing::Values(SpikeMode::Impulse, SpikeMode::PaperCode)));

TEST(Network, ImpulseSpikeResetsByFastColumn) {
  NetworkConfig cfg;
  cfg.N = 3;
  cfg.lam = 0.1;
  cfg.mu = 0.2;
  cfg.nu = 0.0;
  Mat G(1, 3);
  G << 1.0, 0.5, -1.0;
  const Vec T = spike_thresholds(G, cfg.lam, cfg.mu, cfg.nu, 2.0);
  SpikeCodingNetwork net(cfg, G, T, 0.01, 1);
  net.set_rates(Vec::Zero(3));
  // A constant drive c that pushes the decoded target up. Greedy rule: the neuron with
  // the largest V_i - T_i (the largest drop of the coding loss) fires first.
  Drive d{Vec::Constant(1, 60.0), Mat::Zero(1, 1)};
  const double h = 0.01, V0 = 60.0 * h * std::exp(-0.1 * h);  // exact leaky integral of c
  const double margin0 = (1 - std::exp(-0.1 * h)) / 0.1 * 60.0 - T(0);
  const double margin1 = 0.5 * (1 - std::exp(-0.1 * h)) / 0.1 * 60.0 - T(1);
  (void)V0;
  ASSERT_GT(margin1, margin0);
  net.step(d, 1);
  ASSERT_FALSE(net.last_spikes().empty());
  EXPECT_EQ(net.last_spikes()[0], 1);
  EXPECT_EQ(std::count(net.last_spikes().begin(), net.last_spikes().end(), 2), 0);  // kernel -1 never
  // Each spike adds exactly 1 to r and its kernel to the decoded value.
  const double spikes0 = std::count(net.last_spikes().begin(), net.last_spikes().end(), 0);
  EXPECT_NEAR(net.r()(0), spikes0, 1e-15);
  double decoded = 0;
  for (int i : net.last_spikes()) decoded += G(0, i);
  EXPECT_NEAR(net.decoded()(0), decoded, 1e-15);
  // After the greedy loop no neuron is above threshold.
  for (int i = 0; i < 3; ++i) EXPECT_LE(net.V()(i), T(i));
}

TEST(Network, SilencedNeuronsNeverSpikeAgain) {
  Scenario s = fixtures::rendezvous(300, 60);
  Silencing ev;
  ev.t = 10.0;
  ev.fraction = 0.5;
  s.network.silencing = {ev};
  Silencing ev2;
  ev2.t = 20.0;
  ev2.neurons = {0, 1, 2};
  s.network.silencing.push_back(ev2);
  const auto r = simulate(s, "snn-lqr-msif", 5);
  std::set<int> after10, after20;
  std::set<int> before;
  for (size_t j = 0; j < r.spike_steps.size(); ++j) {
    if (r.spike_steps[j] < 100) before.insert(r.spike_neurons[j]);
    if (r.spike_steps[j] >= 100) after10.insert(r.spike_neurons[j]);
    if (r.spike_steps[j] >= 200) after20.insert(r.spike_neurons[j]);
  }
  EXPECT_LE(after10.size(), 30u);  // at most the half left active
  for (int i : {0, 1, 2}) EXPECT_EQ(after20.count(i), 0u);
  EXPECT_GT(before.size(), after10.size());
  // Silenced neurons spike no more, yet the run stays finite and the loop keeps working.
  EXPECT_TRUE(r.x.allFinite());
}

TEST(Network, SpikeCapStopsARunawayNetwork) {
  Scenario s = fixtures::workbench(50, 40);
  s.network.max_spikes_per_step = 1;
  s.network.D_scale = 1e-4;  // tiny kernels: many spikes needed at once
  s.network.mu = 0;
  s.network.nu = 0;
  try {
    simulate(s, "snn-lqr-msif", 1);
    FAIL() << "expected SimulationDiverged";
  } catch (const SimulationDiverged& e) {
    EXPECT_NE(std::string(e.what()).find("snn-lqr-msif"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("max_spikes_per_step"), std::string::npos);
  }
}

// The per-step divergence check: the first non-finite voltage (inf or NaN) by index, in
// both precisions, at every instruction-set level (the scan is a per-level kernel),
// wherever it sits relative to the vectorised pass (first, middle, last).
TEST(Network, FirstNonFiniteVoltageFindsTheFirstBadIndex) {
  const std::string level = isa_level();
  for (const std::string& l : isa_levels()) {
    set_isa_level(l);
    for (Precision p : {Precision::Float64, Precision::Float32}) {
      NetworkConfig cfg;
      cfg.N = 37;
      cfg.lam = 0.1;
      cfg.mu = 0.2;
      cfg.precision = p;
      const Mat G = Mat::Constant(2, cfg.N, 0.5);
      const Vec T = spike_thresholds(G, cfg.lam, cfg.mu, cfg.nu, 2.0);
      SpikeCodingNetwork net(cfg, G, T, 0.01, 1);
      SpikeCodingNetwork::State st = net.save();
      st.V.setConstant(0.25);
      net.restore(st);
      EXPECT_EQ(net.first_non_finite_voltage(), -1);
      const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
      for (long k : {0L, 17L, 36L})
        for (double bad : {inf, -inf, nan}) {
          SpikeCodingNetwork::State s2 = st;
          s2.V(k) = bad;
          if (k < 36) s2.V(36) = nan;  // a later bad value must not be reported first
          net.restore(s2);
          EXPECT_EQ(net.first_non_finite_voltage(), k) << l << " precision " << static_cast<int>(p) << " value " << bad;
        }
      st.V.setConstant(3e38);  // large but finite in both precisions
      net.restore(st);
      EXPECT_EQ(net.first_non_finite_voltage(), -1) << l;
    }
  }
  set_isa_level(level);
}

// Exact greedy resolution with deferred spike updates (network_lazy.hpp) against the eager
// passes: the same trajectory, estimates, commands and spikes, bit for bit, in both
// precisions, through silencing, an outlier burst (the fallback to eager passes) and the
// spike cap.
#include <gtest/gtest.h>

#include <cstring>

#include "scenarios.hpp"
#include "snnctrl/closed_loop.hpp"
#include "snnctrl/types.hpp"
#include "snnctrl/network_isa.hpp"
#include "snnctrl/network_lazy.hpp"

namespace snnctrl {
namespace {

// Runs s with every network eager and with every network lazy, at every instruction-set
// level this CPU has (the deferred updates go through the level's kernels).
std::vector<SimulationResult> run_both(const Scenario& s, const std::string& method, std::uint64_t seed) {
  const long saved = lazy_greedy_min_neurons();
  const std::string level = isa_level();
  std::vector<SimulationResult> out;
  for (const std::string& l : isa_levels()) {
    set_isa_level(l);
    for (long min_n : {1L << 40, 0L}) {
      set_lazy_greedy_min_neurons(min_n);
      out.push_back(simulate(s, method, seed));
    }
  }
  set_lazy_greedy_min_neurons(saved);
  set_isa_level(level);
  return out;
}

bool same_bits(const Mat& a, const Mat& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

// Every run equals the first (eager at the baseline level).
void expect_identical(const std::vector<SimulationResult>& runs) {
  const SimulationResult& e = runs.front();
  for (std::size_t k = 1; k < runs.size(); ++k) {
    const SimulationResult& r = runs[k];
    EXPECT_TRUE(same_bits(e.x, r.x)) << "run " << k;
    EXPECT_TRUE(same_bits(e.x_hat, r.x_hat)) << "run " << k;
    EXPECT_TRUE(same_bits(e.u, r.u)) << "run " << k;
    EXPECT_EQ(e.spike_steps, r.spike_steps) << "run " << k;
    EXPECT_EQ(e.spike_neurons, r.spike_neurons) << "run " << k;
  }
}

class LazyEqualsEager : public ::testing::TestWithParam<Precision> {};

TEST_P(LazyEqualsEager, RendezvousWithNoise) {
  Scenario s = fixtures::rendezvous(400, 350);  // 350 = 10 full blocks and a partial one
  s.network.precision = GetParam();
  const auto r = run_both(s, "snn-lqr-msif", 3);
  expect_identical(r);
  EXPECT_GT(r.front().spike_steps.size(), 100u);
}

TEST_P(LazyEqualsEager, SilencingAndOutlierBurst) {
  Scenario s = fixtures::rendezvous(300, 700);
  s.network.precision = GetParam();
  Silencing ev;
  ev.t = 10.0;
  ev.fraction = 0.4;
  s.network.silencing.push_back(ev);
  s.noise.outliers.push_back(Outlier{15.0, 300.0});  // hundreds of spikes in one step
  const auto r = run_both(s, "snn-lqr-msif", 5);
  expect_identical(r);
  std::size_t burst = 0, run = 0;
  for (std::size_t k = 1; k < r.front().spike_steps.size(); ++k) {
    run = r.front().spike_steps[k] == r.front().spike_steps[k - 1] ? run + 1 : 0;
    burst = std::max(burst, run + 1);
  }
  EXPECT_GT(burst, 50u);  // the burst did happen: the lazy search gave up to eager passes
}

// A spike that lifts a neuron the step's drive had left below threshold (opposite
// decoders, in blocks far apart): that neuron is found only through the bound on what the
// step's earlier spikes changed, and the step ends with the eager voltages and spikes.
TEST_P(LazyEqualsEager, SpikeLiftsANeuronOfAnotherBlock) {
  const long N = 4096, a = 5, b = 3000;
  NetworkConfig cfg;
  cfg.N = static_cast<int>(N);
  cfg.lam = 0.1;
  cfg.mu = 0.05;
  cfg.precision = GetParam();
  Mat G = Mat::Zero(2, N);
  G(0, a) = 1.0;
  G(0, b) = -1.0;
  G(1, 77) = 0.3;  // a third neuron, never near threshold
  const Vec T = spike_thresholds(G, cfg.lam, cfg.mu, cfg.nu, 2.0);
  const long saved = lazy_greedy_min_neurons();
  std::vector<SpikeCodingNetwork> nets;
  for (long min_n : {1L << 40, 0L}) {
    set_lazy_greedy_min_neurons(min_n);
    nets.emplace_back(cfg, G, T, 0.01, 1);
  }
  set_lazy_greedy_min_neurons(saved);
  for (auto& net : nets) {
    SpikeCodingNetwork::State st = net.save();
    st.V.setZero();
    st.V(a) = 6.25;
    st.V(b) = -0.2;
    net.restore(st);
    net.step(Drive{Vec::Zero(2), Mat::Zero(2, 2)}, 1);
  }
  const auto& eager = nets[0];
  const auto& lazy = nets[1];
  ASSERT_GT(std::count(eager.last_spikes().begin(), eager.last_spikes().end(), b), 0);  // b did fire
  EXPECT_EQ(eager.last_spikes(), lazy.last_spikes());
  const Vec ve = eager.V(), vl = lazy.V();
  EXPECT_EQ(std::memcmp(ve.data(), vl.data(), sizeof(double) * N), 0);
  EXPECT_EQ(eager.r(), lazy.r());
}

TEST_P(LazyEqualsEager, WorkbenchBothMethods) {
  Scenario s = fixtures::workbench(300, 130);
  s.network.precision = GetParam();
  for (const char* method : {"snn-lqr-msif", "snn-msif+lqr"}) expect_identical(run_both(s, method, 7));
}

TEST_P(LazyEqualsEager, SpikeCapStopsBothAlike) {
  Scenario s = fixtures::rendezvous(200, 300);
  s.network.precision = GetParam();
  s.network.max_spikes_per_step = 3;
  s.noise.outliers.push_back(Outlier{5.0, 300.0});
  std::string eager_error, lazy_error;
  const long saved = lazy_greedy_min_neurons();
  for (long min_n : {1L << 40, 0L}) {
    set_lazy_greedy_min_neurons(min_n);
    try {
      simulate(s, "snn-lqr-msif", 2);
    } catch (const SimulationDiverged& e) {
      (min_n ? eager_error : lazy_error) = e.what();
    }
  }
  set_lazy_greedy_min_neurons(saved);
  EXPECT_FALSE(eager_error.empty());
  EXPECT_EQ(eager_error, lazy_error);
}

INSTANTIATE_TEST_SUITE_P(Precisions, LazyEqualsEager, ::testing::Values(Precision::Float64, Precision::Float32));

}  // namespace
}  // namespace snnctrl

// The covariance memo (covariance_memo.hpp) changes no bit: every method's run, with the
// memo on and the filter's record made by another seed first, equals the run without it.
#include <gtest/gtest.h>

#include <string>

#include "scenarios.hpp"
#include "snnctrl/closed_loop.hpp"
#include "snnctrl/covariance_memo.hpp"
#include "snnctrl/methods.hpp"

using namespace snnctrl;

namespace {

struct MemoOn {  // the memo for one test, off again afterwards
  explicit MemoOn(std::size_t bytes = 64u << 20) { covariance_memo::configure(bytes); }
  ~MemoOn() { covariance_memo::configure(0); }
};

void expect_same(const SimulationResult& a, const SimulationResult& b, const std::string& what) {
  EXPECT_TRUE(a.x == b.x) << what;
  EXPECT_TRUE(a.x_hat == b.x_hat) << what;
  EXPECT_TRUE(a.u == b.u) << what;
  EXPECT_TRUE(a.P_diag == b.P_diag) << what;
  EXPECT_EQ(a.spike_neurons, b.spike_neurons) << what;
  EXPECT_EQ(a.spike_steps, b.spike_steps) << what;
}

Scenario paper_code(Scenario s) {
  s.estimator.integrator = FilterIntegrator::PaperCodeRk4;
  s.network.spike_mode = SpikeMode::PaperCode;
  return s;
}

}  // namespace

TEST(CovarianceMemo, EveryMethodGivesTheSameBitsAsWithoutIt) {
  const std::vector<std::pair<std::string, Scenario>> cases = {
      {"workbench", fixtures::workbench(300)},
      {"rendezvous", fixtures::rendezvous(200)},
      {"rendezvous paper-code", paper_code(fixtures::rendezvous(200))}};
  for (const auto& [name, s] : cases) {
    for (const auto& m : method_names()) {
      const std::string what = name + ", " + m;
      covariance_memo::configure(0);
      SimulationResult plain;
      try {
        plain = simulate(s, m, 3);
      } catch (const InvalidArgument&) {
        continue;  // a method this scenario does not support
      }
      MemoOn on;
      simulate(s, m, 8);  // makes the filter's record
      const CovarianceMemoStats before = covariance_memo::stats();
      const SimulationResult memo = simulate(s, m, 3);
      const CovarianceMemoStats after = covariance_memo::stats();
      expect_same(plain, memo, what);
      const bool sif = method_info(m).estimator == EstimatorKind::SIF;
      // The SIF's gain reads the innovation: never from a record.
      EXPECT_EQ(after.read_steps - before.read_steps, sif ? 0 : s.steps) << what;
    }
  }
}

// Methods share records where their filters advance P alike (the same key) and never
// where they do not: LQG's sampled update and snn-lqg's Kalman-Bucy flow start from the
// same P0 under the same filter settings. Every method after every other, records kept.
TEST(CovarianceMemo, MethodsInAnyOrderReadOnlyTheirOwnSequences) {
  const std::vector<Scenario> scenarios = {fixtures::workbench(120), paper_code(fixtures::rendezvous(120))};
  for (const Scenario& s : scenarios) {
    std::vector<std::pair<std::string, SimulationResult>> plain;
    covariance_memo::configure(0);
    for (const auto& m : method_names()) {
      try {
        plain.emplace_back(m, simulate(s, m, 2));
      } catch (const InvalidArgument&) {
      }
    }
    MemoOn on;
    for (int round = 0; round < 2; ++round)
      for (const auto& [m, r] : plain) expect_same(r, simulate(s, m, 2), s.name + ", " + m + ", round " + std::to_string(round));
    EXPECT_GT(covariance_memo::stats().read_steps, 0);
  }
}

TEST(CovarianceMemo, ALongerRunReadsTheShorterRecordThenRecordsTheRest) {
  const Scenario longer = fixtures::rendezvous(300);
  Scenario shorter = longer;
  shorter.steps = 120;
  covariance_memo::configure(0);
  const SimulationResult plain = simulate(longer, "lqr-msif", 5);
  MemoOn on;
  simulate(shorter, "lqr-msif", 1);
  CovarianceMemoStats s0 = covariance_memo::stats();
  expect_same(plain, simulate(longer, "lqr-msif", 5), "longer after shorter");
  CovarianceMemoStats s1 = covariance_memo::stats();
  EXPECT_EQ(s1.read_steps - s0.read_steps, 120);
  EXPECT_EQ(s1.computed_steps - s0.computed_steps, 180);
  // The longer record replaced the shorter one: a third run reads all 300 steps.
  expect_same(plain, simulate(longer, "lqr-msif", 5), "third run");
  EXPECT_EQ(covariance_memo::stats().read_steps - s1.read_steps, 300);
  EXPECT_EQ(covariance_memo::stats().tracks, 1);
}

TEST(CovarianceMemo, AnotherP0OrModelIsAnotherRecordAndTheLimitHolds) {
  Scenario a = fixtures::rendezvous(200);
  Scenario b = a;
  b.P0 *= 2.0;
  Scenario c = a;
  c.estimator.model_scale = 0.9;
  {
    MemoOn on;
    for (const Scenario* s : {&a, &b, &c}) simulate(*s, "lqg", 1);
    EXPECT_EQ(covariance_memo::stats().tracks, 3);
    const std::size_t one = covariance_memo::stats().bytes / 3;
    covariance_memo::configure(2 * one);  // room for two: the least recently used goes
    EXPECT_EQ(covariance_memo::stats().tracks, 2);
    EXPECT_LE(covariance_memo::stats().bytes, 2 * one);
    covariance_memo::configure(one / 2);  // a record larger than the limit is not kept
    EXPECT_EQ(covariance_memo::stats().tracks, 0);
    simulate(a, "lqg", 1);
    EXPECT_EQ(covariance_memo::stats().tracks, 0);
  }
  EXPECT_FALSE(covariance_memo::enabled());
  EXPECT_EQ(covariance_memo::stats().tracks, 0);
}

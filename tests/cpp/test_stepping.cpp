// The stepping plant and controller (stepping.hpp): simulate is their loop, a refused
// state changes nothing, a diverged instance stays diverged, and the interrupt is polled.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>

#include "scenarios.hpp"
#include "snnctrl/closed_loop.hpp"
#include "snnctrl/stepping.hpp"

using namespace snnctrl;

namespace {

std::shared_ptr<const Scenario> shared(const Scenario& s) { return std::make_shared<const Scenario>(s); }

}  // namespace

TEST(Stepping, TheLoopIsSimulateBitForBit) {
  const Scenario s = fixtures::workbench(60);
  for (const char* m : {"lqg", "snn-lqr-msif"}) {
    const SimulationResult r = simulate(s, m, 5);
    SteppingPlant plant(shared(s), 5);
    SteppingController ctrl(shared(s), m, 5);
    for (long k = 0;; ++k) {
      const Vec u = ctrl.control(&plant.x());
      ASSERT_EQ(Vec(r.x.row(k).transpose()), plant.x()) << m << " step " << k;
      ASSERT_EQ(Vec(r.x_hat.row(k).transpose()), ctrl.x_hat()) << m << " step " << k;
      ASSERT_EQ(Vec(r.u.row(k).transpose()), u) << m << " step " << k;
      if (k == s.steps) break;
      ctrl.update(plant.step(u), u);
    }
  }
}

TEST(Stepping, ARefusedControllerStateChangesNothing) {
  const Scenario s = fixtures::workbench(60);
  SteppingController ctrl(shared(s), "snn-lqr-msif", 1);
  const Vec zero = Vec::Zero(1);
  ctrl.update(zero, ctrl.control(nullptr));
  const std::string early = ctrl.get_state();
  for (int j = 0; j < 4; ++j) ctrl.update(zero, ctrl.control(nullptr));
  const std::string now = ctrl.get_state();
  std::string bad = early;
  bad.replace(bad.size() - 32, 32, std::string(32, '\0'));  // the network's last generator: all zero
  EXPECT_THROW(ctrl.set_state(bad), InvalidArgument);
  EXPECT_THROW(ctrl.set_state(early + "x"), InvalidArgument);
  EXPECT_TRUE(ctrl.get_state() == now);
  EXPECT_EQ(ctrl.k(), 5);
}

TEST(Stepping, ADivergedControllerRefusesFurtherStepsWithTheSameStep) {
  const Scenario s = fixtures::workbench(60);
  SteppingController ctrl(shared(s), "lqg", 1);
  const Vec huge = Vec::Constant(1, 1e308), zero = Vec::Zero(1);
  long step = -1;
  try {
    ctrl.update(huge, zero);
  } catch (const SimulationDiverged& e) {
    step = e.step();
  }
  ASSERT_EQ(step, 1);
  try {
    ctrl.update(zero, zero);
    ADD_FAILURE() << "a diverged controller stepped";
  } catch (const SimulationDiverged& e) {
    EXPECT_EQ(e.step(), 1);
    EXPECT_EQ(e.why(), "|x_hat| exceeds divergence_limit");
  }
  EXPECT_THROW(ctrl.control(nullptr), SimulationDiverged);
  EXPECT_EQ(ctrl.k(), 1);
}

TEST(Stepping, SimulatePollsTheInterruptAboutEvery100Ms) {
  const Scenario s = fixtures::workbench(400000, 2000);  // seconds of work
  struct Stop {};
  int calls = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double first = 0;
  EXPECT_THROW(simulate(s, "snn-lqr-msif", 1, nullptr, 0, false,
                        [&] {
                          if (++calls == 1)
                            first = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                          if (calls == 2) throw Stop{};
                        }),
               Stop);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(first, 0.09);
  EXPECT_LT(first, 0.4);  // a loaded machine: the first poll after 100 ms of work
  EXPECT_LT(total, 0.8);  // the second poll about 100 ms later stops it
}

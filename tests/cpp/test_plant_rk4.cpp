// The published code's plant RK4 over arrays against the Eigen expressions it replaced.
#include <gtest/gtest.h>

#include "scenarios.hpp"
#include "snnctrl/lti.hpp"
#include "snnctrl/plant.hpp"

using namespace snnctrl;

TEST(PlantPaperCodeRk4, EqualsTheEigenExpressionsBitForBit) {
  for (const Scenario& base : {fixtures::workbench(), fixtures::rendezvous()}) {
    Scenario s = base;
    s.noise.process = ProcessNoiseModel::PaperCodeRk4;
    s.noise.Q = 1e-3 * Mat::Identity(s.model.nx(), s.model.nx());
    const Mat &A = s.model.A, &B = s.model.B;
    const Mat Lq = psd_factor(s.noise.Q);
    Plant plant(s, 5);
    Rng inputs(9, Stream::DecoderD);
    for (int k = 0; k < 200; ++k) {
      const Vec u = inputs.normal_matrix(s.model.nu(), 1).col(0);
      const Plant::State before = plant.save();
      Rng rng(0, Stream::PlantNoise);
      rng.set_state(before.process_rng);
      const Vec& x = before.x;
      auto f = [&](const Vec& xs, const Vec& w) -> Vec { return A * xs + B * u + w; };
      const double dt = s.dt;
      const Vec k1 = dt * f(x, Lq * rng.normal_vector(x.size()));
      const Vec k2 = dt * f(x + 0.5 * k1, Lq * rng.normal_vector(x.size()));
      const Vec k3 = dt * f(x + 0.5 * k2, Lq * rng.normal_vector(x.size()));
      const Vec k4 = dt * f(x + k3, Lq * rng.normal_vector(x.size()));
      const Vec expected = x + (k1 + 2 * k2 + 2 * k3 + k4) / 6.0;
      plant.step(u);
      for (long i = 0; i < x.size(); ++i) ASSERT_EQ(plant.x()(i), expected(i)) << s.name << " step " << k;
      ASSERT_EQ(plant.save().process_rng, rng.state());
    }
  }
}

// The linear plant's ZOH step and its measurement over arrays against the Eigen
// expressions they replaced, bit for bit (outliers included; one-output plants keep the
// expression itself).
#include <gtest/gtest.h>

#include "scenarios.hpp"
#include "snnctrl/lti.hpp"
#include "snnctrl/plant.hpp"

using namespace snnctrl;

TEST(PlantZohStep, StepAndMeasurementEqualTheEigenExpressionsBitForBit) {
  for (const Scenario& base : {fixtures::workbench(), fixtures::rendezvous()}) {
    Scenario s = base;
    s.noise.process = ProcessNoiseModel::ZohSpectralDensity;
    s.noise.Q = 1e-3 * Mat::Identity(s.model.nx(), s.model.nx());
    // Factors on 40 steps (the measurement's scale path): large, so that the noise term
    // dominates the sum and a different rounding of it shows; values whose products round.
    for (int j = 0; j < 40; ++j) s.noise.outliers.push_back({(3 + 5 * j) * s.dt, 1000.0 + 37.3 * j});
    const auto d = zoh(s.model.A, s.model.B, s.dt);
    const Mat Lq = psd_factor(process_noise_covariance(s.model.A, s.noise.Q, s.dt)), Lr = psd_factor(s.noise.R);
    Plant plant(s, 5);
    Rng inputs(9, Stream::DecoderD);
    for (int k = 0; k < 200; ++k) {
      const Plant::State before = plant.save();
      Rng sensor(0, Stream::SensorNoise);
      sensor.set_state(before.sensor_rng);
      double f = 1.0;
      for (const Outlier& o : s.noise.outliers)
        if (s.outlier_step(o) == k) f *= o.factor;
      const Vec z_expected = s.model.C * before.x + f * (Lr * sensor.normal_vector(s.model.C.rows()));
      const Vec z = plant.measure();
      for (long i = 0; i < z.size(); ++i) ASSERT_EQ(z(i), z_expected(i)) << s.name << " measurement, step " << k;
      const Vec u = inputs.normal_matrix(s.model.nu(), 1).col(0);
      Rng process(0, Stream::PlantNoise);
      process.set_state(before.process_rng);
      const Vec expected = d.Ad * before.x + d.Bd * u + Lq * process.normal_vector(before.x.size());
      plant.step(u);
      for (long i = 0; i < expected.size(); ++i) ASSERT_EQ(plant.x()(i), expected(i)) << s.name << " step " << k;
      ASSERT_EQ(plant.save().process_rng, process.state());
      ASSERT_EQ(plant.save().sensor_rng, sensor.state());
    }
  }
}

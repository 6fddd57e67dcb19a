#include <gtest/gtest.h>

#include <cmath>

#include "snnctrl/filters.hpp"
#include "scenarios.hpp"
#include "snnctrl/network_scale.hpp"
#include "snnctrl/presets.hpp"
#include "snnctrl/riccati.hpp"

using namespace snnctrl;

namespace {
Scenario scalar_scenario(double a, double q, double r, double dt) {
  Scenario s;
  Mat A(1, 1), B(1, 1), C(1, 1);
  A << a;
  B << 1;
  C << 1;
  s.model = LinearModel(A, B, C);
  s.dt = dt;
  s.steps = 10;
  s.x0 = Vec::Zero(1);
  s.xhat0 = Vec::Zero(1);
  s.P0 = Mat::Constant(1, 1, 1.0);
  s.Qc = Mat::Identity(1, 1);
  s.Rc = Mat::Identity(1, 1);
  s.noise.Q = Mat::Constant(1, 1, q);
  s.noise.R = Mat::Constant(1, 1, r);
  s.estimator.measurement_density = MeasurementDensity::R;
  return s;
}
}  // namespace

TEST(KalmanBucy, ConvergesToClosedFormSteadyState) {
  // 0 = 2 a P + q - P^2 / r  =>  P = r (a + sqrt(a^2 + q / r))
  const double a = -0.5, q = 2.0, r = 0.3;
  const Scenario s = scalar_scenario(a, q, r, 0.05);
  Estimator kf(FilterKind::Kalman, s.model, s);
  for (int k = 0; k < 2000; ++k) kf.advance_covariance(kf.gain(Vec::Zero(1)));
  EXPECT_NEAR(kf.P()(0, 0), r * (a + std::sqrt(a * a + q / r)), 1e-12);
}

TEST(KalmanBucy, ExactFlowMatchesFineRk4) {
  const LinearModel di = double_integrator();
  const Mat Q = 1e-3 * Mat::Identity(2, 2);
  const Mat S = di.C.transpose() * di.C / 1e-4;  // stiff: Rc = R dt
  Mat P0(2, 2);
  P0 << 0.1, 0, 0, 0.2;
  const RiccatiFlow flow(di.A, Q, S, 0.01);
  Mat P_rk = P0;
  for (int i = 0; i < 2000; ++i) P_rk = riccati_rk4(di.A, Q, S, P_rk, 0.01 / 2000);
  const Mat P_ex = flow.apply(P0);
  EXPECT_LT((P_ex - P_rk).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(RiccatiFlow, LyapunovStepIsTheEigenExpressionBitForBit) {
  // The written-out kernels (n <= 6) and the fallback (n >= 7) against F P F^T + D.
  Rng rng(3, Stream::PlantNoise);
  for (int n = 1; n <= 8; ++n)
    for (int trial = 0; trial < 20; ++trial) {
      const Mat F = rng.normal_matrix(n, n), P = rng.normal_matrix(n, n), D = rng.normal_matrix(n, n);
      const Mat want = F * P * F.transpose() + D, got = detail::lyapunov_step(F, P, D);
      // and the Joseph form's F P F^T + G R G^T, its second product evaluated first
      const Mat G = rng.normal_matrix(n, 3), R = rng.normal_matrix(3, 3);
      const Mat want_joseph = F * P * F.transpose() + G * R * G.transpose();
      const Mat got_joseph = detail::lyapunov_step(F, P, G * R * G.transpose());
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          ASSERT_EQ(got(i, j), want(i, j)) << "n = " << n << " (" << i << ", " << j << ")";
          ASSERT_EQ(got_joseph(i, j), want_joseph(i, j)) << "Joseph, n = " << n << " (" << i << ", " << j << ")";
        }
    }
}

TEST(Msif, InnovationVarianceDiagonalIsTheEigenExpressionBitForBit) {
  Rng rng(4, Stream::PlantNoise);
  for (int p = 1; p <= 4; ++p)
    for (int n = 1; n <= 9; ++n)
      for (int trial = 0; trial < 10; ++trial) {
        const Mat C = rng.normal_matrix(p, n), P = rng.normal_matrix(n, n), R = rng.normal_matrix(p, p);
        const Vec want = (C * P * C.transpose() + R).diagonal(), got = detail::innovation_variance_diagonal(C, P, R);
        for (int i = 0; i < p; ++i) ASSERT_EQ(got(i), want(i)) << "p = " << p << ", n = " << n << ", i = " << i;
      }
}

TEST(DiscreteKalman, ConvergesToScalarDare) {
  // x+ = a x + w (var qd), z = x + v (var r); DARE for the prior p: p = a^2 p r/(p+r) + qd
  Scenario s = scalar_scenario(-0.2, 0.5, 0.4, 0.1);
  s.estimator.time = FilterTime::Discrete;
  Estimator kf(FilterKind::Kalman, s.model, s);
  for (int k = 0; k < 500; ++k) kf.step(Vec::Zero(1), Vec::Zero(1), nullptr);
  const double ad = std::exp(-0.2 * 0.1), qd = 0.5 * (1 - std::exp(-0.4 * 0.1)) / 0.4, r = 0.4;
  // Solve ad^2 p r / (p + r) + qd = p  (quadratic in p)
  const double b = r - ad * ad * r - qd, c = -qd * r;
  const double p_prior = (-b + std::sqrt(b * b - 4 * c)) / 2;
  const double p_post = p_prior * r / (p_prior + r);
  EXPECT_NEAR(kf.P()(0, 0), p_post, 1e-12);
}

TEST(Msif, SaturationClipsToPseudoInverse) {
  const LinearModel cw = clohessy_wiltshire(398600.0, 6771.0);
  const Mat R = 1e-2 * Mat::Identity(3, 3);
  const Mat P = 1e-4 * Mat::Identity(6, 6);
  const Mat Cp = cw.C.completeOrthogonalDecomposition().pseudoInverse();
  // diag(Pzz)/delta = 0.0101/0.005 > 1: saturated, the gain is C^+.
  EXPECT_LT((msif_gain(cw.C, P, R, 0.005) - Cp).cwiseAbs().maxCoeff(), 1e-15);
  // Unsaturated: the ratio itself.
  const Mat K = msif_gain(cw.C, P, R, 0.1);
  EXPECT_NEAR(K(0, 0), 0.0101 / 0.1, 1e-15);
  EXPECT_NEAR(K(3, 0), 0.0, 1e-15);
  // The published case-2 bug clips only the first channel.
  const Mat Kb = msif_gain(cw.C, P, R, 0.0095, true);
  EXPECT_NEAR(Kb(0, 0), 1.0, 1e-15);
  EXPECT_NEAR(Kb(1, 1), 0.0101 / 0.0095, 1e-12);
  EXPECT_GT(Kb(2, 2), 1.0);
  const Vec v = saturate((Vec(3) << -3, 0.5, 2).finished());
  EXPECT_DOUBLE_EQ(v(0), -1);
  EXPECT_DOUBLE_EQ(v(1), 0.5);
  EXPECT_DOUBLE_EQ(v(2), 1);
}

TEST(Sif, GainFromInnovationMagnitude) {
  const LinearModel di = double_integrator();
  const Mat K = sif_gain(di.C, (Vec(1) << 0.002).finished(), 0.005);
  EXPECT_NEAR(K(0, 0), 0.4, 1e-15);
  EXPECT_NEAR(K(1, 0), 0.0, 1e-15);
}

TEST(ExactFilterPropagator, MatchesFineIntegration) {
  const LinearModel di = double_integrator();
  Mat K(2, 1);
  K << 2.0, 1.0;
  const double h = 0.05;
  const auto p = exact_filter_propagator(di.A, di.B, di.C, K, h);
  Vec x(2), u(1), z(1);
  x << 1.0, -0.5;
  u << 0.3;
  z << 0.2;
  Vec y = x;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    auto f = [&](const Vec& v) -> Vec { return (di.A - K * di.C) * v + di.B * u + K * z; };
    const double dt = h / n;
    const Vec k1 = f(y), k2 = f(y + dt / 2 * k1), k3 = f(y + dt / 2 * k2), k4 = f(y + dt * k3);
    y += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_LT((p.Phi_x * x + p.Phi_u * u + p.Phi_z * z - y).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(NetworkScale, TheFilterDareHasTheSteadyPriorCovariance) {
  Scenario s = fixtures::workbench();
  const auto d = zoh(s.model.A, s.model.B, s.dt);
  const Mat Qd = process_noise_covariance(s.model.A, s.noise.Q, s.dt);
  const Mat& C = s.model.C;
  const Mat X = steady_prior_covariance(d.Ad, C, Qd, s.noise.R, "test");
  const Mat Kx = d.Ad * X * C.transpose() * (C * X * C.transpose() + s.noise.R).inverse();
  const Mat res = d.Ad * X * d.Ad.transpose() - Kx * C * X * d.Ad.transpose() + Qd - X;
  EXPECT_LT(res.norm(), 1e-12 * X.norm());
}

TEST(NetworkScale, AutoScaleIsCovariantWithTheStateUnits) {
  // x' = T x: the jump of state j scales with T_j (T powers of two: exact arithmetic in
  // the transform, so only the solvers' rounding differs).
  Scenario s = fixtures::workbench();
  const Vec jump = tolerated_jump(s);
  Vec t(2);
  t << 1024.0, 1.0 / 64.0;
  Scenario u = s;
  const Mat T = t.asDiagonal(), Ti = t.cwiseInverse().asDiagonal();
  u.model = LinearModel(T * s.model.A * Ti, T * s.model.B, s.model.C * Ti);
  u.noise.Q = T * s.noise.Q * T;
  u.Qc = Ti * s.Qc * Ti;
  u.x0 = T * s.x0;
  u.xhat0 = T * s.xhat0;
  u.P0 = T * s.P0 * T;
  const Vec jump_u = tolerated_jump(u);
  for (long i = 0; i < 2; ++i) EXPECT_NEAR(jump_u(i) / (t(i) * jump(i)), 1.0, 1e-9);
  s.network.normalize_columns = true;  // decoder entries D_scale / sqrt(n)
  EXPECT_DOUBLE_EQ(auto_state_scale(s)(0),
                   std::exp2(std::floor(std::log2(jump(0) / (s.network.D_scale / std::sqrt(2.0))))));
}

TEST(NetworkScale, AutoRefusesWhatItCannotSizeAndSaysWhy) {
  Scenario s = fixtures::workbench();
  s.noise.Q.setZero();  // a marginal double integrator without process noise: no stable steady filter
  try {
    tolerated_jump(s);
    FAIL() << "expected a refusal";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("network.state_scale"), std::string::npos) << e.what();
  }
  s = fixtures::workbench();
  s.Qc *= 1e8;  // poles far beyond 1 / dt: the continuous design is unstable when sampled
  s.dt = 0.5;
  try {
    tolerated_jump(s);
    FAIL() << "expected a refusal";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("simulation.dt"), std::string::npos) << e.what();
  }
}

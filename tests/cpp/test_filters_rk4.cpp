// riccati_rk4 and the estimate's RK4 over plain arrays against the Eigen expressions they
// replaced: bit for bit.
#include <gtest/gtest.h>

#include "scenarios.hpp"
#include "snnctrl/filters.hpp"
#include "snnctrl/rng.hpp"

using namespace snnctrl;

namespace {
Mat reference_riccati_rk4(const Mat& A, const Mat& Q, const Mat& S, const Mat& P, double h) {
  auto f = [&](const Mat& p) -> Mat { return A * p + p * A.transpose() + Q - p * S * p; };
  const Mat k1 = h * f(P);
  const Mat k2 = h * f(P + 0.5 * k1);
  const Mat k3 = h * f(P + 0.5 * k2);
  const Mat k4 = h * f(P + k3);
  return P + (k1 + 2 * k2 + 2 * k3 + k4) / 6.0;
}
}  // namespace

TEST(RiccatiRk4, EqualsTheEigenExpressionBitForBit) {
  Rng draws(8, Stream::DecoderD);
  for (long n : {1, 2, 3, 5, 6, 7, 9}) {
    for (bool zero_S : {false, true}) {
      const Mat A = draws.normal_matrix(n, n);
      const Mat L = draws.normal_matrix(n, n);
      const Mat Q = 1e-3 * L * L.transpose();
      const Mat M = draws.normal_matrix(n, n);
      const Mat S = zero_S ? Mat::Zero(n, n) : Mat(M * M.transpose());
      Mat P = Mat::Identity(n, n), P_ref = P;
      for (int k = 0; k < 50; ++k) {
        P = riccati_rk4(A, Q, S, P, 0.05);
        P_ref = reference_riccati_rk4(A, Q, S, P_ref, 0.05);
        for (long e = 0; e < n * n; ++e)
          ASSERT_EQ(P.data()[e], P_ref.data()[e]) << "n = " << n << ", zero S " << zero_S << ", step " << k;
      }
      EXPECT_TRUE(P.allFinite());
    }
  }
}

// The estimate's published-code RK4 (Estimator::paper_rk4, scratch arrays) against the
// Eigen expressions it replaced, on the 6-state rendezvous model: bit for bit.
TEST(EstimatorPaperRk4, EqualsTheEigenExpressionBitForBit) {
  Scenario s = fixtures::rendezvous();
  s.estimator.time = FilterTime::Continuous;
  s.estimator.integrator = FilterIntegrator::PaperCodeRk4;
  const LinearModel& m = s.model;
  Estimator est(FilterKind::MSIF, m, s);
  Rng draws(4, Stream::DecoderD);
  const double h = s.dt;
  for (int k = 0; k < 50; ++k) {
    const Vec u = draws.normal_matrix(m.nu(), 1).col(0);
    const Vec z = draws.normal_matrix(m.nz(), 1).col(0);
    const Vec x0 = est.x();
    const Vec innovation = z - m.C * x0;
    est.step(u, z, nullptr);
    const Mat& K = est.last_gain();
    const Vec drive = m.B * u + K * innovation;
    auto f = [&](const Vec& x) -> Vec { return m.A * x + drive; };
    const Vec k1 = h * f(x0);
    const Vec k2 = h * f(x0 + 0.5 * k1);
    const Vec k3 = h * f(x0 + 0.5 * k2);
    const Vec k4 = h * f(x0 + k3);
    Vec ref = x0;
    ref += (k1 + 2 * k2 + 2 * k3 + k4) / 6.0;
    for (long i = 0; i < ref.size(); ++i) ASSERT_EQ(est.x()(i), ref(i)) << "element " << i << ", step " << k;
  }
  EXPECT_GT((est.x() - s.xhat0).cwiseAbs().maxCoeff(), 0.0);  // the estimate moved
}

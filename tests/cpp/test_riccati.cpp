#include <gtest/gtest.h>

#include <cmath>

#include "snnctrl/presets.hpp"
#include "snnctrl/riccati.hpp"

using namespace snnctrl;

TEST(Lqr, WorkbenchGainIsTable1) {
  const LinearModel di = double_integrator();
  const auto r = lqr(di.A, di.B, Mat::Identity(2, 2), Mat::Identity(1, 1));
  EXPECT_NEAR(r.K(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(r.K(0, 1), std::sqrt(3.0), 1e-12);  // 1.7321
  for (int i = 0; i < r.E.size(); ++i) EXPECT_LT(r.E(i).real(), 0);
}

TEST(Care, ResidualAndStabilisingOnRandomSystems) {
  std::srand(7);
  for (int trial = 0; trial < 25; ++trial) {
    const int n = 2 + trial % 6, m = 1 + trial % 3;
    const Mat A = Mat::Random(n, n) * 2.0;
    const Mat B = Mat::Random(n, m);
    const Mat Lq = Mat::Random(n, n);
    const Mat Q = Lq * Lq.transpose() + 0.1 * Mat::Identity(n, n);
    const Mat R = Mat::Identity(m, m) * (0.5 + trial % 4);
    const Mat S = solve_care(A, B, Q, R);
    EXPECT_LT(care_residual(A, B, Q, R, S), 1e-8 * std::max(1.0, S.norm())) << "trial " << trial;
    EXPECT_LT((S - S.transpose()).norm(), 1e-10 * S.norm());
    Eigen::SelfAdjointEigenSolver<Mat> es(S);
    EXPECT_GT(es.eigenvalues().minCoeff(), -1e-10);
    const auto r = lqr(A, B, Q, R);
    for (int i = 0; i < n; ++i) EXPECT_LT(r.E(i).real(), 0) << "trial " << trial;
  }
}

TEST(Care, RendezvousWeights) {
  const LinearModel cw = clohessy_wiltshire(398600.0, 6771.0);
  const Mat Q = 1e-6 * Mat::Identity(6, 6), R = Mat::Identity(3, 3);
  const Mat S = solve_care(cw.A, cw.B, Q, R);
  EXPECT_LT(care_residual(cw.A, cw.B, Q, R, S), 1e-15);
}

TEST(Care, RejectsUnstabilisableAndBadWeights) {
  Mat A(2, 2), B(2, 1);
  A << 1, 0, 0, 1;
  B << 1, 0;  // second unstable mode unreachable
  EXPECT_THROW(lqr(A, B, Mat::Identity(2, 2), Mat::Identity(1, 1)), InvalidArgument);
  const LinearModel di = double_integrator();
  EXPECT_THROW(lqr(di.A, di.B, Mat::Identity(2, 2), Mat::Zero(1, 1)), InvalidArgument);
  EXPECT_THROW(lqr(di.A, di.B, -Mat::Identity(2, 2), Mat::Identity(1, 1)), InvalidArgument);
  EXPECT_THROW(lqr(di.A, di.B, Mat::Identity(3, 3), Mat::Identity(1, 1)), InvalidArgument);
  Mat An = di.A;
  An(0, 0) = std::nan("");
  EXPECT_THROW(lqr(An, di.B, Mat::Identity(2, 2), Mat::Identity(1, 1)), InvalidArgument);
}

TEST(Lyapunov, Solves) {
  Mat A(2, 2);
  A << -1, 2, 0, -3;
  const Mat Q = Mat::Identity(2, 2);
  const Mat X = solve_lyapunov(A, Q);
  EXPECT_LT((A * X + X * A.transpose() + Q).norm(), 1e-12);
}

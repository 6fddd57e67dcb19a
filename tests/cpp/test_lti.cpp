#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "snnctrl/lti.hpp"
#include "snnctrl/presets.hpp"

using namespace snnctrl;

TEST(Expm, MatchesTaylorSeriesAndRotation) {
  Mat A(2, 2);
  A << 0, 1, -1, 0;  // rotation generator
  const double t = 0.7;
  const Mat E = expm(A * t);
  EXPECT_NEAR(E(0, 0), std::cos(t), 1e-14);
  EXPECT_NEAR(E(0, 1), std::sin(t), 1e-14);
  EXPECT_NEAR(E(1, 0), -std::sin(t), 1e-14);
  // A large-norm matrix exercises scaling and squaring: e^{M} e^{-M} = I.
  std::srand(1);  // Mat::Random draws from rand(): the same M whatever ran before in the process
  Mat M = Mat::Random(5, 5) * 20.0;
  EXPECT_LT((expm(M) * expm(-M) - Mat::Identity(5, 5)).norm(), 1e-6 * expm(M).norm());
}

TEST(Zoh, AgreesWithSeriesExpansion) {
  const LinearModel cw = clohessy_wiltshire(398600.0, 6771.0);
  const double dt = 0.1;
  const auto d = zoh(cw.A, cw.B, dt);
  // Ad = sum A^k dt^k / k!, Bd = sum A^k dt^{k+1} / (k+1)! B
  Mat Ad = Mat::Identity(6, 6), Bsum = Mat::Identity(6, 6) * dt, term = Mat::Identity(6, 6);
  for (int k = 1; k < 25; ++k) {
    term = term * cw.A * dt / k;  // A^k dt^k / k!
    Ad += term;
    Bsum += term * dt / (k + 1);
  }
  EXPECT_LT((d.Ad - Ad).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((d.Bd - Bsum * cw.B).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Zoh, DoubleIntegratorClosedForm) {
  const LinearModel di = double_integrator();
  const auto d = zoh(di.A, di.B, 0.5);
  EXPECT_DOUBLE_EQ(d.Ad(0, 1), 0.5);
  EXPECT_NEAR(d.Bd(0, 0), 0.125, 1e-15);
  EXPECT_NEAR(d.Bd(1, 0), 0.5, 1e-15);
  const Mat Qd = process_noise_covariance(di.A, Mat::Identity(2, 2), 0.5);
  // int_0^h [[1+s^2, s],[s, 1]] ds = [[h + h^3/3, h^2/2],[h^2/2, h]]
  EXPECT_NEAR(Qd(0, 0), 0.5 + 0.125 / 3, 1e-14);
  EXPECT_NEAR(Qd(0, 1), 0.125, 1e-14);
  EXPECT_NEAR(Qd(1, 1), 0.5, 1e-14);
}

TEST(Zoh, RejectsBadStep) {
  const LinearModel di = double_integrator();
  EXPECT_THROW(zoh(di.A, di.B, 0.0), InvalidArgument);
  EXPECT_THROW(zoh(di.A, di.B, -1.0), InvalidArgument);
}

TEST(Controllability, PrintedWorkbenchMatrixIsUncontrollable) {
  Mat A(2, 2), B(2, 1);
  A << 0, 0, 0, 1;  // Eq. (27) as printed
  B << 0, 1;
  EXPECT_EQ(controllability_rank(A, B), 1);
  EXPECT_FALSE(is_controllable(A, B));
  EXPECT_FALSE(is_stabilizable(A, B));  // the uncontrollable mode is at 0
  const LinearModel di = double_integrator();
  EXPECT_TRUE(is_controllable(di.A, di.B));
  EXPECT_TRUE(is_observable(di.A, di.C));
}

// is_stabilizable remembers its last two pairs: answers must not leak between pairs,
// whatever the order they are asked in (an empty pair, pairs one entry apart, A and A^T).
TEST(Controllability, RememberedAnswersStayWithTheirPair) {
  Mat A(2, 2), B(2, 1);
  A << 0, 0, 0, 1;
  B << 0, 1;
  Mat B_ok = B;
  B_ok(0) = 1;  // reaches the mode at 0 too
  const LinearModel di = double_integrator();
  const Mat none(0, 0), none_b(0, 1);
  struct Ask {
    const Mat *A, *B;
    bool expect;
  };
  const Ask asks[] = {{&A, &B, false}, {&A, &B_ok, true}, {&none, &none_b, true}, {&di.A, &di.B, true},
                      {&A, &B, false}, {&none, &none_b, true}, {&A, &B_ok, true}, {&A, &B, false}};
  for (int round = 0; round < 3; ++round)
    for (const Ask& q : asks) EXPECT_EQ(is_stabilizable(*q.A, *q.B), q.expect) << "round " << round;
  EXPECT_FALSE(is_detectable(A, B.transpose()));  // the same test on (A^T, C^T)
  EXPECT_TRUE(is_detectable(di.A, di.C));
}

TEST(Presets, ClohessyWiltshireTerms) {
  const double n = mean_motion(398600.0, 6771.0);
  EXPECT_NEAR(n, 1.1332e-3, 1e-7);
  const LinearModel c = clohessy_wiltshire(398600.0, 6771.0);
  EXPECT_DOUBLE_EQ(c.A(5, 2), 3 * n * n);
  EXPECT_DOUBLE_EQ(c.A(4, 1), -n * n);
  EXPECT_DOUBLE_EQ(c.A(3, 5), 2 * n);
  EXPECT_DOUBLE_EQ(c.A(5, 3), -2 * n);
  EXPECT_DOUBLE_EQ(c.A(5, 5), 0.0);
  const LinearModel p = clohessy_wiltshire(398600.0, 6771.0, CwVariant::PaperCode);
  EXPECT_DOUBLE_EQ(p.A(5, 5), 2 * n * n);
  EXPECT_DOUBLE_EQ(p.A(4, 4), -n * n);
  EXPECT_DOUBLE_EQ(p.A(5, 2), 0.0);
  EXPECT_TRUE(is_controllable(c.A, c.B));
  EXPECT_TRUE(is_observable(c.A, c.C));
}

TEST(LinearModel, ValidatesShapesAndValues) {
  Mat A = Mat::Zero(2, 2), B = Mat::Zero(3, 1), C = Mat::Zero(1, 2);
  EXPECT_THROW(LinearModel(A, B, C), InvalidArgument);
  B = Mat::Zero(2, 1);
  A(0, 0) = std::nan("");
  EXPECT_THROW(LinearModel(A, B, C), InvalidArgument);
}

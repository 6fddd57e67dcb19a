#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "snnctrl/lti.hpp"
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

// ---- units: the same problem in other state units ----------------------------------

namespace {

// Double-acting pneumatic cylinder in SI: [x m, v m/s, p1 Pa, p2 Pa], u a mass flow (kg/s).
struct Problem {
  Mat A, B, Q, R;
};

Mat diag(std::initializer_list<double> v) {
  Vec d(static_cast<long>(v.size()));
  long i = 0;
  for (double x : v) d(i++) = x;
  return d.asDiagonal();
}

Mat pneumatic_A() {
  const double area = 1e-3, stiff = 1.4 * 3e5 * area / 1e-4;
  Mat A(4, 4);
  A << 0, 1, 0, 0, 0, -10, area, -area, 0, -stiff, -0.5, 0, 0, stiff, 0, -0.5;
  return A;
}

Problem pneumatic_lqr() {
  Mat B(4, 1);
  const double flow = 1.4 * 287.0 * 293.0 / 1e-4;
  B << 0, 0, flow, -flow;
  return {pneumatic_A(), B, diag({1e6, 1e2, 1e-10, 1e-10}), diag({1e6})};
}

// Its filter Riccati (the dual LQR): a 10 um encoder and 100 Pa sensors at 1 kHz (R dt).
Problem pneumatic_filter() {
  Mat C(3, 4);
  C << 1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
  return {pneumatic_A().transpose(), C.transpose(), diag({0, 1e-2, 1e6, 1e6}), diag({1e-13, 10, 10})};
}

// Flexible spacecraft's filter: rigid attitude and a 20 rad/s mode damped 0.5 %, a
// 10 urad star tracker at 100 Hz; max|H| is 1e12, the smallest |Re lambda| of H 2.2.
Problem spacecraft_filter() {
  Mat A(4, 4), C(2, 4);
  A << 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, -400, -0.2;
  C << 1, 0, 0, 0, 0, 0, 1, 0;
  return {A.transpose(), C.transpose(), diag({0, 1e-10, 0, 1e-6}), diag({1e-12, 1e-10})};
}

// x' = T x: A' = T A T^-1, B' = T B, Q' = T^-1 Q T^-1 (an LQR weight), R unchanged.
Problem in_units(const Problem& p, const Vec& t) {
  const auto T = t.asDiagonal();
  const auto Ti = t.cwiseInverse().asDiagonal();
  Mat Qt = Ti * p.Q * Ti;
  return {T * p.A * Ti, T * p.B, 0.5 * (Qt + Qt.transpose()), p.R};
}

// Entrywise |res_ij| against max(mag_ij, sqrt(mag_ii mag_jj)), mag the sum of the
// magnitudes of the terms (unit-free; the diagonal measures entries that should vanish).
double unit_free_ratio(const Mat& res, const Mat& mag) {
  const Vec d = mag.diagonal().cwiseSqrt();
  return (res.cwiseAbs().array() / mag.array().max((d * d.transpose()).array()).max(1e-300)).maxCoeff();
}

double relative_residual(const Problem& p, const Mat& S) {
  const Mat G = p.B * p.R.llt().solve(p.B.transpose());
  const Mat res = p.A.transpose() * S + S * p.A - S * G * S + p.Q;
  const Mat aS = S.cwiseAbs(), aA = p.A.cwiseAbs();
  const Mat mag = aA.transpose() * aS + aS * aA + aS * G.cwiseAbs() * aS + p.Q.cwiseAbs();
  return unit_free_ratio(res, mag);
}

// The solver's refusal message, or "accepted".
std::string refusal(Mat (*solve)(const Mat&, const Mat&, const Mat&, const Mat&), const Problem& p) {
  try {
    solve(p.A, p.B, p.Q, p.R);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "accepted";
}

bool stable(const Eigen::VectorXcd& E) { return (E.real().array() < 0).all(); }

// Gains of the same problem in two unit systems, K' T = K, column by column (each
// column of K carries the units of its state).
void expect_same_gain(const Mat& K, const Mat& Kt, const Vec& t, double tol) {
  const Mat back = Kt * t.asDiagonal();
  for (long j = 0; j < K.cols(); ++j)
    EXPECT_LE((back.col(j) - K.col(j)).norm(), tol * K.col(j).norm()) << "state " << j;
}

}  // namespace

// The cylinder's LQR and filter problems with x_mm = T x_SI (mm, mm/s, kPa); the filter's
// dual problem moves with T^-1.
std::vector<std::pair<Problem, Vec>> pneumatic_in_mm() {
  const Vec to_mm = (Vec(4) << 1e3, 1e3, 1e-3, 1e-3).finished();
  return {{pneumatic_lqr(), to_mm}, {pneumatic_filter(), to_mm.cwiseInverse()}};
}

TEST(CareUnits, PneumaticCylinderInSiIsSolved) {
  for (const auto& [p, t] : pneumatic_in_mm()) {
    const auto r = lqr(p.A, p.B, p.Q, p.R);
    EXPECT_LT(relative_residual(p, r.S), 1e-10);
    EXPECT_TRUE(stable(r.E));
    // The same plant in mm, mm/s, kPa (a well-scaled problem): the same gain.
    const Problem mm = in_units(p, t);
    expect_same_gain(r.K, lqr(mm.A, mm.B, mm.Q, mm.R).K, t, 1e-9);
  }
}

TEST(CareUnits, SpacecraftFilterIsSolved) {
  const Problem p = spacecraft_filter();
  const auto r = lqr(p.A, p.B, p.Q, p.R);
  EXPECT_LT(relative_residual(p, r.S), 1e-10);
  EXPECT_TRUE(stable(r.E));
}

TEST(CareUnits, GainTransformsWithRandomDiagonalUnits) {
  std::srand(11);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial % 4, m = 1 + trial % 2;
    const Mat A = Mat::Random(n, n), B = Mat::Random(n, m);
    const Mat L = Mat::Random(n, n);
    const Problem p{A, B, L * L.transpose() + 0.1 * Mat::Identity(n, n), Mat::Identity(m, m)};
    const Vec t = (Vec::Random(n) * 6.0 * std::log(10.0)).array().exp();  // 1e-6 .. 1e6
    const Problem q = in_units(p, t);
    const auto rq = lqr(q.A, q.B, q.Q, q.R);
    EXPECT_LT(relative_residual(q, rq.S), 1e-10) << "trial " << trial;
    expect_same_gain(lqr(p.A, p.B, p.Q, p.R).K, rq.K, t, 1e-9);
  }
}

TEST(CareRefusals, NamesTheCause) {
  auto message = [](const Problem& p) { return refusal(solve_care, p); };
  Mat osc(2, 2), b(2, 1);
  osc << 0, 1, -1, 0;
  b << 0, 1;
  // An undamped oscillator that Q does not weight: no stabilising solution, in any units.
  const Problem unweighted{osc, b, Mat::Zero(2, 2), Mat::Identity(1, 1)};
  for (const Vec& t : {Vec(Vec::Ones(2)), Vec((Vec(2) << 1e6, 1e-6).finished())}) {
    const std::string msg = message(in_units(unweighted, t));
    EXPECT_EQ(msg.rfind("Q: the mode lambda = ", 0), 0u) << msg;
    EXPECT_NE(msg.find("imaginary axis and Q does not weight it"), std::string::npos) << msg;
  }
  Mat two(2, 2), b1(2, 1);
  two << 1, 0, 0, 1;
  b1 << 1, 0;
  EXPECT_EQ(message({two, b1, Mat::Identity(2, 2), Mat::Identity(1, 1)}).rfind("A, B: the pair (A, B) is not stabilisable", 0), 0u);
  EXPECT_EQ(message({osc, b, Mat::Identity(2, 2), -Mat::Identity(1, 1)}), "R: must be positive definite");
  EXPECT_EQ(message({osc, b, -Mat::Identity(2, 2), Mat::Identity(1, 1)}), "Q: must be positive semidefinite");
  // R's definiteness is judged in its own units: 1e-15 next to 10 is definite.
  const Problem pf = pneumatic_filter();
  Mat R = pf.R;
  R(0, 0) = 1e-15;
  EXPECT_EQ(message({pf.A, pf.B, pf.Q, R}), "accepted");
  // The stabilisability test reads the balanced pair: the SI cylinder is stabilisable.
  EXPECT_TRUE(is_stabilizable(pneumatic_lqr().A, pneumatic_lqr().B));
}

// ---- discrete time ---------------------------------------------------------------------

namespace {

double dare_relative_residual(const Problem& p, const Mat& S) {
  const Mat BtSA = p.B.transpose() * S * p.A;
  const Mat M = p.R + p.B.transpose() * S * p.B;
  const Mat res = p.A.transpose() * S * p.A - S - BtSA.transpose() * M.llt().solve(BtSA) + p.Q;
  const Mat mag = p.A.cwiseAbs().transpose() * S.cwiseAbs() * p.A.cwiseAbs() + S.cwiseAbs() +
                  BtSA.cwiseAbs().transpose() * M.inverse().cwiseAbs() * BtSA.cwiseAbs() + p.Q.cwiseAbs();
  return unit_free_ratio(res, mag);
}

bool inside_unit_circle(const Eigen::VectorXcd& E) { return (E.cwiseAbs().array() < 1).all(); }

Problem discretised(const Problem& p, double dt) {
  const Discretized d = zoh(p.A, p.B, dt);
  return {d.Ad, d.Bd, p.Q * dt, p.R * dt};
}

}  // namespace

TEST(Dare, MatchesValueIteration) {
  // S_{k+1} = A^T S_k A - A^T S_k B (R + B^T S_k B)^-1 B^T S_k A + Q from S_0 = Q converges
  // to the stabilising solution for a controllable pair and Q > 0.
  const LinearModel di = double_integrator();
  const Problem p = discretised({di.A, di.B, Mat::Identity(2, 2), Mat::Identity(1, 1)}, 0.1);
  Mat S = p.Q;
  for (int k = 0; k < 20000; ++k) {
    const Mat BtSA = p.B.transpose() * S * p.A;
    S = p.A.transpose() * S * p.A - BtSA.transpose() * (p.R + p.B.transpose() * S * p.B).llt().solve(BtSA) + p.Q;
  }
  const auto r = dlqr(p.A, p.B, p.Q, p.R);
  EXPECT_LT((r.S - S).norm(), 1e-10 * S.norm());
  EXPECT_LT(dare_relative_residual(p, r.S), 1e-12);
  EXPECT_TRUE(inside_unit_circle(r.E));
}

TEST(Dare, ResidualAndStableOnRandomSystems) {
  std::srand(5);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial % 5, m = 1 + trial % 3;
    const Mat A = Mat::Random(n, n) * 1.5, B = Mat::Random(n, m);
    const Mat L = Mat::Random(n, n);
    const Problem p{A, B, L * L.transpose() + 0.1 * Mat::Identity(n, n), Mat::Identity(m, m) * (0.5 + trial % 3)};
    const auto r = dlqr(p.A, p.B, p.Q, p.R);
    EXPECT_LT(dare_relative_residual(p, r.S), 1e-10) << "trial " << trial;
    EXPECT_LT(dare_residual(p.A, p.B, p.Q, p.R, r.S), 1e-8 * std::max(1.0, r.S.norm())) << "trial " << trial;
    EXPECT_TRUE(inside_unit_circle(r.E)) << "trial " << trial;
  }
}

TEST(Dare, PneumaticCylinderInSiAndInMm) {
  for (const auto& [c, t] : pneumatic_in_mm()) {
    const Problem p = discretised(c, 1e-3);
    const auto r = dlqr(p.A, p.B, p.Q, p.R);
    EXPECT_LT(dare_relative_residual(p, r.S), 1e-10);
    EXPECT_TRUE(inside_unit_circle(r.E));
    const Problem mm = in_units(p, t);
    expect_same_gain(r.K, dlqr(mm.A, mm.B, mm.Q, mm.R).K, t, 1e-9);
  }
}

TEST(DareRefusals, NamesTheCause) {
  auto message = [](const Problem& p) { return refusal(solve_dare, p); };
  Mat rot(2, 2), b(2, 1);
  rot << std::cos(0.3), -std::sin(0.3), std::sin(0.3), std::cos(0.3);
  b << 0, 1;
  const std::string msg = message({rot, b, Mat::Zero(2, 2), Mat::Identity(1, 1)});
  EXPECT_EQ(msg.rfind("Q: the mode lambda = ", 0), 0u) << msg;
  EXPECT_NE(msg.find("unit circle and Q does not weight it"), std::string::npos) << msg;
  Mat two(2, 2), b1(2, 1);
  two << 2, 0, 0, 0.5;
  b1 << 0, 1;
  EXPECT_EQ(message({two, b1, Mat::Identity(2, 2), Mat::Identity(1, 1)}).rfind("A, B: the pair (A, B) is not stabilisable", 0), 0u);
  EXPECT_EQ(message({rot, b, Mat::Identity(2, 2), Mat::Zero(1, 1)}), "R: must be positive definite");
  // A stable mode that u cannot reach is fine in discrete time (|0.5| < 1).
  EXPECT_EQ(message({Mat(Eigen::Vector2d(0.5, 2.0).asDiagonal()), b1, Mat::Identity(2, 2), Mat::Identity(1, 1)}),
            "accepted");
}

#include "snnctrl/riccati.hpp"

#include <cmath>
#include <complex>
#include <optional>
#include <sstream>

#include "snnctrl/balance.hpp"
#include "snnctrl/lti.hpp"

namespace snnctrl {

namespace {

// Componentwise relative residual bounds: the residual of a solution rounded to double
// is about eps times the sum of the magnitudes of its terms, whatever the units.
constexpr double kDirectTolerance = 1e-11;  // the unscaled path's answer is kept below this
constexpr double kScaledTolerance = 1e-8;   // the balanced path's answer is accepted below this

void validate_weights(const Mat& A, const Mat& B, const Mat& Q, const Mat& R) {
  require_finite(A, "A");
  require_finite(B, "B");
  if (A.rows() == 0 || A.rows() != A.cols()) throw InvalidArgument("A", "must be square and non-empty");
  require_shape(B, A.rows(), B.cols(), "B");
  if (B.cols() == 0) throw InvalidArgument("B", "must have at least one column");
  require_shape(Q, A.rows(), A.rows(), "Q");
  require_shape(R, B.cols(), B.cols(), "R");
  require_symmetric_psd(Q, "Q");
  // R must be positive definite (R^-1 enters the gain): test that before the semidefinite
  // rule, so R = -1 is told the rule that applies to R. The test reads R's correlation
  // form diag(R)^-1/2 R diag(R)^-1/2, so that a precise sensor's R dt of 1e-15 beside
  // another channel's 10 is as definite as the identity (the units of u or z do not count).
  require_finite(R, "R");
  const Mat Rs = 0.5 * (R + R.transpose());
  if ((Rs.diagonal().array() <= 0).any()) throw InvalidArgument("R", "must be positive definite");
  const Vec w = Rs.diagonal().cwiseSqrt().cwiseInverse();
  Eigen::SelfAdjointEigenSolver<Mat> es(w.asDiagonal() * Rs * w.asDiagonal());
  if (es.eigenvalues().minCoeff() <= 1e-14 * es.eigenvalues().maxCoeff())
    throw InvalidArgument("R", "must be positive definite");
  require_symmetric_psd(R, "R");  // only symmetry can still fail
}

void validate_lqr_inputs(const Mat& A, const Mat& B, const Mat& Q, const Mat& R) {
  validate_weights(A, B, Q, R);
  if (!is_stabilizable(A, B))
    throw InvalidArgument("A, B", "the pair (A, B) is not stabilisable: an unstable or marginal mode of A "
                                  "cannot be reached by the inputs");
}

void validate_dlqr_inputs(const Mat& A, const Mat& B, const Mat& Q, const Mat& R) {
  validate_weights(A, B, Q, R);
  if (!is_stabilizable_discrete(A, B))
    throw InvalidArgument("A, B", "the pair (A, B) is not stabilisable: a mode of A with |lambda| >= 1 "
                                  "cannot be reached by the inputs");
}

// ---- acceptance: a unit-free verification of a computed solution ----------------------

// max_ij |res_ij| / m_ij, m_ij = max(mag_ij, sqrt(mag_ii mag_jj)), mag the sum of the
// magnitudes of the terms of res: unchanged by a diagonal state scaling (every term of
// entry ij scales by d_i d_j). The diagonal term keeps an entry that should vanish (a
// decoupled axis: roundoff against roundoff) measured against its row and column.
double relative_residual(const Mat& res, const Mat& mag) {
  double worst = 0;
  for (long i = 0; i < res.rows(); ++i)
    for (long j = 0; j < res.cols(); ++j) {
      const double r = std::abs(res(i, j));
      if (r == 0) continue;
      const double m = std::max(mag(i, j), std::sqrt(mag(i, i) * mag(j, j)));
      worst = std::max(worst, m > 0 ? r / m : INFINITY);
    }
  return worst;
}

double care_relative_residual(const Mat& A, const Mat& G, const Mat& Q, const Mat& S) {
  const Mat GS = G * S;
  const Mat res = A.transpose() * S + S * A - S * GS + Q;
  const Mat aS = S.cwiseAbs();
  const Mat mag = A.cwiseAbs().transpose() * aS + aS * A.cwiseAbs() + aS * G.cwiseAbs() * aS + Q.cwiseAbs();
  return relative_residual(res, mag);
}

// Closed-loop eigenvalues, computed on the balanced matrix (a similarity: the same
// eigenvalues, accurately).
Eigen::VectorXcd balanced_eigenvalues(const Mat& M) {
  const Vec d = riccati_balance(M, Mat::Zero(M.rows(), M.cols()), Mat::Zero(M.rows(), M.cols()));
  Eigen::EigenSolver<Mat> es(d.cwiseInverse().asDiagonal() * M * d.asDiagonal(), false);
  return es.eigenvalues();
}

bool all_left_half(const Eigen::VectorXcd& ev) { return (ev.real().array() < 0).all(); }
bool all_inside_unit_circle(const Eigen::VectorXcd& ev) { return (ev.cwiseAbs().array() < 1).all(); }

// ---- the unscaled continuous path (kept operation for operation: its answers are the
// ---- ones every preset has always had) -------------------------------------------------

Mat kleinman_step(const Mat& A, const Mat& B, const Mat& Q, const Mat& Rinv_BT, const Mat& S) {
  const Mat K = Rinv_BT * S;
  const Mat Acl = A - B * K;
  // Acl^T X + X Acl + Q + K^T R K = 0, with K^T R K = S B R^-1 B^T S.
  const Mat rhs = Q + S * B * Rinv_BT * S;
  Mat X = solve_lyapunov(Acl.transpose(), rhs);
  return 0.5 * (X + X.transpose());
}

// 0.5 (M + M^T) into a new matrix (assigned in place, M's upper triangle would read
// entries already overwritten).
Mat symmetric_part(const Mat& M) { return 0.5 * (M + M.transpose()); }

// Matrix sign of the Hamiltonian with determinant scaling; the stable invariant subspace
// is the null space of sign(H) + I, S (not yet symmetrised) from its least-squares form.
Mat sign_iteration_solution(const Mat& H, long n) {
  Mat Z = H;
  for (int it = 0; it < 100; ++it) {
    Eigen::PartialPivLU<Mat> lu(Z);
    const Mat Zinv = lu.inverse();
    double c = std::pow(std::abs(lu.determinant()), -1.0 / (2.0 * n));
    if (!std::isfinite(c) || c <= 0) c = 1.0;
    const Mat Znew = 0.5 * (c * Z + Zinv / c);
    const double change = (Znew - Z).cwiseAbs().sum() / std::max(1.0, Z.cwiseAbs().sum());
    Z = Znew;
    if (change < 1e-13) break;
  }
  const Mat W11 = Z.topLeftCorner(n, n), W12 = Z.topRightCorner(n, n);
  const Mat W21 = Z.bottomLeftCorner(n, n), W22 = Z.bottomRightCorner(n, n);
  const Mat I = Mat::Identity(n, n);
  Mat lhs(2 * n, n), rhs(2 * n, n);
  lhs << W12, W22 + I;
  rhs << W11 + I, W21;
  return lhs.colPivHouseholderQr().solve(-rhs);
}

// Today's solver: an answer only when it passes the unit-free acceptance strictly.
std::optional<Mat> care_direct(const Mat& A, const Mat& B, const Mat& Q, const Mat& R) {
  const long n = A.rows();
  const Mat Rinv_BT = R.llt().solve(B.transpose());
  const Mat G = B * Rinv_BT;
  Mat H(2 * n, 2 * n);
  H << A, -G, -Q, -A.transpose();
  // Its absolute imaginary-axis screen (relative to max|H|, which depends on the units).
  Eigen::EigenSolver<Mat> es(H, false);
  const double hscale = std::max(1.0, H.cwiseAbs().maxCoeff());
  for (long i = 0; i < 2 * n; ++i)
    if (std::abs(es.eigenvalues()(i).real()) < 1e-9 * hscale) return std::nullopt;
  Mat S = sign_iteration_solution(H, n);
  // In place, as it always was: not exactly symmetric (the upper triangle reads the new
  // lower one), and the presets' bits come from it.
  S = 0.5 * (S + S.transpose());
  if (!S.allFinite()) return std::nullopt;
  if (n <= 40) {
    for (int k = 0; k < 2; ++k) {
      Mat Snew = kleinman_step(A, B, Q, Rinv_BT, S);
      if (!Snew.allFinite()) break;
      if (care_residual(A, B, Q, R, Snew) <= care_residual(A, B, Q, R, S)) S = Snew;
    }
  }
  Eigen::EigenSolver<Mat> ecl(A - G * S, false);
  if (!all_left_half(ecl.eigenvalues())) return std::nullopt;
  if (!(care_relative_residual(A, G, Q, S) <= kDirectTolerance)) return std::nullopt;
  if (!all_left_half(balanced_eigenvalues(A - G * S))) return std::nullopt;
  return S;
}

// ---- the balanced path ----------------------------------------------------------------

// The problem in balanced coordinates x = D x', cost times alpha, time times tau (CARE
// only; powers of two, so exact): A' = tau D^-1 A D, G' = tau / alpha D^-1 G D^-1,
// Q' = tau alpha D Q D, and S = D^-1 S' D^-1 / alpha.
struct Scaled {
  Vec d;
  double alpha = 1, tau = 1;
  Mat A, G, Q;
  Mat unscale(const Mat& Sp) const {
    Mat S = d.cwiseInverse().asDiagonal() * Sp * d.cwiseInverse().asDiagonal();
    S /= alpha;
    return symmetric_part(S);
  }
};

Scaled scale_problem(const Mat& A, const Mat& G, const Mat& Q, bool continuous) {
  Scaled s;
  s.d = riccati_balance(A, G, Q);
  const auto Di = s.d.cwiseInverse().asDiagonal();
  const auto D = s.d.asDiagonal();
  s.A = Di * A * D;
  s.G = Di * G * Di;
  s.Q = D * Q * D;
  const double g = s.G.cwiseAbs().maxCoeff(), q = s.Q.cwiseAbs().maxCoeff();
  if (g > 0 && q > 0) s.alpha = nearest_power_of_two(std::sqrt(g / q));
  s.G /= s.alpha;
  s.Q *= s.alpha;
  if (continuous) {
    const double size = std::max({s.A.cwiseAbs().maxCoeff(), s.G.cwiseAbs().maxCoeff(), s.Q.cwiseAbs().maxCoeff()});
    if (size > 0) s.tau = nearest_power_of_two(1.0 / size);
    s.A *= s.tau;
    s.G *= s.tau;
    s.Q *= s.tau;
  }
  s.G = symmetric_part(s.G);
  s.Q = symmetric_part(s.Q);
  return s;
}

// Newton steps while they lower the residual (their solves are Kronecker: small n only).
template <class Step, class Residual>
Mat newton_refine(Mat S, const Step& step, const Residual& residual) {
  if (S.rows() > 40) return S;
  double best = residual(S);
  for (int k = 0; k < 4 && best > 1e-15; ++k) {
    const Mat X = step(S);
    const double r = X.allFinite() ? residual(X) : INFINITY;
    if (!(r < best)) break;
    S = X;
    best = r;
  }
  return S;
}

// Newton (Kleinman) on G: Acl^T X + X Acl + Q + S G S = 0, Acl = A - G S.
Mat kleinman_refine(const Mat& A, const Mat& G, const Mat& Q, const Mat& S) {
  return newton_refine(
      S,
      [&](const Mat& Sk) {
        const Mat Acl = A - G * Sk;
        return symmetric_part(solve_lyapunov(Acl.transpose(), Q + Sk * G * Sk));
      },
      [&](const Mat& Sk) { return care_relative_residual(A, G, Q, Sk); });
}

std::optional<Mat> care_scaled(const Mat& A, const Mat& G, const Mat& Q) {
  const long n = A.rows();
  const Scaled s = scale_problem(A, G, Q, true);
  Mat H(2 * n, 2 * n);
  H << s.A, -s.G, -s.Q, -s.A.transpose();
  Mat Sp = symmetric_part(sign_iteration_solution(H, n));
  if (!Sp.allFinite()) return std::nullopt;
  Sp = kleinman_refine(s.A, s.G, s.Q, Sp);
  if (!(care_relative_residual(s.A, s.G, s.Q, Sp) <= kScaledTolerance)) return std::nullopt;
  if (!all_left_half(balanced_eigenvalues(s.A - s.G * Sp))) return std::nullopt;
  return s.unscale(Sp);
}

// ---- refusals: the reason, when no stabilising solution was found ---------------------

std::string format_eigenvalue(std::complex<double> lam) {
  std::ostringstream os;
  os.precision(6);
  os << lam.real();
  if (lam.imag() != 0) os << (lam.imag() < 0 ? " - " : " + ") << std::abs(lam.imag()) << "i";
  return os.str();
}

// A mode of A on the boundary (imaginary axis, or unit circle when discrete) that Q does
// not see has no stabilising solution: that is the Riccati condition beside (A, B)
// stabilisable and R > 0. Tests run on the balanced problem (relative tolerances).
void refuse(const Mat& A, const Mat& G, const Mat& Q, bool continuous) {
  const Scaled s = scale_problem(A, G, Q, continuous);
  Eigen::EigenSolver<Mat> es(s.A);
  const double size = std::max(s.A.cwiseAbs().maxCoeff(), 1e-300);
  const double qsize = std::max(s.Q.cwiseAbs().maxCoeff(), 1e-300);
  for (long i = 0; i < s.A.rows(); ++i) {
    const std::complex<double> lam = es.eigenvalues()(i);
    const double gap = continuous ? std::abs(lam.real()) : std::abs(std::abs(lam) - 1.0);
    if (gap > 1e-8 * (continuous ? size : 1.0)) continue;
    const Eigen::VectorXcd v = es.eigenvectors().col(i).normalized();
    const double seen = std::abs(v.dot(s.Q.cast<std::complex<double>>() * v));
    if (seen <= 1e-10 * qsize)
      throw InvalidArgument("Q", "the mode lambda = " + format_eigenvalue(lam) + " of A lies on the " +
                                     (continuous ? "imaginary axis" : "unit circle") +
                                     " and Q does not weight it: no stabilising Riccati solution exists "
                                     "(weight that mode in Q, or make it decay)");
  }
  throw InvalidArgument("A, B", "no stabilising Riccati solution with a small residual was found (the problem "
                                "is too ill-conditioned even after balancing: a Hamiltonian eigenvalue lies "
                                "on or next to the boundary of stability)");
}

// ---- discrete time --------------------------------------------------------------------

// The DARE in its standard form, with the gain K = (R + B^T S B)^-1 B^T S A (well
// conditioned where I + G S of the doubling form is not: a precise R makes G huge).
struct DareGain {
  Mat BtSA, Minv, K;
  DareGain(const Mat& A, const Mat& B, const Mat& R, const Mat& S)
      : BtSA(B.transpose() * S * A),
        Minv(symmetric_part(R + B.transpose() * S * B).llt().solve(Mat::Identity(B.cols(), B.cols()))),
        K(Minv * BtSA) {}
};

double dare_relative_residual(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& S) {
  const DareGain g(A, B, R, S);
  const Mat res = A.transpose() * S * A - S - g.BtSA.transpose() * g.K + Q;
  const Mat aBtSA = g.BtSA.cwiseAbs();
  const Mat mag = A.cwiseAbs().transpose() * S.cwiseAbs() * A.cwiseAbs() + S.cwiseAbs() +
                  aBtSA.transpose() * g.Minv.cwiseAbs() * aBtSA + Q.cwiseAbs();
  return relative_residual(res, mag);
}

// Structure-preserving doubling (Chu, Fan, Lin 2005): H_k -> S quadratically, A_k -> 0,
// no inverse of A needed.
Mat doubling_solution(const Mat& A, const Mat& G, const Mat& Q) {
  const long n = A.rows();
  const Mat I = Mat::Identity(n, n);
  Mat Ak = A, Gk = G, Hk = Q;
  for (int it = 0; it < 100; ++it) {
    Eigen::PartialPivLU<Mat> lu(I + Gk * Hk);
    const Mat WA = lu.solve(Ak);            // (I + G H)^-1 A
    const Mat WG = lu.solve(Gk);            // (I + G H)^-1 G
    const Mat Hn = Hk + Ak.transpose() * Hk * WA;
    Gk = Gk + Ak * WG * Ak.transpose();
    Gk = symmetric_part(Gk);
    Ak = Ak * WA;
    const double change = (Hn - Hk).cwiseAbs().sum() / std::max(1e-300, Hn.cwiseAbs().sum());
    Hk = symmetric_part(Hn);
    if (!Hk.allFinite()) break;
    if (change < 1e-15) break;
  }
  return Hk;
}

// Solution X of X = M X M^T + Q (Kronecker form; small n only).
Mat solve_stein(const Mat& M, const Mat& Q) {
  const long n = M.rows();
  Mat L = Mat::Identity(n * n, n * n);
  // vec(M X M^T) = (M kron M) vec(X)
  for (long i = 0; i < n; ++i)
    for (long j = 0; j < n; ++j) L.block(i * n, j * n, n, n) -= M(i, j) * M;
  Eigen::Map<const Eigen::VectorXd> q(Q.data(), n * n);
  Vec x = L.fullPivLu().solve(q);
  return symmetric_part(Eigen::Map<Mat>(x.data(), n, n));
}

// Newton (Hewer): X = Acl^T X Acl + Q + K^T R K at the gain K of S, Acl = A - B K.
Mat hewer_refine(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& S) {
  return newton_refine(
      S,
      [&](const Mat& Sk) {
        const Mat K = DareGain(A, B, R, Sk).K;
        const Mat Acl = A - B * K;
        return solve_stein(Acl.transpose(), Q + K.transpose() * R * K);
      },
      [&](const Mat& Sk) { return dare_relative_residual(A, B, Q, R, Sk); });
}

// The stable deflating subspace [I; S] of the symplectic pencil lambda L - M,
// M = [A 0; -Q I], L = [I G; 0 A^T], as the stable invariant subspace of the Cayley
// transform (M + L)^-1 (M - L) (|lambda| < 1 maps to Re mu < 0): the sign iteration of
// the CARE. The doubling's fallback: it does not pass through A^(2^k), which a strongly
// unstable A makes lose the small entries.
Mat cayley_sign_solution(const Mat& A, const Mat& G, const Mat& Q) {
  const long n = A.rows();
  const Mat I = Mat::Identity(n, n), Z = Mat::Zero(n, n);
  Mat M(2 * n, 2 * n), L(2 * n, 2 * n);
  M << A, Z, -Q, I;
  L << I, G, Z, A.transpose();
  return symmetric_part(sign_iteration_solution((M + L).partialPivLu().solve(M - L), n));
}

// The balanced DARE: x = D x', cost times alpha (B' = D^-1 B, R' = alpha R); the doubling
// first, the Cayley-transformed sign iteration where its answer is not accepted.
std::optional<Mat> dare_scaled(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& G) {
  const Scaled s = scale_problem(A, G, Q, false);
  const Mat Bs = s.d.cwiseInverse().asDiagonal() * B, Rs = s.alpha * R;
  auto accepted = [&](Mat Sp) -> std::optional<Mat> {
    if (!Sp.allFinite()) return std::nullopt;
    Sp = hewer_refine(s.A, Bs, s.Q, Rs, Sp);
    if (!(dare_relative_residual(s.A, Bs, s.Q, Rs, Sp) <= kScaledTolerance)) return std::nullopt;
    if (!all_inside_unit_circle(balanced_eigenvalues(s.A - Bs * DareGain(s.A, Bs, Rs, Sp).K))) return std::nullopt;
    return s.unscale(Sp);
  };
  if (auto S = accepted(doubling_solution(s.A, s.G, s.Q))) return S;
  return accepted(cayley_sign_solution(s.A, s.G, s.Q));
}

}  // namespace

Mat solve_lyapunov(const Mat& A, const Mat& Q) {
  const long n = A.rows();
  const Mat I = Mat::Identity(n, n);
  Mat L(n * n, n * n);
  // vec(A X + X A^T) = (I kron A + A kron I) vec(X)
  for (long i = 0; i < n; ++i)
    for (long j = 0; j < n; ++j) L.block(i * n, j * n, n, n) = A(i, j) * I + (i == j ? A : Mat::Zero(n, n));
  // The (i, j) block above is A(i,j) I (from A kron I) plus delta_ij A (from I kron A).
  Eigen::Map<const Eigen::VectorXd> q(Q.data(), n * n);
  Vec x = L.fullPivLu().solve(-q);
  return Eigen::Map<Mat>(x.data(), n, n);
}

Mat solve_care(const Mat& A, const Mat& B, const Mat& Q, const Mat& R) {
  validate_lqr_inputs(A, B, Q, R);
  if (auto S = care_direct(A, B, Q, R)) return *S;
  const Mat G = B * R.llt().solve(B.transpose());
  if (auto S = care_scaled(A, symmetric_part(G), Q)) return *S;
  refuse(A, G, Q, true);
  return {};  // not reached: refuse throws
}

Mat solve_dare(const Mat& A, const Mat& B, const Mat& Q, const Mat& R) {
  validate_dlqr_inputs(A, B, Q, R);
  const Mat G = B * R.llt().solve(B.transpose());
  if (auto S = dare_scaled(A, B, Q, R, symmetric_part(G))) return *S;
  refuse(A, G, Q, false);
  return {};
}

double care_residual(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& S) {
  const Mat res = A.transpose() * S + S * A - S * B * R.llt().solve(B.transpose()) * S + Q;
  return res.norm();
}

double dare_residual(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& S) {
  const Mat BtSA = B.transpose() * S * A;
  const Mat res = A.transpose() * S * A - S - BtSA.transpose() * (R + B.transpose() * S * B).llt().solve(BtSA) + Q;
  return res.norm();
}

LqrResult lqr(const Mat& A, const Mat& B, const Mat& Q, const Mat& R) {
  LqrResult out;
  out.S = solve_care(A, B, Q, R);
  out.K = R.llt().solve(B.transpose() * out.S);
  Eigen::EigenSolver<Mat> es(A - B * out.K, false);
  out.E = es.eigenvalues();
  return out;
}

LqrResult dlqr(const Mat& A, const Mat& B, const Mat& Q, const Mat& R) {
  LqrResult out;
  out.S = solve_dare(A, B, Q, R);
  out.K = (R + B.transpose() * out.S * B).llt().solve(B.transpose() * out.S * A);
  Eigen::EigenSolver<Mat> es(A - B * out.K, false);
  out.E = es.eigenvalues();
  return out;
}

}  // namespace snnctrl

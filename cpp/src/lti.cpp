#include "snnctrl/lti.hpp"

#include <cmath>
#include <complex>
#include <mutex>

#include "snnctrl/balance.hpp"

namespace snnctrl {

LinearModel::LinearModel(Mat A_, Mat B_, Mat C_) : A(std::move(A_)), B(std::move(B_)), C(std::move(C_)) {
  if (A.rows() == 0 || A.rows() != A.cols()) throw InvalidArgument("A", "must be square and non-empty");
  if (B.rows() != A.rows() || B.cols() == 0)
    throw InvalidArgument("B", "must have as many rows as A and at least one column");
  if (C.cols() != A.rows() || C.rows() == 0)
    throw InvalidArgument("C", "must have as many columns as A and at least one row");
  require_finite(A, "A");
  require_finite(B, "B");
  require_finite(C, "C");
}

namespace {
constexpr double kTheta13 = 5.371920351148152;

// Squarings of scaling and squaring for M (its infinity norm against theta_13).
int squarings(const Mat& M) {
  const double norm = M.cwiseAbs().rowwise().sum().maxCoeff();  // 1-norm of M^T, same bound
  if (!std::isfinite(norm)) throw InvalidArgument("expm argument", "its norm overflows a double");
  if (norm > kTheta13) return std::max(0, static_cast<int>(std::ceil(std::log2(norm / kTheta13))));
  return 0;
}

Mat pade13_squared(const Mat& M, int s) {
  static const double b[] = {64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
                             1187353796428800.0,  129060195264000.0,   10559470521600.0,
                             670442572800.0,      33522128640.0,       1323241920.0,
                             40840800.0,          960960.0,            16380.0,
                             182.0,               1.0};
  const long n = M.rows();
  const Mat A = M / std::ldexp(1.0, s);
  const Mat I = Mat::Identity(n, n);
  const Mat A2 = A * A, A4 = A2 * A2, A6 = A4 * A2;
  const Mat U = A * (A6 * (b[13] * A6 + b[11] * A4 + b[9] * A2) + b[7] * A6 + b[5] * A4 + b[3] * A2 + b[1] * I);
  const Mat V = A6 * (b[12] * A6 + b[10] * A4 + b[8] * A2) + b[6] * A6 + b[4] * A4 + b[2] * A2 + b[0] * I;
  Mat R = (V - U).partialPivLu().solve(V + U);
  for (int k = 0; k < s; ++k) R = R * R;
  return R;
}
}  // namespace

Mat expm(const Mat& M) {
  require_finite(M, "expm argument");
  const int s = squarings(M);
  // A model in badly scaled state units (x' = T x, T spanning decades) has a norm its
  // balanced form D^-1 M D (powers of two, exact) does not: each extra squaring costs the
  // small entries their accuracy. The balanced form is used only when it needs fewer
  // squarings, so a matrix that needs none keeps today's arithmetic.
  if (s > 0) {
    const Mat Z = Mat::Zero(M.rows(), M.cols());
    const Vec d = riccati_balance(M, Z, Z);
    const Mat Mb = d.cwiseInverse().asDiagonal() * M * d.asDiagonal();
    const int sb = squarings(Mb);
    if (sb < s) return d.asDiagonal() * pade13_squared(Mb, sb) * d.cwiseInverse().asDiagonal();
  }
  return pade13_squared(M, s);
}

namespace {
int numerical_rank(const Mat& M) {
  Eigen::JacobiSVD<Mat> svd(M);
  const auto& sv = svd.singularValues();
  if (sv.size() == 0 || sv(0) == 0.0) return 0;
  const double tol = std::max(M.rows(), M.cols()) * sv(0) * 1e-12;
  int r = 0;
  for (int i = 0; i < sv.size(); ++i) r += sv(i) > tol;
  return r;
}
}  // namespace

Mat pinv(const Mat& M) { return M.completeOrthogonalDecomposition().pseudoInverse(); }

int controllability_rank(const Mat& A, const Mat& B) {
  const long n = A.rows();
  Mat ctrb(n, n * B.cols());
  Mat block = B;
  for (long k = 0; k < n; ++k) {
    ctrb.middleCols(k * B.cols(), B.cols()) = block;
    block = A * block;
  }
  return numerical_rank(ctrb);
}

bool is_controllable(const Mat& A, const Mat& B) { return controllability_rank(A, B) == A.rows(); }

bool is_observable(const Mat& A, const Mat& C) {
  return controllability_rank(A.transpose(), C.transpose()) == A.rows();
}

namespace {
// The PBH test: rank [lambda I - A, B] = n at every eigenvalue that is not strictly
// stable (Re lambda >= 0; |lambda| >= 1 when discrete). It runs on the balanced pair
// (exact power-of-two scalings, the same ranks): the singular values of a pair in SI
// units span decades that a relative rank tolerance would otherwise misread.
bool pbh_stabilizable(const Mat& A_in, const Mat& B_in, bool discrete) {
  using CMat = Eigen::MatrixXcd;
  if (A_in.rows() == 0) return true;  // no modes (callers reject empty models before this)
  const BalancedPair bp = balance_pair(A_in, B_in);
  const Mat& A = bp.A;
  const Mat& B = bp.B;
  Eigen::EigenSolver<Mat> es(A);
  const long n = A.rows();
  for (long i = 0; i < n; ++i) {
    const std::complex<double> lam = es.eigenvalues()(i);
    if (discrete ? std::abs(lam) < 1 - 1e-12 : lam.real() < -1e-12) continue;
    CMat pbh(n, n + B.cols());
    pbh.leftCols(n) = lam * CMat::Identity(n, n) - A.cast<std::complex<double>>();
    pbh.rightCols(B.cols()) = B.cast<std::complex<double>>();
    Eigen::JacobiSVD<CMat> svd(pbh);
    const auto& sv = svd.singularValues();
    const double tol = (n + B.cols()) * std::max(1.0, sv(0)) * 1e-12;
    int r = 0;
    for (int j = 0; j < sv.size(); ++j) r += sv(j) > tol;
    if (r < n) return false;
  }
  return true;
}

bool memo_stabilizable(const Mat& A, const Mat& B, bool discrete) {
  // A run asks about the same pairs several times ((A, B) in Scenario::validate, again
  // when the controller validates the scenario it is built from, and in lqr; (A^T, C^T)
  // twice), and each answer costs an eigen-decomposition and a complex SVD per marginal
  // mode. The last two pairs asked in this process are remembered with their answers
  // (exact matrix equality, so the answer is the one the test would give). A static
  // memo under a mutex, not a thread_local one: a thread_local object with a destructor
  // registers that destructor with the C runtime (__cxa_thread_atexit), which then never
  // unloads the library before the thread ends, so an FMU host's dlclose would leave
  // every loaded copy mapped (docs/reliability.md). A static's destructor runs at dlclose.
  struct Entry {
    Mat A, B;
    bool discrete = false, stabilizable = false, used = false;
  };
  static std::mutex lock;
  static Entry memo[2];
  static int next = 0;
  {
    const std::lock_guard<std::mutex> hold(lock);
    for (const Entry& e : memo)
      if (e.used && e.discrete == discrete && same_matrix(e.A, A) && same_matrix(e.B, B)) return e.stabilizable;
  }
  const bool answer = pbh_stabilizable(A, B, discrete);
  const std::lock_guard<std::mutex> hold(lock);
  memo[next] = Entry{A, B, discrete, answer, true};
  next = 1 - next;
  return answer;
}
}  // namespace

bool is_stabilizable(const Mat& A, const Mat& B) { return memo_stabilizable(A, B, false); }

bool is_stabilizable_discrete(const Mat& A, const Mat& B) { return memo_stabilizable(A, B, true); }

bool is_detectable(const Mat& A, const Mat& C) { return is_stabilizable(A.transpose(), C.transpose()); }

Discretized zoh(const Mat& A, const Mat& B, double dt) {
  require_positive(dt, "dt");
  const long n = A.rows(), m = B.cols();
  Mat M = Mat::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * dt;
  M.topRightCorner(n, m) = B * dt;
  const Mat E = expm(M);
  return {E.topLeftCorner(n, n), E.topRightCorner(n, m)};
}

namespace {
// Van Loan's block exponential, as one expm: exact to rounding while |A dt| is small
// (its block e^{-A dt} grows like e^{|A dt|}, and overflows for a stiff A).
Mat van_loan_covariance(const Mat& A, const Mat& Q, double dt) {
  const long n = A.rows();
  Mat M = Mat::Zero(2 * n, 2 * n);
  M.topLeftCorner(n, n) = -A * dt;
  M.topRightCorner(n, n) = Q * dt;
  M.bottomRightCorner(n, n) = A.transpose() * dt;
  const Mat E = expm(M);
  const Mat Phi = E.bottomRightCorner(n, n).transpose();
  Mat Qd = Phi * E.topRightCorner(n, n);
  return 0.5 * (Qd + Qd.transpose());
}
}  // namespace

Mat process_noise_covariance(const Mat& A, const Mat& Q, double dt) {
  require_positive(dt, "dt");
  const double a = (A * dt).cwiseAbs().colwise().sum().maxCoeff();  // 1-norm of A dt
  if (!(a > kVanLoanDirectNorm)) return van_loan_covariance(A, Q, dt);
  // A stiff or long step (A = diag(-1e6, -1), dt = 0.1: e^{-A dt} = e^{1e5} overflows).
  // Van Loan over h = dt / 2^s with |A h| <= 1/2, then doubling, each step exact:
  // Qd(2h) = Qd(h) + Phi(h) Qd(h) Phi(h)^T, Phi(2h) = Phi(h)^2. Every term is a covariance
  // (no cancellation), so Qd stays symmetric PSD and a decaying Phi underflows to 0 harmlessly.
  const int s = static_cast<int>(std::ceil(std::log2(a / 0.5)));
  const double h = dt / std::ldexp(1.0, s);
  Mat Qd = van_loan_covariance(A, Q, h);
  Mat Phi = expm(A * h);
  for (int k = 0; k < s; ++k) {
    Qd += Phi * Qd * Phi.transpose();
    Qd = 0.5 * (Qd + Qd.transpose());
    Phi = Phi * Phi;
  }
  return Qd;
}

Mat psd_factor(const Mat& M) {
  // Diagonal and positive definite inputs get the plain square root / Cholesky factor,
  // so that independent channels stay independent draws.
  if (M.isDiagonal(0.0)) return M.diagonal().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  Eigen::LLT<Mat> llt(M);
  if (llt.info() == Eigen::Success) return llt.matrixL();
  Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (M + M.transpose()));
  const Vec d = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return es.eigenvectors() * d.asDiagonal();
}

}  // namespace snnctrl

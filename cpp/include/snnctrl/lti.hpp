// Continuous-time linear models and their exact discretisation.
#pragma once
#include "snnctrl/types.hpp"

namespace snnctrl {

// x' = A x + B u,  z = C x. Construction validates shapes and finiteness.
struct LinearModel {
  Mat A, B, C;
  LinearModel() = default;
  LinearModel(Mat A_, Mat B_, Mat C_);
  int nx() const { return static_cast<int>(A.rows()); }
  int nu() const { return static_cast<int>(B.cols()); }
  int nz() const { return static_cast<int>(C.rows()); }
};

// Matrix exponential: scaling and squaring with a [13/13] Pade approximant (Higham 2005).
Mat expm(const Mat& M);

// Moore-Penrose pseudo-inverse (complete orthogonal decomposition).
Mat pinv(const Mat& M);

// Rank of the controllability matrix [B, AB, ..., A^{n-1}B] (SVD, relative tolerance).
int controllability_rank(const Mat& A, const Mat& B);
bool is_controllable(const Mat& A, const Mat& B);
bool is_observable(const Mat& A, const Mat& C);
// Every uncontrollable mode strictly stable (PBH test on the eigenvalues with Re >= 0,
// on the balanced pair: the answer does not depend on the state units).
bool is_stabilizable(const Mat& A, const Mat& B);
// The same for x[k+1] = A x[k] + B u[k]: every uncontrollable mode has |lambda| < 1.
bool is_stabilizable_discrete(const Mat& A, const Mat& B);
// Every unobservable mode strictly stable: (A^T, C^T) stabilisable.
bool is_detectable(const Mat& A, const Mat& C);

// Exact zero-order-hold discretisation: Ad = e^{A dt}, Bd = int_0^dt e^{A s} ds B.
struct Discretized {
  Mat Ad, Bd;
};
Discretized zoh(const Mat& A, const Mat& B, double dt);

// Covariance of the integrated white noise of spectral density Q over dt (Van Loan):
// Qd = int_0^dt e^{A s} Q e^{A^T s} ds. Up to |A dt|_1 = kVanLoanDirectNorm one block
// exponential (every preset); beyond it (stiff plants, long steps) Van Loan over
// dt / 2^s and s exact doublings, since the one exponential would hold e^{|A dt|}.
inline constexpr double kVanLoanDirectNorm = 1.0;
Mat process_noise_covariance(const Mat& A, const Mat& Q, double dt);

// A factor L with L L^T = M for a symmetric PSD M: the square root of a diagonal M,
// the Cholesky factor of a positive definite one, an eigen-based factor otherwise
// (so singular M such as Q = 0 is fine).
Mat psd_factor(const Mat& M);

}  // namespace snnctrl

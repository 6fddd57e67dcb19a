// Continuous algebraic Riccati equation and LQR (runs inside the FMU: Eigen only).
#pragma once
#include <Eigen/Dense>

#include "snnctrl/types.hpp"

namespace snnctrl {

// Stabilising solution S of A^T S + S A - S B R^-1 B^T S + Q = 0.
// Matrix-sign-function iteration on the Hamiltonian (no eigenvalue reordering needed),
// then Newton-Kleinman refinement steps. Throws InvalidArgument naming the parameter
// when (A, B) is not stabilisable, R is not positive definite, or no stabilising
// solution exists.
Mat solve_care(const Mat& A, const Mat& B, const Mat& Q, const Mat& R);

// Solution X of A X + X A^T + Q = 0 (Kronecker form; small n only).
Mat solve_lyapunov(const Mat& A, const Mat& Q);

struct LqrResult {
  Mat K;                  // R^-1 B^T S
  Mat S;                  // CARE solution
  Eigen::VectorXcd E;     // eigenvalues of A - B K
};
LqrResult lqr(const Mat& A, const Mat& B, const Mat& Q, const Mat& R);

// Residual norm of the CARE, for tests and diagnostics.
double care_residual(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& S);

}  // namespace snnctrl

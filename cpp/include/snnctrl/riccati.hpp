// Continuous and discrete algebraic Riccati equations, LQR (runs inside the FMU: Eigen only).
#pragma once
#include <Eigen/Dense>

#include "snnctrl/types.hpp"

namespace snnctrl {

// Stabilising solution S of A^T S + S A - S B R^-1 B^T S + Q = 0.
// Matrix-sign-function iteration on the Hamiltonian, then Newton-Kleinman refinement.
// Whether an answer is accepted does not depend on the state units: it must make
// A - B R^-1 B^T S stable and leave a small componentwise relative residual (each entry
// against the sum of the magnitudes of its terms). The unscaled iteration is tried first
// (its answers are the ones the presets always had); a problem it does not solve to that
// standard is solved again balanced (power-of-two state, cost and time scalings, exact).
// Throws InvalidArgument naming the parameter and the cause: R not positive definite,
// Q not symmetric positive semidefinite, (A, B) not stabilisable, a mode of A on the
// imaginary axis that Q does not weight.
Mat solve_care(const Mat& A, const Mat& B, const Mat& Q, const Mat& R);

// Stabilising solution S of A^T S A - S - A^T S B (R + B^T S B)^-1 B^T S A + Q = 0
// (x[k+1] = A x[k] + B u[k]). Structure-preserving doubling on the balanced problem (the
// sign iteration of the Cayley-transformed pencil where that is not accepted), Newton
// (Hewer) refinement, the same acceptance as solve_care (A - B K inside the unit circle)
// and the same refusals (a mode of A on the unit circle that Q does not weight).
Mat solve_dare(const Mat& A, const Mat& B, const Mat& Q, const Mat& R);

// Solution X of A X + X A^T + Q = 0 (Kronecker form; small n only).
Mat solve_lyapunov(const Mat& A, const Mat& Q);

struct LqrResult {
  Mat K;                  // R^-1 B^T S (continuous), (R + B^T S B)^-1 B^T S A (discrete)
  Mat S;                  // Riccati solution
  Eigen::VectorXcd E;     // eigenvalues of A - B K
};
LqrResult lqr(const Mat& A, const Mat& B, const Mat& Q, const Mat& R);
// Discrete-time LQR of x[k+1] = A x[k] + B u[k], u[k] = -K x[k] (python-control's dlqr).
LqrResult dlqr(const Mat& A, const Mat& B, const Mat& Q, const Mat& R);

// Residual norms of the CARE and the DARE, for tests and diagnostics.
double care_residual(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& S);
double dare_residual(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& S);

}  // namespace snnctrl

// out = M v in the order of Eigen's matrix-vector product for fewer than 128 columns
// (one column block, GeneralMatrixVector.h): each sum from 0 in ascending column order.
// For the RK4 over scratch arrays that replaces Eigen expressions bit for bit (plant.cpp,
// filters.cpp); the callers keep Eigen's expressions from 128 columns on.
#pragma once
#include "snnctrl/types.hpp"

namespace snnctrl {
namespace detail {

// Whether Eigen evaluates M v in multiply_columns' order: at least 2 rows (a one-row M is
// a dot product, summed in Eigen's own order, with any scalar folded into M) and fewer
// than 128 columns (from there on column blocks). Callers keep Eigen's expression otherwise.
inline bool column_order_product(const Mat& M) { return M.rows() >= 2 && M.cols() < 128; }

inline void multiply_columns(const Mat& M, const double* v, double* __restrict out) {
  const long rows = M.rows(), cols = M.cols();
  for (long i = 0; i < rows; ++i) out[i] = 0.0;
  for (long j = 0; j < cols; ++j) {
    const double b = v[j];
    const double* c = M.data() + j * rows;
    for (long i = 0; i < rows; ++i) out[i] = out[i] + c[i] * b;
  }
}

// The published code's RK4 step of x over scratch arrays, each element in the order of
// its Eigen expressions: stage s (0..3) has the argument x, x + k1 / 2, x + k2 / 2,
// x + k3, `slope(s, ax, k)` writes k_s = dt f from ax = A arg (and may draw the stage's
// noise: stages run in order), then x = x + (((k1 + 2 k2) + 2 k3) + k4) / 6.
// `scratch` holds 6 n doubles. Used by Plant::step_paper_code_rk4 and Estimator::paper_rk4.
template <class Slope>
void paper_code_rk4(const Mat& A, double* x, double* scratch, Slope&& slope) {
  const long n = A.rows();
  double *ax = scratch, *arg = ax + n;
  double* k[4] = {arg + n, arg + 2 * n, arg + 3 * n, arg + 4 * n};
  for (int st = 0; st < 4; ++st) {
    multiply_columns(A, st == 0 ? x : arg, ax);
    slope(st, static_cast<const double*>(ax), k[st]);
    if (st < 3)
      for (long i = 0; i < n; ++i) arg[i] = st < 2 ? x[i] + 0.5 * k[st][i] : x[i] + k[st][i];
  }
  for (long i = 0; i < n; ++i) x[i] = x[i] + (((k[0][i] + 2 * k[1][i]) + 2 * k[2][i]) + k[3][i]) / 6.0;
}

}  // namespace detail
}  // namespace snnctrl

// out = M v in the order of Eigen's matrix-vector product for fewer than 128 columns
// (one column block, GeneralMatrixVector.h): each sum from 0 in ascending column order.
// For the RK4 loops over scratch arrays that replace Eigen expressions bit for bit
// (plant.cpp, filters.cpp); the callers keep Eigen's expressions from 128 columns on.
#pragma once
#include "snnctrl/types.hpp"

namespace snnctrl {
namespace detail {

inline void multiply_columns(const Mat& M, const double* v, double* __restrict out) {
  const long rows = M.rows(), cols = M.cols();
  for (long i = 0; i < rows; ++i) out[i] = 0.0;
  for (long j = 0; j < cols; ++j) {
    const double b = v[j];
    const double* c = M.data() + j * rows;
    for (long i = 0; i < rows; ++i) out[i] = out[i] + c[i] * b;
  }
}

}  // namespace detail
}  // namespace snnctrl

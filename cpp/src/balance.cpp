#include "snnctrl/balance.hpp"

#include <cmath>

namespace snnctrl {

double nearest_power_of_two(double x) {
  if (!(x > 0) || !std::isfinite(x)) return 1.0;
  return std::exp2(std::round(std::log2(x)));
}

Vec riccati_balance(const Mat& A, const Mat& G, const Mat& Q) {
  const long n = A.rows();
  Vec d = Vec::Ones(n);
  const Mat a = A.cwiseAbs(), g = G.cwiseAbs(), q = Q.cwiseAbs();
  for (int sweep = 0; sweep < 64; ++sweep) {
    bool changed = false;
    for (long i = 0; i < n; ++i) {
      // Entries that grow with d_i (column i of A, row i of Q) against those that shrink
      // (row i of A, row i of G); the diagonal of A does not move.
      double up = 0, down = 0;
      for (long j = 0; j < n; ++j) {
        if (j != i) {
          up += a(j, i) / d(j);
          down += a(i, j) * d(j);
        }
        up += q(i, j) * d(j);
        down += g(i, j) / d(j);
      }
      if (!(up > 0) || !(down > 0) || !std::isfinite(up) || !std::isfinite(down)) continue;
      // up d_i = down / d_i at d_i^2 = down / up; move only by a factor of 2 or more.
      const double target = std::sqrt(down / up);
      const double f = nearest_power_of_two(target / d(i));
      if (f != 1.0) {
        d(i) *= f;
        changed = true;
      }
    }
    if (!changed) break;
  }
  return d;
}

BalancedPair balance_pair(const Mat& A, const Mat& B) {
  const long n = A.rows();
  const Vec d = riccati_balance(A, B * B.transpose(), Mat::Zero(n, n));
  BalancedPair out{d.cwiseInverse().asDiagonal() * A * d.asDiagonal(), d.cwiseInverse().asDiagonal() * B};
  const double size = std::max(out.A.cwiseAbs().maxCoeff(), 1e-300);
  for (long k = 0; k < out.B.cols(); ++k) {
    const double c = out.B.col(k).cwiseAbs().maxCoeff();
    if (c > 0) out.B.col(k) *= nearest_power_of_two(size / c);
  }
  return out;
}

}  // namespace snnctrl

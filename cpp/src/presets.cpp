#include "snnctrl/presets.hpp"

#include <cmath>

namespace snnctrl {

LinearModel double_integrator() {
  Mat A(2, 2), B(2, 1), C(1, 2);
  A << 0, 1, 0, 0;
  B << 0, 1;
  C << 1, 0;
  return LinearModel(A, B, C);
}

double mean_motion(double mu, double orbit_radius) {
  require_positive(mu, "mu");
  require_positive(orbit_radius, "orbit_radius");
  return std::sqrt(mu / std::pow(orbit_radius, 3));
}

LinearModel clohessy_wiltshire(double mu, double orbit_radius, CwVariant variant) {
  const double n = mean_motion(mu, orbit_radius);
  Mat A = Mat::Zero(6, 6), B = Mat::Zero(6, 3), C = Mat::Zero(3, 6);
  A.topRightCorner(3, 3).setIdentity();
  B.bottomRows(3).setIdentity();
  C.leftCols(3).setIdentity();
  A(3, 5) = 2 * n;   // xdd = 2 n zd
  A(5, 3) = -2 * n;  // zdd = -2 n xd
  if (variant == CwVariant::Corrected) {
    A(4, 1) = -n * n;      // ydd = -n^2 y
    A(5, 2) = 3 * n * n;   // zdd += 3 n^2 z
  } else {
    A(4, 4) = -n * n;      // published: in the velocity column
    A(5, 5) = 2 * n * n;   // published: 2 n^2, velocity column
  }
  return LinearModel(A, B, C);
}

}  // namespace snnctrl

#include "snnctrl/types.hpp"

#include <cmath>
#include <sstream>

namespace snnctrl {

void require_finite(const Mat& m, const std::string& parameter) {
  if (!m.allFinite()) throw InvalidArgument(parameter, "contains NaN or Inf");
}

void require_shape(const Mat& m, long rows, long cols, const std::string& parameter) {
  if (m.rows() != rows || m.cols() != cols) {
    std::ostringstream os;
    os << "expected shape (" << rows << ", " << cols << "), got (" << m.rows() << ", " << m.cols()
       << ")";
    throw InvalidArgument(parameter, os.str());
  }
}

void require_positive(double v, const std::string& parameter) {
  if (!std::isfinite(v) || v <= 0.0) {
    std::ostringstream os;
    os << "must be a positive finite number, got " << v;
    throw InvalidArgument(parameter, os.str());
  }
}

void require_symmetric_psd(const Mat& m, const std::string& parameter) {
  require_finite(m, parameter);
  if (m.rows() != m.cols()) throw InvalidArgument(parameter, "must be square");
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-10 * scale)
    throw InvalidArgument(parameter, "must be symmetric");
  Eigen::SelfAdjointEigenSolver<Mat> es(m);
  if (es.eigenvalues().minCoeff() < -1e-10 * scale)
    throw InvalidArgument(parameter, "must be positive semidefinite");
}

}  // namespace snnctrl

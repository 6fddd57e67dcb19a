// Common types and the two error kinds every face of the core reports.
#pragma once
#include <Eigen/Dense>
#include <stdexcept>
#include <string>

namespace snnctrl {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

// The same shape and exactly the same entries (a NaN never matches): the test the caches
// keyed on a matrix use (a gain's flow or propagator, a stabilisability answer).
inline bool same_matrix(const Mat& a, const Mat& b) { return a.rows() == b.rows() && a.cols() == b.cols() && a == b; }

// Bad input: `parameter` names what was wrong, so the Python face can map it to a
// ValueError that names the parameter and the FMU can log it.
class InvalidArgument : public std::invalid_argument {
 public:
  InvalidArgument(const std::string& parameter, const std::string& problem)
      : std::invalid_argument(parameter + ": " + problem), parameter_(parameter) {}
  const std::string& parameter() const { return parameter_; }

 private:
  std::string parameter_;
};

// A run left the finite, bounded region: says which method (or "plant": the plant of a
// step-wise loop or plant FMU, which knows no method), step and state.
class SimulationDiverged : public std::runtime_error {
 public:
  SimulationDiverged(const std::string& method, long step, int state, const std::string& why)
      : std::runtime_error("simulation diverged: " + (method == "plant" ? method : "method '" + method + "'") +
                           ", step " + std::to_string(step) + ", state " + std::to_string(state) + ": " + why),
        step_(step),
        state_(state),
        why_(why) {}
  long step() const { return step_; }
  int state() const { return state_; }
  const std::string& why() const { return why_; }

 private:
  long step_;
  int state_;
  std::string why_;
};

// Validation helpers shared by every constructor that takes user data.
void require_finite(const Mat& m, const std::string& parameter);
void require_shape(const Mat& m, long rows, long cols, const std::string& parameter);
void require_positive(double v, const std::string& parameter);
void require_symmetric_psd(const Mat& m, const std::string& parameter);

}  // namespace snnctrl

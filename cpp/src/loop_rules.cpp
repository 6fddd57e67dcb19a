#include "snnctrl/loop_rules.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace snnctrl {

double divergence_bound(const Scenario& s) { return s.divergence_limit * std::max(1.0, s.x0.cwiseAbs().maxCoeff()); }

const char* state_divergence(double xi, double bound) {
  if (!std::isfinite(xi)) return "true state is not finite";
  if (std::abs(xi) > bound) return "|x| exceeds divergence_limit";
  return nullptr;
}

int distinct_neurons(const std::vector<int>& fired) {
  return static_cast<int>(std::set<int>(fired.begin(), fired.end()).size());
}

double active_fraction(int distinct, int n_neurons) { return static_cast<double>(distinct) / n_neurons; }

}  // namespace snnctrl

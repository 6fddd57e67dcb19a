// The true system: dynamics with process noise, a sensor with noise and outliers.
#pragma once
#include <optional>
#include <utility>
#include <vector>

#include "snnctrl/orbit.hpp"
#include "snnctrl/rng.hpp"
#include "snnctrl/state_buffer.hpp"
#include "snnctrl/scenario.hpp"

namespace snnctrl {

class Plant {
 public:
  // Uses scenario.model (the true A, not the estimators' scaled copy), x0, noise, dt;
  // with truth = two-body the nonlinear relative orbit replaces A x + B u.
  Plant(const Scenario& scenario, std::uint64_t seed);

  // x[k] -> x[k+1] with u held over dt.
  void step(const Vec& u);
  // z[k] = C x[k] + v[k] for the current step index (outliers scale v).
  Vec measure();
  const Vec& x() const { return x_; }
  long step_index() const { return k_; }

  // Everything needed to resume bit for bit (FMU state serialisation).
  struct State {
    Vec x;
    long k;
    std::array<std::uint64_t, 4> process_rng, sensor_rng;
    std::array<double, 12> orbit{};  // two-body truth: target r, v and the chaser offset
  };
  State save() const;
  void restore(const State& s);
  void save(ByteWriter& w) const;
  void load(ByteReader& r);

 private:
  Vec dynamics(const Vec& x, const Vec& u, const Vec& w) const;
  void step_paper_code_rk4(const Vec& u);
  void step_zoh(const Vec& u);  // Ad x + Bd u + Lq xi over scratch arrays
  const Mat A_, B_, C_;
  const double dt_;
  const ProcessNoiseModel process_;
  Mat Ad_, Bd_, Lq_;  // Lq_: Cholesky factor of Qd (ZOH) or of Q (RK4 stages)
  Mat Lr_;
  // (step, factor) of the steps with outliers, sorted: nothing is allocated per step.
  std::vector<std::pair<long, double>> outlier_factors_;
  std::optional<TwoBodyRelative> orbit_;  // the nonlinear truth, when configured
  Vec x_;
  long k_ = 0;
  Rng process_rng_, sensor_rng_;
  Vec rk4_scratch_;      // step_paper_code_rk4's stage vectors, step_zoh's products
  Vec measure_scratch_;  // measure()'s noise and products
};


}  // namespace snnctrl

// The one stepping home of the closed loop: a plant and an estimator-controller stepped
// one step at a time with every loop rule applied. simulate (closed_loop.cpp), the
// step-wise Python Plant / Controller (bind_stepwise.cpp) and the FMU adapters
// (fmu/src/plant_model.cpp, controller_model.cpp) only wrap these two classes, so every
// entry point refuses the same bad input with the same message and steps the same bits.
//
// The rules: inputs of the right size and finite (InvalidArgument naming the input);
// the true state within the divergence bound and the measurement finite (the plant);
// the estimate, its covariance, the network's voltages finite and the estimate within
// the bound after every update, the control finite (the controller), each a
// SimulationDiverged naming the method (the plant: "plant") and the step. A diverged
// instance refuses every further step with the same SimulationDiverged. States: bytes
// checked field by field against the instance before anything is written (a refused
// state changes nothing), step counters in [0, kMaxStepIndex].
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "snnctrl/controllers.hpp"
#include "snnctrl/plant.hpp"
#include "snnctrl/scenario.hpp"

namespace snnctrl {

// The largest step counter a state may carry: beyond 2^53 steps the time k dt is no
// longer exact, and k + 1 could overflow. A loop may run past the scenario's t_final
// (a user's own loop, an FMU), so the bound is not `steps`; the reference holds its
// last column there.
constexpr long kMaxStepIndex = 1L << 53;

// What both steppers share: the scenario, the seed, and their state bytes behind an
// identity header (scenario text, role, seed), so that a state of another scenario,
// method or seed is refused as such.
class Stepper {
 public:
  virtual ~Stepper() = default;
  const Scenario& scenario() const { return *s_; }
  // The dynamic state and its restoration, all or nothing; the state must end where the
  // reader does (trailing bytes refuse it).
  virtual void save(ByteWriter& w) const = 0;
  virtual void load(ByteReader& r) = 0;
  // The same behind the identity header.
  std::string get_state() const;
  void set_state(const std::string& bytes);

 protected:
  Stepper(std::shared_ptr<const Scenario> s, std::uint64_t seed) : s_(std::move(s)), seed_(seed) {}
  virtual std::string role() const = 0;  // "plant", "controller <method>"
  std::shared_ptr<const Scenario> s_;
  std::uint64_t seed_;
};

class SteppingPlant final : public Stepper {
 public:
  // Validates the scenario, builds the core's Plant and measures z[0] (the first draw
  // of the sensor stream, as simulate does). The scenario is shared, not copied
  // (simulate passes a non-owning pointer to its own).
  SteppingPlant(std::shared_ptr<const Scenario> s, std::uint64_t seed);

  // x[k] -> x[k+1] with u held over dt; returns z[k+1].
  const Vec& step(const Vec& u);
  const Vec& x() const { return plant_.x(); }
  const Vec& z() const { return z_; }
  long k() const { return plant_.step_index(); }

  // The plant's bytes, then z.
  void save(ByteWriter& w) const override;
  void load(ByteReader& r) override;

 private:
  std::string role() const override { return "plant"; }
  void check();  // x within the bound and z finite, else SimulationDiverged (kept)
  Plant plant_;
  double bound_;
  Vec z_;
  std::optional<SimulationDiverged> diverged_;
};

class SteppingController final : public Stepper {
 public:
  // Validates the scenario, checks the network's memory, builds the method's controller.
  SteppingController(std::shared_ptr<const Scenario> s, const std::string& method, std::uint64_t seed);

  // The applied control u[k] (clipped to controller.u_max). x_true: the true state,
  // required where the method feeds it to the LQR (controller.feedback = "true-state",
  // a non-spiking method), else unused (may be null; checked when given).
  Vec control(const Vec* x_true, bool* saturated = nullptr);
  // Advances over one step with z[k+1], u[k] and the desired state (null: the
  // scenario's x_ref[k]), then checks the estimator.
  void update(const Vec& z, const Vec& u, const Vec* x_ref = nullptr);

  const Vec& x_hat() const { return x_hat_; }
  const Vec& P_diag() const { return p_diag_; }
  long k() const { return k_; }
  const Controller& core() const { return *ctrl_; }
  const std::string& method() const { return ctrl_->method(); }

  // k, then the controller's bytes as one length-prefixed blob (loaded into a copy,
  // checked, then swapped in).
  void save(ByteWriter& w) const override;
  void load(ByteReader& r) override;

 private:
  std::string role() const override { return "controller " + ctrl_->method(); }
  void refuse_if_diverged() const;
  [[noreturn]] void diverge(long step, long state, const std::string& why);
  // The estimator rules on `c` after an update or a load; null when they hold.
  const char* estimator_fault(const Controller& c, const Vec& z, Vec& xhat, Vec& p_diag, long* where) const;

  std::unique_ptr<Controller> ctrl_;
  double bound_;
  bool uses_x_true_;
  long k_ = 0;
  Vec x_hat_, p_diag_;  // after the latest update (kept buffers: no allocation per step)
  std::optional<SimulationDiverged> diverged_;
};

}  // namespace snnctrl

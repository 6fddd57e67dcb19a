// The controller FMU's adapter: one estimator-controller of the core (controllers.hpp),
// stepped exactly as snnctrl::simulate steps it (src/closed_loop.cpp):
//   output u[k] = control(x_true) from the state; then, in doStep,
//   update(z[k+1], u[k], x_ref[k], k+1) once per internal step.
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "scenario_model.hpp"
#include "snnctrl/controllers.hpp"
#include "value_references.hpp"

namespace snnctrl::fmu {

namespace {

bool uses_delta(const std::string& method) { return method != "lqg"; }

class ControllerModel final : public ScenarioModel {
 public:
  explicit ControllerModel(const Resources& res) : ScenarioModel(res), method_(res.get("method")) {
    bool known = false;
    for (const auto& m : method_names()) known = known || m == method_;
    if (!known) throw ModelError("resources/fmu.txt: unknown method '" + method_ + "'");
    default_seed_ = std::stoull(res.get("seed"));
    spiking_ = is_spiking_method(method_);
    true_state_ = !spiking_ && base_.feedback == Feedback::TrueState;
    check_sizes();
    const long nx = base_.model.nx(), nu = base_.model.nu(), nz = base_.model.nz();
    const auto P = Causality::Parameter, In = Causality::Input, Out = Causality::Output;
    const auto F = VarType::Float64;
    add("seed", vr::seed, VarType::UInt64, P);
    if (spiking_) {
      add("N", vr::N, VarType::Int32, P);
      add("max_spikes_per_step", vr::max_spikes_per_step, VarType::Int32, P);
      add("lambda", vr::lambda, F, P);
      add("mu", vr::mu, F, P);
      add("nu", vr::nu, F, P);
    }
    if (uses_delta(method_)) add("delta", vr::delta, F, P);
    if (spiking_) {
      add("D_scale", vr::D_scale, F, P);
      add("Dbar_scale", vr::Dbar_scale, F, P);
      add("voltage_noise", vr::voltage_noise, F, P);
      add("threshold_divisor", vr::threshold_divisor, F, P);
    }
    add("model_scale", vr::model_scale, F, P);
    add_system_matrices();
    add("Qc", vr::Qc, F, P, nx, nx, 2, true);
    add("Rc", vr::Rc, F, P, nu, nu, 2, true);
    add("P0", vr::P0, F, P, nx, nx, 2, true);
    add("xhat0", vr::xhat0, F, P, nx, 1, 1, true);
    add("Kc", vr::Kc, F, Causality::CalculatedParameter, nu, nx, 2, true);
    add("z", vr::z, F, In, nz, 1, 1);
    add("x_ref", vr::x_ref, F, In, nx, 1, 1);
    if (true_state_) add("x_true", vr::x_true, F, In, nx, 1, 1);
    add("u", vr::u, F, Out, nu, 1, 1);
    add("x_hat", vr::x_hat, F, Out, nx, 1, 1);
    if (spiking_) {
      add("spikes", vr::spikes, VarType::Int32, Out);
      add("active_fraction", vr::active_fraction, F, Out);
    }
    reset();
  }

  long step_index() const override { return k_; }

  std::int64_t get_int(const Variable& v, std::size_t i) override {
    switch (v.vr) {
      case vr::N: return s_.network.N;
      case vr::max_spikes_per_step: return s_.network.max_spikes_per_step;
      case vr::spikes: engine(); return spikes_;
      default: return ScenarioModel::get_int(v, i);
    }
  }

  void set_int(const Variable& v, std::size_t i, std::int64_t x) override {
    switch (v.vr) {
      case vr::N:
        if (x < 1 || x > 10000000) throw ModelError("N: must lie in [1, 10^7], got " + std::to_string(x));
        s_.network.N = static_cast<int>(x);
        break;
      case vr::max_spikes_per_step:
        if (x < 0 || x > std::numeric_limits<int>::max())
          throw ModelError("max_spikes_per_step: must be >= 0 (0: the default cap), got " + std::to_string(x));
        s_.network.max_spikes_per_step = static_cast<int>(x);
        break;
      default: ScenarioModel::set_int(v, i, x);
    }
  }

  void build() override {
    ctrl_.reset();
    Scenario s = scenario_to_build();
    if (x_ref_ != s.reference(0)) s.x_ref = x_ref_.replicate(1, s.steps + 1);  // the initial desired state
    s.validate();
    ctrl_ = make_controller(s, method_, seed_);
    built_params_ = params_blob();
    built_x_ref_ = x_ref_;
    k_ = 0;
    spikes_ = 0;
    active_ = 0;
    outputs_after_step();
  }

  void unbuild() override { ctrl_.reset(); }
  bool built() const override { return ctrl_ != nullptr; }

  void step(long substeps) override {
    Controller& c = engine();
    refresh_u();
    const Vec u_held = u_;  // what the plant applies over the whole communication step
    const SpikeCodingNetwork* net = c.network();
    std::vector<char> fired(net ? net->size() : 0, 0);
    int spikes = 0, distinct = 0;
    for (long j = 0; j < substeps; ++j) {
      try {
        c.update(z_, u_held, x_ref_, k_ + 1);
      } catch (const SimulationDiverged& e) {
        ctrl_.reset();
        throw ModelError("simulation diverged: method '" + method_ + "', step " + std::to_string(e.step()) +
                         ": " + e.why());
      }
      ++k_;
      if (net) {
        for (int i : net->last_spikes()) {
          ++spikes;
          if (!fired[i]) {
            fired[i] = 1;
            ++distinct;
          }
        }
      }
    }
    spikes_ = spikes;
    active_ = net ? static_cast<double>(distinct) / net->size() : 0.0;
    outputs_after_step();
  }

  void save(ByteWriter& w) const override {
    put_blob(w, params_blob());
    w.put(z_);
    w.put(x_ref_);
    w.put(x_true_);
    w.raw(static_cast<char>(ctrl_ ? 1 : 0));
    if (!ctrl_) return;
    put_blob(w, built_params_);
    w.put(built_x_ref_);
    w.put(k_);
    w.put(u_);
    w.put(x_hat_);
    w.raw(spikes_);
    w.put(active_);
    ByteWriter cw;
    ctrl_->save(cw);
    put_blob(w, cw.bytes());
  }

  void load(ByteReader& r) override {
    const std::string params = get_blob(r);
    Vec z, x_ref, x_true;
    r.get(z);
    r.get(x_ref);
    r.get(x_true);
    if (z.size() != z_.size() || x_ref.size() != x_ref_.size() || x_true.size() != x_true_.size())
      throw ModelError("FMU state: input sizes do not match this FMU");
    char built = 0;
    r.raw(built);
    apply_params(params);
    if (!built) {
      ctrl_.reset();
      z_ = z;
      x_ref_ = x_ref;
      x_true_ = x_true;
      return;
    }
    const std::string bparams = get_blob(r);
    Vec bx_ref;
    r.get(bx_ref);
    long k = 0;
    Vec u, x_hat;
    int spikes = 0;
    double active = 0;
    r.get(k);
    r.get(u);
    r.get(x_hat);
    r.raw(spikes);
    r.get(active);
    const std::string cbytes = get_blob(r);
    if (!ctrl_ || bparams != built_params_ || bx_ref != built_x_ref_) {
      // Rebuild the controller's fixed structure (gains, decoders) the state was taken with.
      apply_params(bparams);
      x_ref_ = bx_ref;
      build();
      apply_params(params);
    }
    ByteReader cr(cbytes.data(), cbytes.size());
    ctrl_->load(cr);
    if (!cr.done()) throw ModelError("FMU state: controller state has trailing bytes");
    z_ = z;
    x_ref_ = x_ref;
    x_true_ = x_true;
    k_ = k;
    u_ = u;
    x_hat_ = x_hat;
    spikes_ = spikes;
    active_ = active;
  }

  void reset() override {
    ctrl_.reset();
    reset_params();
    const long nx = base_.model.nx();
    z_ = Vec::Zero(base_.model.nz());
    x_ref_ = base_.reference(0);
    x_true_ = true_state_ ? Vec(base_.x0) : Vec::Zero(nx);
    k_ = 0;
    spikes_ = 0;
    active_ = 0;
  }

 private:
  Controller& engine() {
    if (!ctrl_) throw ModelError("the controller is not initialised (call exitInitializationMode first)");
    return *ctrl_;
  }

  void refresh_u() {
    if (true_state_) {
      u_ = ctrl_->control(x_true_);
      check_finite(u_, "control u");
    }
  }

  void outputs_after_step() {
    u_ = ctrl_->control(x_true_);
    x_hat_ = ctrl_->estimate();
    check_finite(x_hat_, "estimate x_hat");
    check_finite(u_, "control u");
  }

  void check_finite(const Vec& v, const char* what) {
    if (!v.allFinite()) {
      ctrl_.reset();
      throw ModelError(std::string("simulation diverged: method '") + method_ + "', step " + std::to_string(k_) +
                       ": " + what + " is not finite");
    }
  }

  double* param(unsigned ref, std::size_t i) override {
    switch (ref) {
      case vr::lambda: return &s_.network.lam;
      case vr::mu: return &s_.network.mu;
      case vr::nu: return &s_.network.nu;
      case vr::delta: return &s_.estimator.delta;
      case vr::D_scale: return &s_.network.D_scale;
      case vr::Dbar_scale: return &s_.network.Dbar_scale;
      case vr::voltage_noise: return &s_.network.voltage_noise;
      case vr::threshold_divisor: return &s_.network.threshold_divisor;
      case vr::model_scale: return &s_.estimator.model_scale;
      case vr::Qc: return s_.Qc.data() + i;
      case vr::Rc: return s_.Rc.data() + i;
      case vr::P0: return s_.P0.data() + i;
      case vr::xhat0: return s_.xhat0.data() + i;
      default: return ScenarioModel::param(ref, i);
    }
  }

  double get_signal(const Variable& v, std::size_t i) override {
    switch (v.vr) {
      case vr::Kc: return engine().lqr_gain().data()[i];
      case vr::z: return z_(i);
      case vr::x_ref: return x_ref_(i);
      case vr::x_true: return x_true_(i);
      case vr::u: engine(); refresh_u(); return u_(i);
      case vr::x_hat: engine(); return x_hat_(i);
      case vr::active_fraction: engine(); return active_;
      default: throw ModelError(v.name + ": not a Float64 variable");
    }
  }

  void set_signal(const Variable& v, std::size_t i, double x) override {
    switch (v.vr) {
      case vr::z: z_(i) = x; break;
      case vr::x_ref: x_ref_(i) = x; break;
      case vr::x_true: x_true_(i) = x; break;
      default: throw ModelError(v.name + ": cannot be set");
    }
  }

  // The tunables and matrices in the order of the state bytes, all of them whether or
  // not the method has their variables; one list for writing and for reading.
  template <class S>
  static auto tunables(S& s) {
    return std::array{&s.network.lam, &s.network.mu, &s.network.nu, &s.estimator.delta, &s.network.D_scale,
                      &s.network.Dbar_scale, &s.network.voltage_noise, &s.network.threshold_divisor,
                      &s.estimator.model_scale};
  }
  template <class S>
  static auto matrices(S& s) {
    return std::array{&s.model.A, &s.model.B, &s.model.C, &s.noise.Q, &s.noise.R, &s.Qc, &s.Rc, &s.P0};
  }

  void put_params(ByteWriter& w) const override {
    w.raw(s_.network.N);
    w.raw(s_.network.max_spikes_per_step);
    for (const double* x : tunables(s_)) w.put(*x);
    for (const Mat* m : matrices(s_)) w.put(*m);
    w.put(s_.xhat0);
  }

  void get_params(ByteReader& r, Scenario& s) const override {
    r.raw(s.network.N);
    r.raw(s.network.max_spikes_per_step);
    for (double* x : tunables(s)) r.get(*x);
    for (Mat* m : matrices(s)) get_matrix(r, *m);
    get_vector(r, s.xhat0);
  }

  const std::string method_;
  bool spiking_ = false, true_state_ = false;
  Vec z_, x_ref_, x_true_;
  std::unique_ptr<Controller> ctrl_;
  Vec built_x_ref_;  // x_ref_ when the controller was built (its initial desired state)
  long k_ = 0;
  Vec u_, x_hat_;
  int spikes_ = 0;
  double active_ = 0;
};

}  // namespace

std::unique_ptr<Model> make_controller_model(const Resources& res) { return std::make_unique<ControllerModel>(res); }

}  // namespace snnctrl::fmu

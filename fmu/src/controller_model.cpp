// The controller FMU's adapter: one estimator-controller of the core (controllers.hpp),
// stepped exactly as snnctrl::simulate steps it (src/closed_loop.cpp):
//   output u[k] = control(x_true) from the state; then, in doStep,
//   update(z[k+1], u[k], x_ref[k], k+1) once per internal step.
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "model.hpp"
#include "snnctrl/controllers.hpp"
#include "snnctrl/scenario_io.hpp"
#include "value_references.hpp"

namespace snnctrl::fmu {

namespace {

enum Id {
  kSeed, kN, kMaxSpikes, kLambda, kMu, kNu, kDelta, kDScale, kDbarScale, kVoltageNoise, kThresholdDivisor,
  kModelScale, kA, kB, kC, kQ, kR, kQc, kRc, kP0, kXhat0, kKc, kZ, kXref, kXtrue, kU, kXhat, kSpikes, kActive
};

bool uses_delta(const std::string& method) { return method != "lqg"; }

class ControllerModel final : public Model {
 public:
  explicit ControllerModel(const Resources& res)
      : base_(scenario_from_text(res.scenario_text)), method_(res.get("method")) {
    bool known = false;
    for (const auto& m : method_names()) known = known || m == method_;
    if (!known) throw ModelError("resources/fmu.txt: unknown method '" + method_ + "'");
    default_seed_ = std::stoull(res.get("seed"));
    spiking_ = is_spiking_method(method_);
    true_state_ = !spiking_ && base_.feedback == Feedback::TrueState;
    const long nx = base_.model.nx(), nu = base_.model.nu(), nz = base_.model.nz();
    if (nx > static_cast<long>(vr::max_vector_length) || nz > static_cast<long>(vr::max_vector_length) ||
        nu > static_cast<long>(vr::max_vector_length))
      throw ModelError("scenario: at most 1000 states, inputs and measurements are supported");
    auto add = [this](const char* name, unsigned ref, VarType t, Causality c, int id, long rows = 1, long cols = 1,
                      int ndims = 0, bool fmi3_only = false) {
      Variable v;
      v.name = name;
      v.vr = ref;
      v.type = t;
      v.causality = c;
      v.id = id;
      v.rows = rows;
      v.cols = cols;
      v.ndims = ndims;
      v.fmi3_only = fmi3_only;
      vars_.push_back(v);
    };
    const auto P = Causality::Parameter, In = Causality::Input, Out = Causality::Output;
    const auto F = VarType::Float64;
    add("seed", vr::seed, VarType::UInt64, P, kSeed);
    if (spiking_) {
      add("N", vr::N, VarType::Int32, P, kN);
      add("max_spikes_per_step", vr::max_spikes_per_step, VarType::Int32, P, kMaxSpikes);
      add("lambda", vr::lambda, F, P, kLambda);
      add("mu", vr::mu, F, P, kMu);
      add("nu", vr::nu, F, P, kNu);
    }
    if (uses_delta(method_)) add("delta", vr::delta, F, P, kDelta);
    if (spiking_) {
      add("D_scale", vr::D_scale, F, P, kDScale);
      add("Dbar_scale", vr::Dbar_scale, F, P, kDbarScale);
      add("voltage_noise", vr::voltage_noise, F, P, kVoltageNoise);
      add("threshold_divisor", vr::threshold_divisor, F, P, kThresholdDivisor);
    }
    add("model_scale", vr::model_scale, F, P, kModelScale);
    add("A", vr::A, F, P, kA, nx, nx, 2, true);
    add("B", vr::B, F, P, kB, nx, nu, 2, true);
    add("C", vr::C, F, P, kC, nz, nx, 2, true);
    add("Q", vr::Q, F, P, kQ, nx, nx, 2, true);
    add("R", vr::R, F, P, kR, nz, nz, 2, true);
    add("Qc", vr::Qc, F, P, kQc, nx, nx, 2, true);
    add("Rc", vr::Rc, F, P, kRc, nu, nu, 2, true);
    add("P0", vr::P0, F, P, kP0, nx, nx, 2, true);
    add("xhat0", vr::xhat0, F, P, kXhat0, nx, 1, 1, true);
    add("Kc", vr::Kc, F, Causality::CalculatedParameter, kKc, nu, nx, 2, true);
    add("z", vr::z, F, In, kZ, nz, 1, 1);
    add("x_ref", vr::x_ref, F, In, kXref, nx, 1, 1);
    if (true_state_) add("x_true", vr::x_true, F, In, kXtrue, nx, 1, 1);
    add("u", vr::u, F, Out, kU, nu, 1, 1);
    add("x_hat", vr::x_hat, F, Out, kXhat, nx, 1, 1);
    if (spiking_) {
      add("spikes", vr::spikes, VarType::Int32, Out, kSpikes);
      add("active_fraction", vr::active_fraction, F, Out, kActive);
    }
    reset();
  }

  double dt() const override { return base_.dt; }
  long step_index() const override { return k_; }

  double get_float(const Variable& v, std::size_t i) override {
    switch (v.id) {
      case kLambda: return s_.network.lam;
      case kMu: return s_.network.mu;
      case kNu: return s_.network.nu;
      case kDelta: return s_.estimator.delta;
      case kDScale: return s_.network.D_scale;
      case kDbarScale: return s_.network.Dbar_scale;
      case kVoltageNoise: return s_.network.voltage_noise;
      case kThresholdDivisor: return s_.network.threshold_divisor;
      case kModelScale: return s_.estimator.model_scale;
      case kA: return s_.model.A.data()[i];
      case kB: return s_.model.B.data()[i];
      case kC: return s_.model.C.data()[i];
      case kQ: return s_.noise.Q.data()[i];
      case kR: return s_.noise.R.data()[i];
      case kQc: return s_.Qc.data()[i];
      case kRc: return s_.Rc.data()[i];
      case kP0: return s_.P0.data()[i];
      case kXhat0: return s_.xhat0(i);
      case kKc: return engine().lqr_gain().data()[i];
      case kZ: return z_(i);
      case kXref: return x_ref_(i);
      case kXtrue: return x_true_(i);
      case kU: engine(); refresh_u(); return u_(i);
      case kXhat: engine(); return x_hat_(i);
      case kActive: engine(); return active_;
      default: throw ModelError(v.name + ": not a Float64 variable");
    }
  }

  void set_float(const Variable& v, std::size_t i, double x) override {
    if (!std::isfinite(x)) throw ModelError(element_name(v, i) + ": not a finite number");
    switch (v.id) {
      case kLambda: s_.network.lam = x; break;
      case kMu: s_.network.mu = x; break;
      case kNu: s_.network.nu = x; break;
      case kDelta: s_.estimator.delta = x; break;
      case kDScale: s_.network.D_scale = x; break;
      case kDbarScale: s_.network.Dbar_scale = x; break;
      case kVoltageNoise: s_.network.voltage_noise = x; break;
      case kThresholdDivisor: s_.network.threshold_divisor = x; break;
      case kModelScale: s_.estimator.model_scale = x; break;
      case kA: s_.model.A.data()[i] = x; break;
      case kB: s_.model.B.data()[i] = x; break;
      case kC: s_.model.C.data()[i] = x; break;
      case kQ: s_.noise.Q.data()[i] = x; break;
      case kR: s_.noise.R.data()[i] = x; break;
      case kQc: s_.Qc.data()[i] = x; break;
      case kRc: s_.Rc.data()[i] = x; break;
      case kP0: s_.P0.data()[i] = x; break;
      case kXhat0: s_.xhat0(i) = x; break;
      case kZ: z_(i) = x; break;
      case kXref: x_ref_(i) = x; break;
      case kXtrue: x_true_(i) = x; break;
      default: throw ModelError(v.name + ": cannot be set");
    }
  }

  std::int64_t get_int(const Variable& v, std::size_t) override {
    switch (v.id) {
      case kN: return s_.network.N;
      case kMaxSpikes: return s_.network.max_spikes_per_step;
      case kSpikes: engine(); return spikes_;
      default: throw ModelError(v.name + ": not an Int32 variable");
    }
  }

  void set_int(const Variable& v, std::size_t, std::int64_t x) override {
    switch (v.id) {
      case kN:
        if (x < 1 || x > 10000000) throw ModelError("N: must lie in [1, 10^7], got " + std::to_string(x));
        s_.network.N = static_cast<int>(x);
        break;
      case kMaxSpikes:
        if (x < 0 || x > std::numeric_limits<int>::max())
          throw ModelError("max_spikes_per_step: must be >= 0 (0: the default cap), got " + std::to_string(x));
        s_.network.max_spikes_per_step = static_cast<int>(x);
        break;
      default: throw ModelError(v.name + ": cannot be set");
    }
  }

  std::uint64_t get_uint(const Variable& v, std::size_t) override {
    if (v.id != kSeed) throw ModelError(v.name + ": not a UInt64 variable");
    return seed_;
  }

  void set_uint(const Variable& v, std::size_t, std::uint64_t x) override {
    if (v.id != kSeed) throw ModelError(v.name + ": cannot be set");
    seed_ = x;
  }

  void build() override {
    ctrl_.reset();
    Scenario s = s_;
    s.model = LinearModel(s_.model.A, s_.model.B, s_.model.C);  // validates the shapes again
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
    s_ = base_;
    seed_ = default_seed_;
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

  std::string params_blob() const {
    ByteWriter w;
    w.raw(seed_);
    w.raw(s_.network.N);
    w.raw(s_.network.max_spikes_per_step);
    for (double x : {s_.network.lam, s_.network.mu, s_.network.nu, s_.estimator.delta, s_.network.D_scale,
                     s_.network.Dbar_scale, s_.network.voltage_noise, s_.network.threshold_divisor,
                     s_.estimator.model_scale})
      w.put(x);
    for (const Mat* m : {&s_.model.A, &s_.model.B, &s_.model.C, &s_.noise.Q, &s_.noise.R, &s_.Qc, &s_.Rc, &s_.P0})
      w.put(*m);
    w.put(s_.xhat0);
    return w.bytes();
  }

  void apply_params(const std::string& blob) {
    ByteReader r(blob.data(), blob.size());
    Scenario s = s_;
    std::uint64_t seed = 0;
    r.raw(seed);
    r.raw(s.network.N);
    r.raw(s.network.max_spikes_per_step);
    for (double* x : {&s.network.lam, &s.network.mu, &s.network.nu, &s.estimator.delta, &s.network.D_scale,
                      &s.network.Dbar_scale, &s.network.voltage_noise, &s.network.threshold_divisor,
                      &s.estimator.model_scale})
      r.get(*x);
    for (Mat* m : {&s.model.A, &s.model.B, &s.model.C, &s.noise.Q, &s.noise.R, &s.Qc, &s.Rc, &s.P0}) {
      const long rows = m->rows(), cols = m->cols();
      r.get(*m);
      if (m->rows() != rows || m->cols() != cols) throw ModelError("FMU state: matrix sizes do not match this FMU");
    }
    r.get(s.xhat0);
    if (s.xhat0.size() != s_.xhat0.size() || !r.done()) throw ModelError("FMU state: parameters do not match this FMU");
    s_ = s;
    seed_ = seed;
  }

  const Scenario base_;
  const std::string method_;
  std::uint64_t default_seed_ = 0;
  bool spiking_ = false, true_state_ = false;
  Scenario s_;  // base_ with the parameters set through the FMI
  std::uint64_t seed_ = 0;
  Vec z_, x_ref_, x_true_;
  std::unique_ptr<Controller> ctrl_;
  std::string built_params_;
  Vec built_x_ref_;
  long k_ = 0;
  Vec u_, x_hat_;
  int spikes_ = 0;
  double active_ = 0;
};

}  // namespace

std::unique_ptr<Model> make_controller_model(const Resources& res) { return std::make_unique<ControllerModel>(res); }

}  // namespace snnctrl::fmu

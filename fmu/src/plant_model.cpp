// The plant FMU's adapter: the core's Plant (true dynamics, process and sensor noise,
// sensor outliers), stepped as snnctrl::simulate steps it: z[0] is measured once at
// initialisation, then each internal step is x[k+1] = step(x[k], u[k]), z[k+1] = measure().
#include <algorithm>
#include <array>
#include <cmath>

#include "scenario_model.hpp"
#include "snnctrl/plant.hpp"
#include "value_references.hpp"

namespace snnctrl::fmu {

namespace {

class PlantModel final : public ScenarioModel {
 public:
  explicit PlantModel(const Resources& res) : ScenarioModel(res) {
    default_seed_ = std::stoull(res.get("seed"));
    check_sizes();
    const long nx = base_.model.nx(), nu = base_.model.nu(), nz = base_.model.nz();
    const auto F = VarType::Float64;
    add("seed", vr::seed, VarType::UInt64, Causality::Parameter);
    add_system_matrices();
    add("x0", vr::x0, F, Causality::Parameter, nx, 1, 1, true);
    add("u", vr::u, F, Causality::Input, nu, 1, 1);
    add("z", vr::z, F, Causality::Output, nz, 1, 1);
    add("x", vr::x, F, Causality::Output, nx, 1, 1);
    reset();
  }

  long step_index() const override { return plant_ ? plant_->step_index() : 0; }

  void build() override {
    plant_.reset();
    Scenario s = scenario_to_build();
    s.validate();
    limit_ = s.divergence_limit * std::max(1.0, s.x0.cwiseAbs().maxCoeff());
    plant_ = std::make_unique<Plant>(s, seed_);
    z_ = plant_->measure();  // z[0]: part of the sensor stream, as in snnctrl::simulate
    built_params_ = params_blob();
  }

  void unbuild() override { plant_.reset(); }
  bool built() const override { return plant_ != nullptr; }

  void step(long substeps) override {
    Plant& p = engine();
    for (long j = 0; j < substeps; ++j) {
      p.step(u_);
      z_ = p.measure();
      // The bound of snnctrl::check_divergence.
      for (long i = 0; i < p.x().size(); ++i) {
        const double xi = p.x()(i);
        if (!std::isfinite(xi) || std::abs(xi) > limit_) {
          plant_.reset();
          throw ModelError("simulation diverged: plant, step " + std::to_string(p.step_index()) + ", state " +
                           std::to_string(i) + ": " +
                           (std::isfinite(xi) ? "|x| exceeds divergence_limit" : "true state is not finite"));
        }
      }
      if (!z_.allFinite()) {
        plant_.reset();
        throw ModelError("simulation diverged: plant, step " + std::to_string(p.step_index()) +
                         ": measurement is not finite");
      }
    }
  }

  void save(ByteWriter& w) const override {
    put_blob(w, params_blob());
    w.put(u_);
    w.raw(static_cast<char>(plant_ ? 1 : 0));
    if (!plant_) return;
    put_blob(w, built_params_);
    w.put(z_);
    ByteWriter pw;
    plant_->save(pw);
    put_blob(w, pw.bytes());
  }

  void load(ByteReader& r) override {
    const std::string params = get_blob(r);
    Vec u;
    r.get(u);
    if (u.size() != u_.size()) throw ModelError("FMU state: input sizes do not match this FMU");
    char built = 0;
    r.raw(built);
    apply_params(params);
    if (!built) {
      plant_.reset();
      u_ = u;
      return;
    }
    const std::string bparams = get_blob(r);
    Vec z;
    r.get(z);
    const std::string pbytes = get_blob(r);
    if (!plant_ || bparams != built_params_) {
      apply_params(bparams);
      build();
      apply_params(params);
    }
    ByteReader pr(pbytes.data(), pbytes.size());
    plant_->load(pr);
    if (!pr.done()) throw ModelError("FMU state: plant state has trailing bytes");
    u_ = u;
    z_ = z;
  }

  void reset() override {
    plant_.reset();
    reset_params();
    u_ = Vec::Zero(base_.model.nu());
    z_ = Vec::Zero(base_.model.nz());
  }

 private:
  Plant& engine() {
    if (!plant_) throw ModelError("the plant is not initialised (call exitInitializationMode first)");
    return *plant_;
  }

  double* param(unsigned ref, std::size_t i) override {
    return ref == vr::x0 ? s_.x0.data() + i : ScenarioModel::param(ref, i);
  }

  double get_signal(const Variable& v, std::size_t i) override {
    switch (v.vr) {
      case vr::u: return u_(i);
      case vr::z: engine(); return z_(i);
      case vr::x: return engine().x()(i);
      default: throw ModelError(v.name + ": not a Float64 variable");
    }
  }

  void set_signal(const Variable& v, std::size_t i, double x) override {
    if (v.vr != vr::u) throw ModelError(v.name + ": cannot be set");
    u_(i) = x;
  }

  // The matrices in the order of the state bytes; one list for writing and for reading.
  template <class S>
  static auto matrices(S& s) {
    return std::array{&s.model.A, &s.model.B, &s.model.C, &s.noise.Q, &s.noise.R};
  }

  void put_params(ByteWriter& w) const override {
    for (const Mat* m : matrices(s_)) w.put(*m);
    w.put(s_.x0);
  }

  void get_params(ByteReader& r, Scenario& s) const override {
    for (Mat* m : matrices(s)) get_matrix(r, *m);
    get_vector(r, s.x0);
  }

  double limit_ = 0;  // |x| beyond it: diverged (set by build)
  Vec u_, z_;
  std::unique_ptr<Plant> plant_;
};

}  // namespace

std::unique_ptr<Model> make_plant_model(const Resources& res) { return std::make_unique<PlantModel>(res); }

}  // namespace snnctrl::fmu

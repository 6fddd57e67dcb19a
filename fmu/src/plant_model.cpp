// The plant FMU's adapter: the core's Plant (true dynamics, process and sensor noise,
// sensor outliers), stepped as snnctrl::simulate steps it: z[0] is measured once at
// initialisation, then each internal step is x[k+1] = step(x[k], u[k]), z[k+1] = measure().
#include <algorithm>
#include <cmath>

#include "model.hpp"
#include "snnctrl/plant.hpp"
#include "snnctrl/scenario_io.hpp"
#include "value_references.hpp"

namespace snnctrl::fmu {

namespace {

enum Id { kSeed, kA, kB, kC, kQ, kR, kX0, kU, kZ, kX };

class PlantModel final : public Model {
 public:
  explicit PlantModel(const Resources& res) : base_(scenario_from_text(res.scenario_text)) {
    default_seed_ = std::stoull(res.get("seed"));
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
    const auto P = Causality::Parameter;
    const auto F = VarType::Float64;
    add("seed", vr::seed, VarType::UInt64, P, kSeed);
    add("A", vr::A, F, P, kA, nx, nx, 2, true);
    add("B", vr::B, F, P, kB, nx, nu, 2, true);
    add("C", vr::C, F, P, kC, nz, nx, 2, true);
    add("Q", vr::Q, F, P, kQ, nx, nx, 2, true);
    add("R", vr::R, F, P, kR, nz, nz, 2, true);
    add("x0", vr::x0, F, P, kX0, nx, 1, 1, true);
    add("u", vr::u, F, Causality::Input, kU, nu, 1, 1);
    add("z", vr::z, F, Causality::Output, kZ, nz, 1, 1);
    add("x", vr::x, F, Causality::Output, kX, nx, 1, 1);
    reset();
  }

  double dt() const override { return base_.dt; }
  long step_index() const override { return plant_ ? plant_->step_index() : 0; }

  double get_float(const Variable& v, std::size_t i) override {
    switch (v.id) {
      case kA: return s_.model.A.data()[i];
      case kB: return s_.model.B.data()[i];
      case kC: return s_.model.C.data()[i];
      case kQ: return s_.noise.Q.data()[i];
      case kR: return s_.noise.R.data()[i];
      case kX0: return s_.x0(i);
      case kU: return u_(i);
      case kZ: engine(); return z_(i);
      case kX: return engine().x()(i);
      default: throw ModelError(v.name + ": not a Float64 variable");
    }
  }

  void set_float(const Variable& v, std::size_t i, double x) override {
    if (!std::isfinite(x)) throw ModelError(element_name(v, i) + ": not a finite number");
    switch (v.id) {
      case kA: s_.model.A.data()[i] = x; break;
      case kB: s_.model.B.data()[i] = x; break;
      case kC: s_.model.C.data()[i] = x; break;
      case kQ: s_.noise.Q.data()[i] = x; break;
      case kR: s_.noise.R.data()[i] = x; break;
      case kX0: s_.x0(i) = x; break;
      case kU: u_(i) = x; break;
      default: throw ModelError(v.name + ": cannot be set");
    }
  }

  std::int64_t get_int(const Variable& v, std::size_t) override { throw ModelError(v.name + ": not an Int32 variable"); }
  void set_int(const Variable& v, std::size_t, std::int64_t) override { throw ModelError(v.name + ": cannot be set"); }
  std::uint64_t get_uint(const Variable& v, std::size_t) override {
    if (v.id != kSeed) throw ModelError(v.name + ": not a UInt64 variable");
    return seed_;
  }
  void set_uint(const Variable& v, std::size_t, std::uint64_t x) override {
    if (v.id != kSeed) throw ModelError(v.name + ": cannot be set");
    seed_ = x;
  }

  void build() override {
    plant_.reset();
    Scenario s = s_;
    s.model = LinearModel(s_.model.A, s_.model.B, s_.model.C);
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
    s_ = base_;
    seed_ = default_seed_;
    u_ = Vec::Zero(base_.model.nu());
    z_ = Vec::Zero(base_.model.nz());
  }

 private:
  Plant& engine() {
    if (!plant_) throw ModelError("the plant is not initialised (call exitInitializationMode first)");
    return *plant_;
  }

  std::string params_blob() const {
    ByteWriter w;
    w.raw(seed_);
    for (const Mat* m : {&s_.model.A, &s_.model.B, &s_.model.C, &s_.noise.Q, &s_.noise.R}) w.put(*m);
    w.put(s_.x0);
    return w.bytes();
  }

  void apply_params(const std::string& blob) {
    ByteReader r(blob.data(), blob.size());
    Scenario s = s_;
    std::uint64_t seed = 0;
    r.raw(seed);
    for (Mat* m : {&s.model.A, &s.model.B, &s.model.C, &s.noise.Q, &s.noise.R}) {
      const long rows = m->rows(), cols = m->cols();
      r.get(*m);
      if (m->rows() != rows || m->cols() != cols) throw ModelError("FMU state: matrix sizes do not match this FMU");
    }
    r.get(s.x0);
    if (s.x0.size() != s_.x0.size() || !r.done()) throw ModelError("FMU state: parameters do not match this FMU");
    s_ = s;
    seed_ = seed;
  }

  const Scenario base_;
  std::uint64_t default_seed_ = 0;
  Scenario s_;
  double limit_ = 0;
  std::uint64_t seed_ = 0;
  Vec u_, z_;
  std::unique_ptr<Plant> plant_;
  std::string built_params_;
};

}  // namespace

std::unique_ptr<Model> make_plant_model(const Resources& res) { return std::make_unique<PlantModel>(res); }

}  // namespace snnctrl::fmu

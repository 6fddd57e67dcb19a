// The plant FMU's adapter: the core's Plant (true dynamics, process and sensor noise,
// sensor outliers), stepped as snnctrl::simulate steps it: z[0] is measured once at
// initialisation, then each internal step is x[k+1] = step(x[k], u[k]), z[k+1] = measure().
#include <string>

#include "scenario_model.hpp"
#include "snnctrl/loop_rules.hpp"
#include "snnctrl/plant.hpp"

namespace snnctrl::fmu {

namespace {

class PlantModel final : public ScenarioModel {
 public:
  explicit PlantModel(const Resources& res) : ScenarioModel(res, Kind::Plant, "") {}

  long step_index() const override { return plant_ ? plant_->step_index() : 0; }

  void build() override {
    plant_.reset();
    Scenario s = scenario_to_build();
    s.validate();
    bound_ = divergence_bound(s);
    plant_ = std::make_unique<Plant>(s, v_.seed);
    v_.z = plant_->measure();  // z[0]: part of the sensor stream, as in snnctrl::simulate
    v_.x = plant_->x();
    built_params_ = params_blob();
  }

  void unbuild() override { plant_.reset(); }
  bool built() const override { return plant_ != nullptr; }

  void step(long substeps) override {
    require_built();
    Plant& p = *plant_;
    for (long j = 0; j < substeps; ++j) {
      p.step(v_.u);
      v_.z = p.measure();
      v_.x = p.x();
      for (long i = 0; i < v_.x.size(); ++i) {
        if (const char* why = state_divergence(v_.x(i), bound_)) {
          plant_.reset();
          throw ModelError("simulation diverged: plant, step " + std::to_string(p.step_index()) + ", state " +
                           std::to_string(i) + ": " + why);
        }
      }
      if (!v_.z.allFinite()) {
        plant_.reset();
        throw ModelError("simulation diverged: plant, step " + std::to_string(p.step_index()) +
                         ": measurement is not finite");
      }
    }
  }

 private:
  void save_core(ByteWriter& w) const override { plant_->save(w); }

  void load_core(const std::string& built_params, const std::string& bytes) override {
    if (!plant_ || built_params != built_params_) {
      const std::string params = params_blob();
      apply_params(built_params);
      build();
      apply_params(params);
    }
    ByteReader r(bytes.data(), bytes.size());
    plant_->load(r);
    if (!r.done()) throw ModelError("FMU state: plant state has trailing bytes");
  }

  double bound_ = 0;  // |x| beyond it: diverged (set by build)
  std::unique_ptr<Plant> plant_;
};

}  // namespace

std::unique_ptr<Model> make_plant_model(const Resources& res) { return std::make_unique<PlantModel>(res); }

}  // namespace snnctrl::fmu

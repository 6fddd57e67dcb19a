// The plant FMU's adapter: the core's stepping plant (stepping.hpp: true dynamics,
// process and sensor noise, sensor outliers and the loop's rules), stepped as
// snnctrl::simulate steps it: z[0] is measured once at initialisation, then each internal
// step is z[k+1] = step(u[k]).
#include <memory>
#include <string>

#include "scenario_model.hpp"
#include "snnctrl/stepping.hpp"

namespace snnctrl::fmu {

namespace {

class PlantModel final : public ScenarioModel {
 public:
  explicit PlantModel(const Resources& res) : ScenarioModel(res, Kind::Plant, "") {}

  long step_index() const override { return plant_ ? plant_->k() : 0; }

  void build() override {
    plant_.reset();
    plant_ = std::make_unique<SteppingPlant>(std::make_shared<const Scenario>(scenario_to_build()), v_.seed);
    v_.z = plant_->z();
    v_.x = plant_->x();
    built_params_ = params_blob();
  }

  double step_work() const override {  // the matrix products and noise draws, the two-body truth
    const double nx = static_cast<double>(base_.model.nx());
    return 2000 + 10 * nx * (nx + base_.model.nu() + base_.model.nz()) + (base_.truth.kind == Truth::Linear ? 0 : 20000);
  }

  void unbuild() override { plant_.reset(); }
  bool built() const override { return plant_ != nullptr; }

  void step(long substeps) override {
    require_built();
    for (long j = 0; j < substeps; ++j) {
      try {
        v_.z = plant_->step(v_.u);
      } catch (const SimulationDiverged& e) {
        plant_.reset();  // it must be initialised again
        throw ModelError(e.what());
      }
      v_.x = plant_->x();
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
    plant_->load(r);  // every field checked before any is written, to the last byte
  }

  std::unique_ptr<SteppingPlant> plant_;
};

}  // namespace

std::unique_ptr<Model> make_plant_model(const Resources& res) { return std::make_unique<PlantModel>(res); }

}  // namespace snnctrl::fmu

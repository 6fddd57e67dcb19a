// What the controller and plant adapters share: the scenario of the resources, the
// variables of the FMU (variables.hpp) and their values, get and set through the table's
// accessors, and the FMU state bytes of the parameters and signals. Each adapter adds
// its core object: how to build it, step it and save its dynamic state.
#pragma once
#include <cstdint>
#include <string>

#include "model.hpp"
#include "snnctrl/scenario.hpp"

namespace snnctrl::fmu {

class ScenarioModel : public Model {
 public:
  double dt() const final { return base_.dt; }
  double get_float(const Variable& v, std::size_t i) final;
  void set_float(const Variable& v, std::size_t i, double x) final;
  std::int64_t get_int(const Variable& v, std::size_t i) final;
  void set_int(const Variable& v, std::size_t i, std::int64_t x) final;
  std::uint64_t get_uint(const Variable& v, std::size_t i) final;
  void set_uint(const Variable& v, std::size_t i, std::uint64_t x) final;
  // Parameters, inputs, and once built the outputs and the core object's state.
  void save(ByteWriter& w) const final;
  void load(ByteReader& r) final;
  void reset() final;

 protected:
  // kind and method: from resources/fmu.txt (the method is ignored for the plant).
  ScenarioModel(const Resources& res, Kind kind, const std::string& method);

  // Before an output or calculated parameter is read (the model is built): the
  // adapter may bring it up to date.
  virtual void refresh(const Variable&) {}
  // The core object's bytes, and its restoration: rebuild it from the parameters
  // `built_params` it was built with where they differ, then load `bytes`.
  virtual void save_core(ByteWriter& w) const = 0;
  virtual void load_core(const std::string& built_params, const std::string& bytes) = 0;

  // The parameters as bytes (table order). apply_params reads them back and changes
  // nothing unless all of them fit this FMU.
  std::string params_blob() const;
  void apply_params(const std::string& blob);

  // The scenario of the parameters, with the model made again from the matrices set
  // through the FMI (which checks their shapes).
  Scenario scenario_to_build() const;
  // "the controller is not initialised ..." unless built().
  void require_built() const;

  const Scenario base_;
  const Context ctx_;
  const std::uint64_t default_seed_;
  Values v_;                  // the current values of every variable
  std::string built_params_;  // params_blob() when the core object was built

 private:
  void put_values(ByteWriter& w, Causality c) const;
  void get_values(ByteReader& r, Causality c, Values& into) const;
};

}  // namespace snnctrl::fmu

// What the controller and plant adapters share: the scenario of the resources and its
// copy with the parameters set through the FMI, the seed, the variable table, the
// Float64 parameters as fields of that scenario (one table for get and set), and the
// parameters' bytes in the FMU state. Each adapter adds its core object, its inputs and
// outputs. Variables are told apart by value reference (value_references.hpp).
#pragma once
#include <cstdint>
#include <string>

#include "model.hpp"
#include "snnctrl/scenario.hpp"

namespace snnctrl::fmu {

class ScenarioModel : public Model {
 public:
  double dt() const final { return base_.dt; }
  // A Float64 variable is a scenario field (param()) or an input or output (the signals).
  double get_float(const Variable& v, std::size_t i) final;
  void set_float(const Variable& v, std::size_t i, double x) final;
  // No Int32 variables unless the adapter has some.
  std::int64_t get_int(const Variable& v, std::size_t i) override;
  void set_int(const Variable& v, std::size_t i, std::int64_t x) override;
  // The one UInt64 variable: the seed.
  std::uint64_t get_uint(const Variable& v, std::size_t i) final;
  void set_uint(const Variable& v, std::size_t i, std::uint64_t x) final;

 protected:
  explicit ScenarioModel(const Resources& res);
  // Throws unless the states, inputs and measurements fit their value-reference blocks.
  void check_sizes() const;
  void add(const char* name, unsigned ref, VarType t, Causality c, long rows = 1, long cols = 1, int ndims = 0,
           bool fmi3_only = false);
  // A, B, C, Q, R: FMI 3 array parameters of both adapters.
  void add_system_matrices();

  // Element i of the field of s_ behind Float64 parameter `ref` (here the system
  // matrices); null when `ref` is not a parameter.
  virtual double* param(unsigned ref, std::size_t i);
  virtual double get_signal(const Variable& v, std::size_t i) = 0;
  virtual void set_signal(const Variable& v, std::size_t i, double x) = 0;

  // The parameters as bytes: the seed, then put_params. apply_params reads them back
  // through get_params and changes nothing unless all of them fit this FMU.
  std::string params_blob() const;
  void apply_params(const std::string& blob);
  virtual void put_params(ByteWriter& w) const = 0;
  virtual void get_params(ByteReader& r, Scenario& s) const = 0;
  // These two throw unless the matrix (the vector) keeps its size.
  static void get_matrix(ByteReader& r, Mat& m);
  static void get_vector(ByteReader& r, Vec& v);

  // s_ with the model made again from the matrices set through the FMI, which checks
  // their shapes before the core object is built.
  Scenario scenario_to_build() const;
  // Parameters back to their start values.
  void reset_params();

  const Scenario base_;
  Scenario s_;
  std::uint64_t default_seed_ = 0, seed_ = 0;
  std::string built_params_;  // params_blob() when the core object was built
};

}  // namespace snnctrl::fmu

#include "scenario_model.hpp"

#include <cmath>

#include "snnctrl/scenario_io.hpp"
#include "value_references.hpp"

namespace snnctrl::fmu {

ScenarioModel::ScenarioModel(const Resources& res) : base_(scenario_from_text(res.scenario_text)) {}

void ScenarioModel::check_sizes() const {
  const long n = static_cast<long>(vr::max_vector_length);
  if (base_.model.nx() > n || base_.model.nz() > n || base_.model.nu() > n)
    throw ModelError("scenario: at most 1000 states, inputs and measurements are supported");
}

void ScenarioModel::add(const char* name, unsigned ref, VarType t, Causality c, long rows, long cols, int ndims,
                        bool fmi3_only) {
  vars_.push_back(Variable{name, ref, t, c, rows, cols, ndims, fmi3_only});
}

void ScenarioModel::add_system_matrices() {
  const long nx = base_.model.nx(), nu = base_.model.nu(), nz = base_.model.nz();
  const auto F = VarType::Float64;
  const auto P = Causality::Parameter;
  add("A", vr::A, F, P, nx, nx, 2, true);
  add("B", vr::B, F, P, nx, nu, 2, true);
  add("C", vr::C, F, P, nz, nx, 2, true);
  add("Q", vr::Q, F, P, nx, nx, 2, true);
  add("R", vr::R, F, P, nz, nz, 2, true);
}

double* ScenarioModel::param(unsigned ref, std::size_t i) {
  switch (ref) {
    case vr::A: return s_.model.A.data() + i;
    case vr::B: return s_.model.B.data() + i;
    case vr::C: return s_.model.C.data() + i;
    case vr::Q: return s_.noise.Q.data() + i;
    case vr::R: return s_.noise.R.data() + i;
    default: return nullptr;
  }
}

double ScenarioModel::get_float(const Variable& v, std::size_t i) {
  if (const double* p = param(v.vr, i)) return *p;
  return get_signal(v, i);
}

void ScenarioModel::set_float(const Variable& v, std::size_t i, double x) {
  if (!std::isfinite(x)) throw ModelError(element_name(v, i) + ": not a finite number");
  if (double* p = param(v.vr, i))
    *p = x;
  else
    set_signal(v, i, x);
}

std::int64_t ScenarioModel::get_int(const Variable& v, std::size_t) {
  throw ModelError(v.name + ": not an Int32 variable");
}

void ScenarioModel::set_int(const Variable& v, std::size_t, std::int64_t) { throw ModelError(v.name + ": cannot be set"); }

std::uint64_t ScenarioModel::get_uint(const Variable& v, std::size_t) {
  if (v.vr != vr::seed) throw ModelError(v.name + ": not a UInt64 variable");
  return seed_;
}

void ScenarioModel::set_uint(const Variable& v, std::size_t, std::uint64_t x) {
  if (v.vr != vr::seed) throw ModelError(v.name + ": cannot be set");
  seed_ = x;
}

std::string ScenarioModel::params_blob() const {
  ByteWriter w;
  w.raw(seed_);
  put_params(w);
  return w.bytes();
}

void ScenarioModel::apply_params(const std::string& blob) {
  ByteReader r(blob.data(), blob.size());
  Scenario s = s_;
  std::uint64_t seed = 0;
  r.raw(seed);
  get_params(r, s);
  if (!r.done()) throw ModelError("FMU state: parameters do not match this FMU");
  s_ = s;
  seed_ = seed;
}

void ScenarioModel::get_matrix(ByteReader& r, Mat& m) {
  const long rows = m.rows(), cols = m.cols();
  r.get(m);
  if (m.rows() != rows || m.cols() != cols) throw ModelError("FMU state: matrix sizes do not match this FMU");
}

void ScenarioModel::get_vector(ByteReader& r, Vec& v) {
  const long n = v.size();
  r.get(v);
  if (v.size() != n) throw ModelError("FMU state: parameters do not match this FMU");
}

Scenario ScenarioModel::scenario_to_build() const {
  Scenario s = s_;
  s.model = LinearModel(s_.model.A, s_.model.B, s_.model.C);
  return s;
}

void ScenarioModel::reset_params() {
  s_ = base_;
  seed_ = default_seed_;
}

}  // namespace snnctrl::fmu

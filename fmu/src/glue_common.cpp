#include "glue_common.hpp"

#include <cmath>
#include <sstream>

namespace snnctrl::fmu {

namespace {
constexpr char kStateMagic[8] = {'S', 'N', 'N', 'F', 'M', 'U', 'S', '1'};
}

const char* phase_name(Phase p) {
  switch (p) {
    case Phase::Instantiated: return "Instantiated";
    case Phase::InitializationMode: return "InitializationMode";
    case Phase::StepComplete: return "StepComplete";
    case Phase::Terminated: return "Terminated";
    case Phase::Error: return "Error";
  }
  return "?";
}

void Instance::index_variables() {
  scalars.clear();
  arrays.clear();
  for (const Variable& v : model->variables()) {
    arrays[v.vr] = &v;
    if (v.fmi3_only) continue;
    for (std::size_t i = 0; i < v.size(); ++i) scalars[v.vr + static_cast<unsigned>(i)] = {&v, i};
  }
}

void Instance::prepare_read(const Variable& v) {
  const bool computed = v.causality == Causality::Output || v.causality == Causality::CalculatedParameter;
  if (computed && phase == Phase::InitializationMode && !model->built()) model->build();
}

void Instance::prepare_write(const Variable& v, std::size_t i) const {
  switch (v.causality) {
    case Causality::Parameter:
      if (phase != Phase::Instantiated && phase != Phase::InitializationMode)
        throw ModelError("parameter " + element_name(v, i) + " is fixed after initialisation");
      break;
    case Causality::Input: break;
    default: throw ModelError(element_name(v, i) + " is an output and cannot be set");
  }
}

void Instance::after_write() {
  if (phase != Phase::StepComplete && model->built()) model->unbuild();
}

long Instance::substeps(double t, double h) const {
  const double dt = model->dt();
  if (!std::isfinite(h) || !(h > 0)) {
    std::ostringstream m;
    m.precision(17);
    m << "communicationStepSize " << h << " must be positive";
    throw ModelError(m.str());
  }
  const double m = std::round(h / dt);
  if (m < 1 || std::abs(h - m * dt) > 1e-6 * dt || m > 1e12) {
    std::ostringstream s;
    s.precision(17);
    s << "communicationStepSize " << h << " is not a multiple of the scenario's dt = " << dt;
    throw ModelError(s.str());
  }
  const double now = time();
  if (!std::isfinite(t) || std::abs(t - now) > 1e-6 * dt + 1e-12 * std::abs(now)) {
    std::ostringstream s;
    s.precision(17);
    s << "currentCommunicationPoint " << t << " differs from the FMU's time " << now
      << " (the FMU cannot step back or skip; restore an FMU state instead)";
    throw ModelError(s.str());
  }
  return static_cast<long>(m);
}

void Instance::log(LogLevel level, const char* category, const std::string& message) const {
  if (sink) sink(level, category, message);
}

void Instance::debug(const std::string& message) const {
  if (debug_logging && debug_categories.count("logCalls")) log(LogLevel::Debug, "logCalls", message);
}

void Instance::fail(const char* function, const std::string& what) {
  phase = Phase::Error;
  log(LogLevel::Error, "logStatusError", std::string(function) + ": " + what);
}

void require_phase(const Instance& inst, const char* function, std::initializer_list<Phase> allowed) {
  for (Phase p : allowed)
    if (inst.phase == p) return;
  throw ModelError(std::string("not allowed in state ") + phase_name(inst.phase));
  (void)function;
}

std::string Instance::save_state() const {
  ByteWriter w;
  for (char c : kStateMagic) w.raw(c);
  w.raw(static_cast<std::int32_t>(1));
  put_blob(w, guid);
  w.raw(static_cast<char>(phase));
  w.put(start_time);
  ByteWriter mw;
  model->save(mw);
  put_blob(w, mw.bytes());
  return w.bytes();
}

void Instance::check_state(const std::string& bytes) const {
  ByteReader r(bytes.data(), bytes.size());
  for (char c : kStateMagic) {
    char got = 0;
    r.raw(got);
    if (got != c) throw ModelError("not an snnctrl FMU state");
  }
  std::int32_t format = 0;
  r.raw(format);
  if (format != 1) throw ModelError("unsupported FMU state format " + std::to_string(format));
  const std::string g = get_blob(r);
  if (g != guid) throw ModelError("the FMU state belongs to another FMU (GUID " + g + ")");
  char p = 0;
  r.raw(p);
  if (p < 0 || p > static_cast<char>(Phase::Terminated)) throw ModelError("FMU state: invalid phase");
}

void Instance::load_state(const std::string& bytes) {
  check_state(bytes);
  ByteReader r(bytes.data(), bytes.size());
  for (std::size_t i = 0; i < sizeof kStateMagic; ++i) {
    char c;
    r.raw(c);
  }
  std::int32_t format = 0;
  r.raw(format);
  get_blob(r);
  char p = 0;
  r.raw(p);
  double t0 = 0;
  r.get(t0);
  const std::string mbytes = get_blob(r);
  if (!r.done()) throw ModelError("FMU state: trailing bytes");
  ByteReader mr(mbytes.data(), mbytes.size());
  model->load(mr);
  if (!mr.done()) throw ModelError("FMU state: trailing model bytes");
  const Phase restored = static_cast<Phase>(p);
  if ((restored == Phase::StepComplete || restored == Phase::Terminated) && !model->built())
    throw ModelError("FMU state: initialised state without the model");
  start_time = t0;
  phase = restored;
}

}  // namespace snnctrl::fmu

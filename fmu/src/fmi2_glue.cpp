// FMI 2.0 co-simulation: the C API and its state machine around the model adapter.
// Every exported function catches everything; errors are logged through the importer's
// logger and returned as fmi2Error (fmi2Discard where FMI 2 asks for it). The library
// exports the fmi2* functions only (version script fmi2.map, hidden visibility).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <new>
#include <string>

#include "fmi2Functions.h"
#include "glue_common.hpp"

#ifndef SNNCTRL_FMU_KIND
#error "SNNCTRL_FMU_KIND must be \"controller\" or \"plant\""
#endif

using namespace snnctrl::fmu;

namespace {

struct Fmi2Instance : Instance {
  fmi2CallbackFunctions callbacks{};
};

// printf-style loggers: the message is passed as the format, so '%' is doubled.
std::string escape_percent(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    out += c;
    if (c == '%') out += '%';
  }
  return out;
}

void log_without_instance(const fmi2CallbackFunctions* f, fmi2String name, const std::string& msg) {
  if (f && f->logger)
    f->logger(f->componentEnvironment, name ? name : "?", fmi2Error, "logStatusError", "%s",
              escape_percent(msg).c_str());
}

Fmi2Instance* as_instance(fmi2Component c) {
  auto* inst = static_cast<Fmi2Instance*>(c);
  if (!inst || inst->magic != Instance::kMagic) return nullptr;
  return inst;
}

// Runs body(inst); turns every exception into a logged fmi2Error (and the Error phase).
template <class Body>
fmi2Status guarded(fmi2Component c, const char* function, Body&& body) {
  Fmi2Instance* inst = as_instance(c);
  if (!inst) return fmi2Error;
  try {
    inst->debug(function);
    return body(*inst);
  } catch (const std::exception& e) {
    inst->fail(function, e.what());
  } catch (...) {
    inst->fail(function, "unknown error");
  }
  return fmi2Error;
}

const Variable& real_var(Instance& inst, fmi2ValueReference vr, std::size_t& index) {
  auto it = inst.scalars.find(vr);
  if (it == inst.scalars.end() || it->second.first->type != VarType::Float64)
    throw ModelError("no Real variable has value reference " + std::to_string(vr));
  index = it->second.second;
  return *it->second.first;
}

const Variable& int_var(Instance& inst, fmi2ValueReference vr, std::size_t& index) {
  auto it = inst.scalars.find(vr);
  if (it == inst.scalars.end() || it->second.first->type == VarType::Float64)
    throw ModelError("no Integer variable has value reference " + std::to_string(vr));
  index = it->second.second;
  return *it->second.first;
}

void check_arrays(std::size_t nvr, const void* vr, const void* value) {
  if (nvr > 0 && (!vr || !value)) throw ModelError("null value reference or value array");
}

const std::initializer_list<Phase> kReadable = {Phase::InitializationMode, Phase::StepComplete, Phase::Terminated,
                                                Phase::Error};
const std::initializer_list<Phase> kWritable = {Phase::Instantiated, Phase::InitializationMode, Phase::StepComplete};
const std::initializer_list<Phase> kStateAccess = {Phase::Instantiated, Phase::InitializationMode, Phase::StepComplete,
                                                   Phase::Terminated};

StateBlob* as_state(fmi2FMUstate s) {
  auto* b = static_cast<StateBlob*>(s);
  if (!b || b->magic != StateBlob::kMagic) throw ModelError("invalid FMU state pointer");
  return b;
}

}  // namespace

extern "C" {

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
  return guarded(c, "fmi2SetDebugLogging", [&](Instance& inst) {
    static const char* known[] = {"logStatusError", "logStatusWarning", "logCalls"};
    if (nCategories > 0 && !categories) throw ModelError("null categories array");
    std::set<std::string> chosen;
    if (nCategories == 0) {
      chosen.insert(std::begin(known), std::end(known));
    } else {
      for (size_t i = 0; i < nCategories; ++i) {
        const std::string cat = categories[i] ? categories[i] : "";
        bool ok = false;
        for (const char* k : known) ok = ok || cat == k;
        if (!ok) throw ModelError("unknown log category '" + cat + "' (known: logStatusError, logStatusWarning, logCalls)");
        chosen.insert(cat);
      }
    }
    inst.debug_logging = loggingOn != fmi2False;
    for (const auto& cat : chosen) {
      if (loggingOn)
        inst.debug_categories.insert(cat);
      else
        inst.debug_categories.erase(cat);
    }
    return fmi2OK;
  });
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions* functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
  (void)visible;
  Fmi2Instance* inst = nullptr;
  try {
    if (!functions) return nullptr;
    if (!instanceName || !*instanceName) {
      log_without_instance(functions, instanceName, "fmi2Instantiate: instanceName must be a non-empty string");
      return nullptr;
    }
    if (fmuType != fmi2CoSimulation) {
      log_without_instance(functions, instanceName,
                           "fmi2Instantiate: this FMU supports co-simulation only (fmuType fmi2CoSimulation)");
      return nullptr;
    }
    if (!fmuGUID || !fmuResourceLocation) {
      log_without_instance(functions, instanceName, "fmi2Instantiate: fmuGUID and fmuResourceLocation are required");
      return nullptr;
    }
    Resources res = load_resources(fmuResourceLocation);
    const std::string guid = res.get("guid");
    if (guid != fmuGUID) {
      log_without_instance(functions, instanceName,
                           std::string("fmi2Instantiate: GUID mismatch: modelDescription.xml says ") + fmuGUID +
                               ", resources/fmu.txt says " + guid);
      return nullptr;
    }
    if (res.get("kind") != SNNCTRL_FMU_KIND) {
      log_without_instance(functions, instanceName,
                           "fmi2Instantiate: the resources describe a " + res.get("kind") + " FMU, this binary is the " +
                               SNNCTRL_FMU_KIND);
      return nullptr;
    }
    if (res.get("fmi") != "2") {
      log_without_instance(functions, instanceName, "fmi2Instantiate: the resources are for FMI " + res.get("fmi"));
      return nullptr;
    }
    inst = new Fmi2Instance();
    inst->callbacks = *functions;
    inst->name = instanceName;
    inst->guid = guid;
    inst->debug_logging = loggingOn != fmi2False;
    if (inst->debug_logging) inst->debug_categories = {"logStatusError", "logStatusWarning", "logCalls"};
    inst->sink = [inst](LogLevel level, const char* category, const std::string& msg) {
      const fmi2CallbackFunctions& f = inst->callbacks;
      if (!f.logger) return;
      const fmi2Status st = level == LogLevel::Error ? fmi2Error : level == LogLevel::Warning ? fmi2Warning : fmi2OK;
      f.logger(f.componentEnvironment, inst->name.c_str(), st, category, "%s", escape_percent(msg).c_str());
    };
    inst->resources = std::move(res);
    inst->model = std::string(SNNCTRL_FMU_KIND) == "controller" ? make_controller_model(inst->resources)
                                                                 : make_plant_model(inst->resources);
    inst->index_variables();
    inst->debug("fmi2Instantiate");
    return inst;
  } catch (const std::exception& e) {
    log_without_instance(functions, instanceName, std::string("fmi2Instantiate: ") + e.what());
  } catch (...) {
    log_without_instance(functions, instanceName, "fmi2Instantiate: unknown error");
  }
  delete inst;
  return nullptr;
}

void fmi2FreeInstance(fmi2Component c) {
  Fmi2Instance* inst = as_instance(c);
  if (!inst) return;
  try {
    inst->debug("fmi2FreeInstance");
  } catch (...) {
  }
  inst->magic = 0;
  delete inst;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
  (void)toleranceDefined;
  (void)tolerance;
  return guarded(c, "fmi2SetupExperiment", [&](Instance& inst) {
    require_phase(inst, "fmi2SetupExperiment", {Phase::Instantiated});
    if (!std::isfinite(startTime)) throw ModelError("startTime must be finite");
    if (stopTimeDefined && !(stopTime >= startTime)) throw ModelError("stopTime must not lie before startTime");
    inst.start_time = startTime;
    return fmi2OK;
  });
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  return guarded(c, "fmi2EnterInitializationMode", [&](Instance& inst) {
    require_phase(inst, "fmi2EnterInitializationMode", {Phase::Instantiated});
    inst.phase = Phase::InitializationMode;
    return fmi2OK;
  });
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  return guarded(c, "fmi2ExitInitializationMode", [&](Instance& inst) {
    require_phase(inst, "fmi2ExitInitializationMode", {Phase::InitializationMode});
    if (!inst.model->built()) inst.model->build();
    inst.phase = Phase::StepComplete;
    return fmi2OK;
  });
}

fmi2Status fmi2Terminate(fmi2Component c) {
  return guarded(c, "fmi2Terminate", [&](Instance& inst) {
    require_phase(inst, "fmi2Terminate", {Phase::StepComplete});
    inst.phase = Phase::Terminated;
    return fmi2OK;
  });
}

fmi2Status fmi2Reset(fmi2Component c) {
  return guarded(c, "fmi2Reset", [&](Instance& inst) {
    inst.model->reset();
    inst.start_time = 0;
    inst.phase = Phase::Instantiated;
    return fmi2OK;
  });
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
  return guarded(c, "fmi2GetReal", [&](Instance& inst) {
    require_phase(inst, "fmi2GetReal", kReadable);
    check_arrays(nvr, vr, value);
    for (size_t k = 0; k < nvr; ++k) {
      std::size_t i = 0;
      const Variable& v = real_var(inst, vr[k], i);
      inst.prepare_read(v);
      value[k] = inst.model->get_float(v, i);
    }
    return fmi2OK;
  });
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
  return guarded(c, "fmi2GetInteger", [&](Instance& inst) {
    require_phase(inst, "fmi2GetInteger", kReadable);
    check_arrays(nvr, vr, value);
    for (size_t k = 0; k < nvr; ++k) {
      std::size_t i = 0;
      const Variable& v = int_var(inst, vr[k], i);
      inst.prepare_read(v);
      if (v.type == VarType::UInt64) {
        const std::uint64_t x = inst.model->get_uint(v, i);
        if (x > static_cast<std::uint64_t>(std::numeric_limits<fmi2Integer>::max()))
          throw ModelError(v.name + " = " + std::to_string(x) + " does not fit an fmi2Integer");
        value[k] = static_cast<fmi2Integer>(x);
      } else {
        value[k] = static_cast<fmi2Integer>(inst.model->get_int(v, i));
      }
    }
    return fmi2OK;
  });
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
  return guarded(c, "fmi2GetBoolean", [&](Instance& inst) {
    require_phase(inst, "fmi2GetBoolean", kReadable);
    check_arrays(nvr, vr, value);
    if (nvr > 0) throw ModelError("no Boolean variable has value reference " + std::to_string(vr[0]));
    return fmi2OK;
  });
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
  return guarded(c, "fmi2GetString", [&](Instance& inst) {
    require_phase(inst, "fmi2GetString", kReadable);
    check_arrays(nvr, vr, value);
    if (nvr > 0) throw ModelError("no String variable has value reference " + std::to_string(vr[0]));
    return fmi2OK;
  });
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
  return guarded(c, "fmi2SetReal", [&](Instance& inst) {
    require_phase(inst, "fmi2SetReal", kWritable);
    check_arrays(nvr, vr, value);
    for (size_t k = 0; k < nvr; ++k) {
      std::size_t i = 0;
      const Variable& v = real_var(inst, vr[k], i);
      inst.prepare_write(v, i);
      inst.model->set_float(v, i, value[k]);
    }
    inst.after_write();
    return fmi2OK;
  });
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
  return guarded(c, "fmi2SetInteger", [&](Instance& inst) {
    require_phase(inst, "fmi2SetInteger", kWritable);
    check_arrays(nvr, vr, value);
    for (size_t k = 0; k < nvr; ++k) {
      std::size_t i = 0;
      const Variable& v = int_var(inst, vr[k], i);
      inst.prepare_write(v, i);
      if (v.type == VarType::UInt64) {
        if (value[k] < 0) throw ModelError(v.name + ": must be >= 0, got " + std::to_string(value[k]));
        inst.model->set_uint(v, i, static_cast<std::uint64_t>(value[k]));
      } else {
        inst.model->set_int(v, i, value[k]);
      }
    }
    inst.after_write();
    return fmi2OK;
  });
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
  return guarded(c, "fmi2SetBoolean", [&](Instance& inst) {
    require_phase(inst, "fmi2SetBoolean", kWritable);
    check_arrays(nvr, vr, value);
    if (nvr > 0) throw ModelError("no Boolean variable has value reference " + std::to_string(vr[0]));
    return fmi2OK;
  });
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
  return guarded(c, "fmi2SetString", [&](Instance& inst) {
    require_phase(inst, "fmi2SetString", kWritable);
    check_arrays(nvr, vr, value);
    if (nvr > 0) throw ModelError("no String variable has value reference " + std::to_string(vr[0]));
    return fmi2OK;
  });
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* FMUstate) {
  return guarded(c, "fmi2GetFMUstate", [&](Instance& inst) {
    require_phase(inst, "fmi2GetFMUstate", kStateAccess);
    if (!FMUstate) throw ModelError("null FMUstate pointer");
    std::string bytes = inst.save_state();
    if (*FMUstate) {
      as_state(*FMUstate)->bytes = std::move(bytes);  // reuse the importer's state
    } else {
      auto* b = new StateBlob();
      b->bytes = std::move(bytes);
      *FMUstate = b;
    }
    return fmi2OK;
  });
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
  return guarded(c, "fmi2SetFMUstate", [&](Instance& inst) {
    require_phase(inst, "fmi2SetFMUstate", {Phase::Instantiated, Phase::InitializationMode, Phase::StepComplete,
                                            Phase::Terminated, Phase::Error});
    inst.load_state(as_state(FMUstate)->bytes);
    return fmi2OK;
  });
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* FMUstate) {
  return guarded(c, "fmi2FreeFMUstate", [&](Instance&) {
    if (!FMUstate) throw ModelError("null FMUstate pointer");
    if (!*FMUstate) return fmi2OK;
    StateBlob* b = as_state(*FMUstate);
    b->magic = 0;
    delete b;
    *FMUstate = nullptr;
    return fmi2OK;
  });
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t* size) {
  return guarded(c, "fmi2SerializedFMUstateSize", [&](Instance&) {
    if (!size) throw ModelError("null size pointer");
    *size = as_state(FMUstate)->bytes.size();
    return fmi2OK;
  });
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
  return guarded(c, "fmi2SerializeFMUstate", [&](Instance&) {
    const StateBlob* b = as_state(FMUstate);
    if (!serializedState) throw ModelError("null buffer");
    if (size < b->bytes.size())
      throw ModelError("buffer of " + std::to_string(size) + " bytes is too small (need " +
                       std::to_string(b->bytes.size()) + ")");
    std::memcpy(serializedState, b->bytes.data(), b->bytes.size());
    return fmi2OK;
  });
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate* FMUstate) {
  return guarded(c, "fmi2DeSerializeFMUstate", [&](Instance& inst) {
    if (!FMUstate || (size > 0 && !serializedState)) throw ModelError("null pointer");
    std::string bytes(serializedState, serializedState + size);
    inst.check_state(bytes);
    if (*FMUstate) {
      as_state(*FMUstate)->bytes = std::move(bytes);
    } else {
      auto* b = new StateBlob();
      b->bytes = std::move(bytes);
      *FMUstate = b;
    }
    return fmi2OK;
  });
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
  (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown, (void)dvUnknown;
  return guarded(c, "fmi2GetDirectionalDerivative", [&](Instance&) -> fmi2Status {
    throw ModelError("not provided (providesDirectionalDerivative=false)");
  });
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
  (void)vr, (void)nvr, (void)order, (void)value;
  return guarded(c, "fmi2SetRealInputDerivatives", [&](Instance&) -> fmi2Status {
    throw ModelError("not supported (canInterpolateInputs=false)");
  });
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
  (void)vr, (void)nvr, (void)order, (void)value;
  return guarded(c, "fmi2GetRealOutputDerivatives", [&](Instance&) -> fmi2Status {
    throw ModelError("not supported (maxOutputDerivativeOrder=0)");
  });
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
  (void)noSetFMUStatePriorToCurrentPoint;
  return guarded(c, "fmi2DoStep", [&](Instance& inst) {
    require_phase(inst, "fmi2DoStep", {Phase::StepComplete});
    const long m = inst.substeps(currentCommunicationPoint, communicationStepSize);
    inst.model->step(m);
    return fmi2OK;
  });
}

fmi2Status fmi2CancelStep(fmi2Component c) {
  return guarded(c, "fmi2CancelStep", [&](Instance&) -> fmi2Status {
    throw ModelError("no step in progress (fmi2DoStep never returns fmi2Pending)");
  });
}

// Status queries: fmi2Discard where the information does not exist (FMI 2.0, 4.2.3).
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status* value) {
  (void)s;
  (void)value;
  Fmi2Instance* inst = as_instance(c);
  if (!inst) return fmi2Error;
  inst->log(LogLevel::Warning, "logStatusWarning", "fmi2GetStatus: no status (fmi2DoStep never returns fmi2Pending)");
  return fmi2Discard;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real* value) {
  Fmi2Instance* inst = as_instance(c);
  if (!inst) return fmi2Error;
  if (s != fmi2LastSuccessfulTime || !value || !inst->model->built()) {
    inst->log(LogLevel::Warning, "logStatusWarning", "fmi2GetRealStatus: only fmi2LastSuccessfulTime after initialisation");
    return fmi2Discard;
  }
  *value = inst->time();
  return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer* value) {
  (void)s;
  (void)value;
  Fmi2Instance* inst = as_instance(c);
  if (!inst) return fmi2Error;
  inst->log(LogLevel::Warning, "logStatusWarning", "fmi2GetIntegerStatus: no integer status");
  return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean* value) {
  Fmi2Instance* inst = as_instance(c);
  if (!inst) return fmi2Error;
  if (s != fmi2Terminated || !value) {
    inst->log(LogLevel::Warning, "logStatusWarning", "fmi2GetBooleanStatus: only fmi2Terminated");
    return fmi2Discard;
  }
  *value = fmi2False;  // the FMU never asks to end the simulation
  return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String* value) {
  (void)s;
  (void)value;
  Fmi2Instance* inst = as_instance(c);
  if (!inst) return fmi2Error;
  inst->log(LogLevel::Warning, "logStatusWarning", "fmi2GetStringStatus: no pending status");
  return fmi2Discard;
}

}  // extern "C"

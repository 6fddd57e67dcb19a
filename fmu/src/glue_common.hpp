// The part of the FMI glue that FMI 2 and FMI 3 share: an instance (name, GUID, phase,
// the model adapter), the lookup from value references to variables, the check that a
// communication step is a whole number of internal steps, and the FMU-state byte format.
// No fmi2*/fmi3* type appears here; fmi2_glue.cpp and fmi3_glue.cpp wrap it.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <unordered_map>
#include <utility>

#include "model.hpp"

namespace snnctrl::fmu {

// The FMI state machine's states this FMU can be in (it never returns pending or
// discards a step, so stepInProgress, stepFailed and stepCanceled do not occur).
enum class Phase : char { Instantiated = 0, InitializationMode = 1, StepComplete = 2, Terminated = 3, Error = 4 };
const char* phase_name(Phase p);

enum class LogLevel { Debug, Warning, Error };

struct Instance {
  static constexpr std::uint64_t kMagic = 0x736e6e6374726c31ULL;  // "snnctrl1"
  std::uint64_t magic = kMagic;
  std::string name, guid;
  Resources resources;
  std::unique_ptr<Model> model;
  Phase phase = Phase::Instantiated;
  double start_time = 0;
  bool debug_logging = false;
  std::set<std::string> debug_categories;  // enabled categories (debug messages only)
  // Set by the glue; called with the level, the category and the finished message.
  std::function<void(LogLevel, const char*, const std::string&)> sink;

  // FMI 2 view: every vector element is its own scalar (vr + i); matrices are hidden.
  std::unordered_map<unsigned, std::pair<const Variable*, std::size_t>> scalars;
  // FMI 3 view: one array variable per reference.
  std::unordered_map<unsigned, const Variable*> arrays;
  void index_variables();

  // Outputs and calculated parameters read in initialisation mode are computed from
  // the parameters set so far (the model is built on demand).
  void prepare_read(const Variable& v);
  // Parameters until the end of initialisation, inputs also between steps; throws
  // ModelError otherwise.
  void prepare_write(const Variable& v, std::size_t i) const;
  // A write before the end of initialisation invalidates a model built on demand.
  void after_write();

  double time() const { return start_time + static_cast<double>(model->step_index()) * model->dt(); }
  // Number of internal steps in a communication step from t of length h; throws
  // ModelError unless t is the FMU's time and h a positive multiple of dt.
  long substeps(double t, double h) const;

  void log(LogLevel level, const char* category, const std::string& message) const;
  void debug(const std::string& message) const;
  // Logs `what` as an error of `function` and moves to the Error phase.
  void fail(const char* function, const std::string& what);

  // FMU state: magic, format, GUID, phase, start time, the model's bytes.
  std::string save_state() const;
  void load_state(const std::string& bytes);
  // Checks the header only (for deserialisation); throws ModelError.
  void check_state(const std::string& bytes) const;
};

// Thrown for calls the state machine does not allow.
void require_phase(const Instance& inst, const char* function, std::initializer_list<Phase> allowed);

// Serialised FMU state as handed to the importer (fmi2FMUstate / fmi3FMUState).
struct StateBlob {
  static constexpr std::uint64_t kMagic = 0x736e6e7374617465ULL;  // "snnstate"
  std::uint64_t magic = kMagic;
  std::string bytes;
};

}  // namespace snnctrl::fmu

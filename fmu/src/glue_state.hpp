// FMU states, FMI-neutral: the bytes of an instance (magic, format, GUID, phase, start
// time, the model's bytes) and the StateBlob the importer holds them in behind its
// opaque fmi2FMUstate / fmi3FMUState pointer. The functions are the bodies of the
// get/set/free/serialise/deserialise calls of both FMI versions; they throw ModelError.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

#include "glue_common.hpp"

namespace snnctrl::fmu {

struct StateBlob {
  static constexpr std::uint64_t kMagic = 0x736e6e7374617465ULL;  // "snnstate"
  std::uint64_t magic = kMagic;
  std::string bytes;
};

std::string save_state(const Instance& inst);
void load_state(Instance& inst, const std::string& bytes);
// Checks the header only (for deserialisation).
void check_state(const Instance& inst, const std::string& bytes);

// `pointer_name` is the FMI version's spelling of the state type in messages
// ("FMUstate", "FMUState"). A non-null *state is the importer's state, reused.
void get_fmu_state(const Instance& inst, void** state, const char* pointer_name);
void set_fmu_state(Instance& inst, void* state);
void free_fmu_state(void** state, const char* pointer_name);
void serialized_state_size(void* state, std::size_t* size);
void serialize_state(void* state, void* buffer, std::size_t size);
void deserialize_state(const Instance& inst, const void* buffer, std::size_t size, void** state);

}  // namespace snnctrl::fmu

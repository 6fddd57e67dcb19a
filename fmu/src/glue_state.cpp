#include "glue_state.hpp"

#include <cmath>
#include <cstring>
#include <utility>

namespace snnctrl::fmu {

namespace {

constexpr char kStateMagic[8] = {'S', 'N', 'N', 'F', 'M', 'U', 'S', '1'};
// Format 2: format 1 with a checksum of every byte before it at the end, so that any
// corruption is refused before a field is read; the fields are then validated one by
// one against the instance (sizes, ranges, finiteness) for a crafted state.
// Format 3: format 2 with the network's four-lane noise generator (20 words, not 4).
// Format 4: format 3 with the plant's latest measurement z after the plant's state (the
// stepping plant's bytes, stepping.hpp).
constexpr std::int32_t kStateFormat = 4;

// FNV-1a, 64 bits: any single changed byte changes it (each step is a bijection).
std::uint64_t checksum(const char* p, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= 0x100000001b3ULL;
  }
  return h;
}

// The bytes before the checksum, once the checksum matches.
std::string verified_body(const std::string& bytes) {
  std::uint64_t stored = 0;
  if (bytes.size() < sizeof stored) throw ModelError("not an snnctrl FMU state (too short)");
  const std::size_t n = bytes.size() - sizeof stored;
  std::memcpy(&stored, bytes.data() + n, sizeof stored);
  if (bytes.compare(0, sizeof kStateMagic, kStateMagic, sizeof kStateMagic) != 0)
    throw ModelError("not an snnctrl FMU state");
  if (checksum(bytes.data(), n) != stored) throw ModelError("FMU state: checksum mismatch (corrupted state)");
  return bytes.substr(0, n);
}

// Reads and checks magic, format and GUID; returns the phase.
Phase read_header(const Instance& inst, ByteReader& r) {
  for (char c : kStateMagic) {
    char got = 0;
    r.raw(got);
    if (got != c) throw ModelError("not an snnctrl FMU state");
  }
  std::int32_t format = 0;
  r.raw(format);
  if (format != kStateFormat)
    throw ModelError("unsupported FMU state format " + std::to_string(format) + " (this FMU reads format " +
                     std::to_string(kStateFormat) + ")");
  const std::string g = get_blob(r);
  if (g != inst.guid)
    throw ModelError("the FMU state belongs to another FMU (GUID " + (g.size() > 64 ? g.substr(0, 64) + "..." : g) + ")");
  char p = 0;
  r.raw(p);
  if (p < static_cast<char>(Phase::Instantiated) || p > static_cast<char>(Phase::Terminated))
    throw ModelError("FMU state: invalid phase");
  return static_cast<Phase>(p);
}

StateBlob* as_state(void* s) {
  auto* b = static_cast<StateBlob*>(s);
  if (!b || b->magic != StateBlob::kMagic) throw ModelError("invalid FMU state pointer");
  return b;
}

void store(void** state, std::string bytes) {
  if (*state) {
    as_state(*state)->bytes = std::move(bytes);
  } else {
    auto* b = new StateBlob();
    b->bytes = std::move(bytes);
    *state = b;
  }
}

}  // namespace

std::string save_state(const Instance& inst) {
  ByteWriter w;
  for (char c : kStateMagic) w.raw(c);
  w.raw(kStateFormat);
  put_blob(w, inst.guid);
  w.raw(static_cast<char>(inst.phase));
  w.put(inst.start_time);
  ByteWriter mw;
  inst.model->save(mw);
  put_blob(w, mw.bytes());
  w.raw(checksum(w.bytes().data(), w.bytes().size()));
  return w.bytes();
}

void check_state(const Instance& inst, const std::string& bytes) {
  const std::string body = verified_body(bytes);
  ByteReader r(body.data(), body.size());
  read_header(inst, r);
}

namespace {

void load_verified(Instance& inst, const std::string& body) {
  ByteReader r(body.data(), body.size());
  const Phase restored = read_header(inst, r);
  double t0 = 0;
  r.get(t0);
  if (!std::isfinite(t0)) throw ModelError("FMU state: start time is not finite");
  const std::string mbytes = get_blob(r);
  if (!r.done()) throw ModelError("FMU state: trailing bytes");
  ByteReader mr(mbytes.data(), mbytes.size());
  inst.model->load(mr);
  if (!mr.done()) throw ModelError("FMU state: trailing model bytes");
  if ((restored == Phase::StepComplete || restored == Phase::Terminated) && !inst.model->built())
    throw ModelError("FMU state: initialised state without the model");
  inst.start_time = t0;
  inst.phase = restored;
}

}  // namespace

void load_state(Instance& inst, const std::string& bytes) {
  const std::string body = verified_body(bytes);
  // All or nothing: a state refused halfway leaves the model as it was.
  ByteWriter before;
  inst.model->save(before);
  try {
    load_verified(inst, body);
  } catch (...) {
    try {
      ByteReader br(before.bytes().data(), before.bytes().size());
      inst.model->load(br);
    } catch (...) {
      inst.model->reset();  // not expected for the model's own bytes; never keep a half state
    }
    throw;
  }
}

void get_fmu_state(const Instance& inst, void** state, const char* pointer_name) {
  inst.require(kStateAccess);
  if (!state) throw ModelError(std::string("null ") + pointer_name + " pointer");
  store(state, save_state(inst));
}

void set_fmu_state(Instance& inst, void* state) {
  inst.require(kAnyPhase);
  load_state(inst, as_state(state)->bytes);
}

void free_fmu_state(void** state, const char* pointer_name) {
  if (!state) throw ModelError(std::string("null ") + pointer_name + " pointer");
  if (!*state) return;
  StateBlob* b = as_state(*state);
  b->magic = 0;
  delete b;
  *state = nullptr;
}

void serialized_state_size(void* state, std::size_t* size) {
  if (!size) throw ModelError("null size pointer");
  *size = as_state(state)->bytes.size();
}

void serialize_state(void* state, void* buffer, std::size_t size) {
  const StateBlob* b = as_state(state);
  if (!buffer) throw ModelError("null buffer");
  if (size < b->bytes.size())
    throw ModelError("buffer of " + std::to_string(size) + " bytes is too small (need " +
                     std::to_string(b->bytes.size()) + ")");
  std::memcpy(buffer, b->bytes.data(), b->bytes.size());
}

void deserialize_state(const Instance& inst, const void* buffer, std::size_t size, void** state) {
  if (!state || (size > 0 && !buffer)) throw ModelError("null pointer");
  const char* p = static_cast<const char*>(buffer);
  std::string bytes(p, p + size);
  check_state(inst, bytes);
  store(state, std::move(bytes));
}

}  // namespace snnctrl::fmu

// Deterministic random streams. One scenario seed, one generator per purpose, so that
// the numbers a part of the loop draws never depend on which other parts exist.
#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "snnctrl/types.hpp"

namespace snnctrl {

struct ZigguratTables;

enum class Stream : std::uint64_t {
  PlantNoise = 1,
  SensorNoise = 2,
  NetworkNoise = 3,
  DecoderD = 4,
  DecoderDbar = 5,
  Silencing = 6,
  PredictionNoise = 7,
};

// xoshiro256** seeded through SplitMix64 from (seed, stream). normal() is Box-Muller
// (one normal per two uniforms, no cached state, so the state is just four words);
// vectors are filled by the ziggurat method (Marsaglia and Tsang 2000, 128 layers
// with Doornik's constants): one 64-bit draw per normal in ~99 % of cases, the hot
// path of the network's voltage noise.
class Rng {
 public:
  Rng(std::uint64_t seed, Stream stream);
  std::uint64_t next_u64();
  double uniform();   // in (0, 1)
  double normal();
  double normal_ziggurat();
  Vec normal_vector(long n);
  void fill_normal(double* out, long n);
  Mat normal_matrix(long rows, long cols);
  std::array<std::uint64_t, 4> state() const { return s_; }
  void set_state(const std::array<std::uint64_t, 4>& s) { s_ = s; }

 private:
  double normal_ziggurat_with(const ZigguratTables& z);
  std::array<std::uint64_t, 4> s_;
};

}  // namespace snnctrl

// Deterministic random streams. One scenario seed, one generator per purpose, so that
// the numbers a part of the loop draws never depend on which other parts exist.
#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "snnctrl/types.hpp"

namespace snnctrl {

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
// path of the network's voltage noise. fill_normal draws a block of 64-bit words, turns
// them into candidates at once (SIMD where the CPU has it) and walks them in order,
// taking the rare slow-path draws from the same block: the same numbers, and the same
// generator state afterwards, as one normal_ziggurat() after the other.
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
  // Moves the state 2^128 steps ahead (Blackman and Vigna's jump polynomial): states a
  // jump apart start non-overlapping stretches of the sequence.
  void jump();
  std::array<std::uint64_t, 4> state() const { return s_; }
  void set_state(const std::array<std::uint64_t, 4>& s) { s_ = s; }

 private:
  std::array<std::uint64_t, 4> s_;
};

// Instruction-set level of fill_normal's block kernel. Every level gives the same
// numbers bit for bit (docs/notes/performance-rng-sweep.md); the best the CPU has is used
// unless the environment variable SNNCTRL_ISA=sse2 asks for the portable one (set_isa_level sets both).
enum class SimdLevel { Scalar = 0, Avx2 = 1 };
SimdLevel normal_kernel_level();
// Forces a level (tests, benchmarks); false, and nothing changed, if the CPU or the
// build lacks it.
bool set_normal_kernel_level(SimdLevel level);

}  // namespace snnctrl

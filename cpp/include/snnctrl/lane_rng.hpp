// The network's voltage-noise generator: four xoshiro256** lanes stepped side by side
// (SIMD where the CPU has it), each word turned into a ziggurat normal in the same pass.
#pragma once
#include <array>
#include <cstdint>

#include "snnctrl/rng.hpp"

namespace snnctrl {

// Stream: normal j of a fill_normal call comes from word j / 4 of lane j % 4 (the words
// of a call's last group past n are dropped, so a call of n takes ceil(n / 4) steps of
// every lane). A word inside its ziggurat layer's box is the normal; a word outside it
// (about 1.2 %) takes the wedge or tail test with extra uniforms from a fifth generator,
// the tail generator, and, if rejected, the tail generator's next ziggurat normal.
// Lanes 0..3 are the (seed, stream) state jumped 1..4 times by 2^128 steps and the tail
// generator is that state itself: five non-overlapping stretches of one sequence.
// Every instruction-set level gives the same numbers bit for bit (docs/notes/performance-noise-stream.md).
class LaneRng {
 public:
  // Lane l's four words at [4 l, 4 l + 4), then the tail generator's at [16, 20).
  using State = std::array<std::uint64_t, 20>;
  LaneRng(std::uint64_t seed, Stream stream);
  void fill_normal(double* out, long n);
  State state() const;
  void set_state(const State& s);

 private:
  double slow_path(std::uint64_t word);
  alignas(32) std::array<std::uint64_t, 16> lanes_;  // word k of lane l at [4 k + l]: one vector per k
  Rng tail_;
};

}  // namespace snnctrl

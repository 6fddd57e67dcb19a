// Internal to rng.cpp: the data-parallel half of the ziggurat. A draw's fast-path value
// and its accept flag are pure functions of its 64 bits, so they can be computed for a
// block of draws at once (with SIMD where the CPU has it) and the sequential walk only
// has to handle the ~1.2 % of draws that take the slow path. Every kernel does the same
// IEEE operations in the same order (no FMA), so all give bit-identical results.
#pragma once
#include <cstdint>

#include "snnctrl/rng.hpp"

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#define SNNCTRL_HAVE_AVX2_KERNEL 1  // compiled with a target attribute, used if the CPU has AVX2
#else
#define SNNCTRL_HAVE_AVX2_KERNEL 0
#endif

namespace snnctrl::detail {

// 128-layer ziggurat tables for the half normal exp(-x^2/2) (Marsaglia and Tsang 2000,
// Doornik's constants): x_1 = R, each layer has area V, x_0 = V / f(R) is the base
// layer's virtual width.
struct ZigguratTables {
  static constexpr int kLayers = 128;
  static constexpr double kR = 3.442619855899;
  static constexpr double kV = 9.91256303526217e-3;
  alignas(64) double x[kLayers + 1];
  alignas(64) double ratio[kLayers];  // x_{i+1} / x_i: below it a point is inside the next layer's box
  alignas(64) double x_ratio[kLayers][2];  // (x_i, ratio_i) side by side: one 16-byte load per draw
  ZigguratTables();
};
const ZigguratTables& ziggurat();

// For each of the n draws: cand[j] = u x_layer and bit j of accept[j / 64] set when
// |u| < ratio_layer (the draw's normal is cand[j]); layer = low 7 bits, u in (-1, 1)
// from the top 53 bits. accept must have room for ceil(n / 64) words.
using CandidateKernel = void (*)(const std::uint64_t* bits, long n, double* cand, std::uint64_t* accept);
void candidates_scalar(const std::uint64_t* bits, long n, double* cand, std::uint64_t* accept);
#if SNNCTRL_HAVE_AVX2_KERNEL
void candidates_avx2(const std::uint64_t* bits, long n, double* cand, std::uint64_t* accept);
#endif

// The kernel in use (chosen once from the CPU and SNNCTRL_ISA, or by set_normal_kernel_level / set_isa_level).
CandidateKernel candidate_kernel();

}  // namespace snnctrl::detail

// Internal to rng.cpp: the data-parallel half of the ziggurat. A draw's fast-path value
// and its accept flag are pure functions of its 64 bits, so they can be computed for a
// block of draws at once (with SIMD where the CPU has it) and the sequential walk only
// has to handle the ~1.2 % of draws that take the slow path. Every kernel does the same
// IEEE operations in the same order (no FMA), so all give bit-identical results.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>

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

inline int trailing_zeros(std::uint64_t w) {  // w != 0
#if defined(__GNUC__) || defined(__clang__)
  return __builtin_ctzll(w);
#else
  int k = 0;
  while (!(w & 1)) w >>= 1, ++k;
  return k;
#endif
}

// A uniform in (0, 1) from the top 53 bits.
inline double unit_open(std::uint64_t bits) { return (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53; }

// The wedge test accepts when F = f_next + w (f_here - f_next) < 1, f_here = e^a <= 1 and
// f_next = e^b >= 1 (computed with exp). Most draws are far from F = 1, and there the
// bounds 1 + t <= e^t <= 1 + t + t^2 / (2 (1 - max(t, 0))) (|t| < 1/2; Taylor with
// Lagrange remainder, e^xi <= 1 / (1 - xi)) settle it without the two exp calls:
// F - 1 lies in [lo, hi] with lo = (1 - w) b + w a. The slack, far above the few ulps by
// which the computed F and lo can miss the exact values, makes the decision the one the
// exp-based test takes, so the stream of normals is the same bits.
enum class WedgeBound { Accept, Reject, Undecided };
inline WedgeBound wedge_bound_decides(double a, double b, double w) {
  constexpr double kSlack = 1e-12;
  if (!(std::fabs(a) < 0.5 && std::fabs(b) < 0.5)) return WedgeBound::Undecided;
  const double lo = (1.0 - w) * b + w * a;
  if (lo > kSlack) return WedgeBound::Reject;
  const double ra = a * a / (1.0 - (a > 0 ? a : 0.0)), rb = b * b / (1.0 - (b > 0 ? b : 0.0));
  const double hi = lo + 0.5 * ((1.0 - w) * rb + w * ra);
  if (hi < -kSlack) return WedgeBound::Accept;
  return WedgeBound::Undecided;
}

// The draw (layer, u) that missed its layer's box: the tail beyond R (Marsaglia's
// exponential rejection) or the wedge test. Further uniforms come from `draws`; false
// means rejected (a new attempt follows).
template <class Draws>
bool ziggurat_slow_path(int layer, double u, const ZigguratTables& z, Draws& draws, double& out) {
  if (layer == 0) {
    double a, b;
    do {
      a = std::log(unit_open(draws())) / ZigguratTables::kR;
      b = std::log(unit_open(draws()));
    } while (-2.0 * b < a * a);
    out = u < 0 ? a - ZigguratTables::kR : ZigguratTables::kR - a;
    return true;
  }
  const double x = u * z.x[layer];
  const double a = -0.5 * (z.x[layer] * z.x[layer] - x * x);          // log f_here
  const double b = -0.5 * (z.x[layer + 1] * z.x[layer + 1] - x * x);  // log f_next
  const double w = unit_open(draws());
  switch (wedge_bound_decides(a, b, w)) {
    case WedgeBound::Accept:
      out = x;
      return true;
    case WedgeBound::Reject:
      return false;
    case WedgeBound::Undecided:
      break;
  }
  const double f_here = std::exp(a), f_next = std::exp(b);
  if (f_next + w * (f_here - f_next) < 1.0) {
    out = x;
    return true;
  }
  return false;
}

// The lane generator's u in (-1, 1): the word's top 52 bits as the mantissa of a double
// d in [1, 2), then 2 (d - 3/2) + 2^-52, every step exact (so FMA contraction cannot
// change it). Its layer is the word's low 7 bits.
inline double lane_u(std::uint64_t word) {
  const std::uint64_t b = (word >> 12) | 0x3FF0000000000000ULL;
  double d;
  std::memcpy(&d, &b, sizeof d);
  return (d - 1.5) * 2.0 + 0x1.0p-52;
}

// Steps the four lanes of `lanes` (word k of lane l at [4 k + l]) ceil(n / 4) times and
// for each normal j < n (at most 256) writes the fast-path value u x_layer to out[j],
// the word to words[j] and bit j of accept[j / 64] when |u| < ratio_layer.
using LaneKernel = void (*)(std::uint64_t* lanes, long n, double* out, std::uint64_t* words, std::uint64_t* accept);
void lane_normals_scalar(std::uint64_t* lanes, long n, double* out, std::uint64_t* words, std::uint64_t* accept);
#if SNNCTRL_HAVE_AVX2_KERNEL
void lane_normals_avx2(std::uint64_t* lanes, long n, double* out, std::uint64_t* words, std::uint64_t* accept);
#endif
LaneKernel lane_kernel();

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

#include "normal_kernels.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>

#if SNNCTRL_HAVE_AVX2_KERNEL
#include <immintrin.h>
#endif

namespace snnctrl::detail {

ZigguratTables::ZigguratTables() {
  double f = std::exp(-0.5 * kR * kR);
  x[0] = kV / f;
  x[1] = kR;
  x[kLayers] = 0.0;
  for (int i = 2; i < kLayers; ++i) {
    x[i] = std::sqrt(-2.0 * std::log(kV / x[i - 1] + f));
    f = std::exp(-0.5 * x[i] * x[i]);
  }
  for (int i = 0; i < kLayers; ++i) {
    ratio[i] = x[i + 1] / x[i];
    x_ratio[i][0] = x[i];
    x_ratio[i][1] = ratio[i];
  }
}

const ZigguratTables& ziggurat() {
  static const ZigguratTables t;
  return t;
}

void candidates_scalar(const std::uint64_t* bits, long n, double* cand, std::uint64_t* accept) {
  const ZigguratTables& z = ziggurat();
  std::memset(accept, 0, sizeof(std::uint64_t) * ((n + 63) / 64));
  for (long j = 0; j < n; ++j) {
    const std::uint64_t b = bits[j];
    const int layer = static_cast<int>(b & 0x7F);
    // 2 ((v + 1/2) 2^-53) - 1 with the two exact power-of-two scalings merged; v < 2^53
    // converts exactly as a signed integer.
    const double u = (static_cast<double>(static_cast<std::int64_t>(b >> 11)) + 0.5) * 0x1.0p-52 - 1.0;
    cand[j] = u * z.x[layer];
    accept[j >> 6] |= static_cast<std::uint64_t>(std::abs(u) < z.ratio[layer]) << (j & 63);
  }
}

#if SNNCTRL_HAVE_AVX2_KERNEL
// AVX2 without FMA on purpose: the same roundings as the scalar kernel. The layer's
// (x, ratio) pairs are read with 16-byte loads, not gathers (slow on many CPUs).
__attribute__((target("avx2"))) void candidates_avx2(const std::uint64_t* bits, long n, double* cand,
                                                      std::uint64_t* accept) {
  const ZigguratTables& z = ziggurat();
  std::memset(accept, 0, sizeof(std::uint64_t) * ((n + 63) / 64));
  // b >> 11 < 2^53 converted exactly: hi = top 27 bits, lo = low 26 bits, each made a
  // double by the 2^52 exponent trick, then hi 2^26 + lo (exact: the sum has 53 bits).
  const __m256i magic = _mm256_set1_epi64x(0x4330000000000000LL);
  const __m256d two52 = _mm256_set1_pd(0x1.0p52), two26 = _mm256_set1_pd(0x1.0p26);
  const __m256i low26 = _mm256_set1_epi64x((1LL << 26) - 1);
  const __m256d half = _mm256_set1_pd(0.5), scale = _mm256_set1_pd(0x1.0p-52), one = _mm256_set1_pd(1.0),
                abs_mask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7FFFFFFFFFFFFFFFLL));
  long j = 0;
  for (; j + 4 <= n; j += 4) {
    const __m256i v = _mm256_srli_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(bits + j)), 11);
    const __m256d hi = _mm256_sub_pd(_mm256_castsi256_pd(_mm256_or_si256(_mm256_srli_epi64(v, 26), magic)), two52);
    const __m256d lo = _mm256_sub_pd(_mm256_castsi256_pd(_mm256_or_si256(_mm256_and_si256(v, low26), magic)), two52);
    const __m256d vd = _mm256_add_pd(_mm256_mul_pd(hi, two26), lo);
    const __m256d u = _mm256_sub_pd(_mm256_mul_pd(_mm256_add_pd(vd, half), scale), one);
    const __m128d p0 = _mm_load_pd(z.x_ratio[bits[j] & 0x7F]), p1 = _mm_load_pd(z.x_ratio[bits[j + 1] & 0x7F]);
    const __m128d p2 = _mm_load_pd(z.x_ratio[bits[j + 2] & 0x7F]), p3 = _mm_load_pd(z.x_ratio[bits[j + 3] & 0x7F]);
    const __m256d a = _mm256_insertf128_pd(_mm256_castpd128_pd256(p0), p2, 1);  // x0 r0 | x2 r2
    const __m256d b = _mm256_insertf128_pd(_mm256_castpd128_pd256(p1), p3, 1);  // x1 r1 | x3 r3
    const __m256d xl = _mm256_unpacklo_pd(a, b), rl = _mm256_unpackhi_pd(a, b);
    _mm256_storeu_pd(cand + j, _mm256_mul_pd(u, xl));
    const int m = _mm256_movemask_pd(_mm256_cmp_pd(_mm256_and_pd(u, abs_mask), rl, _CMP_LT_OQ));
    accept[j >> 6] |= static_cast<std::uint64_t>(m) << (j & 63);
  }
  if (j < n) {
    std::uint64_t tail[1];
    candidates_scalar(bits + j, n - j, cand + j, tail);
    accept[j >> 6] |= tail[0] << (j & 63);  // j is a multiple of 4, the tail has < 4 draws
  }
}
#endif

namespace {

bool cpu_has(SimdLevel level) {
#if SNNCTRL_HAVE_AVX2_KERNEL
  if (level == SimdLevel::Avx2) {
    __builtin_cpu_init();  // needed if the first use runs before main (a static initialiser)
    return __builtin_cpu_supports("avx2");
  }
#endif
  return level == SimdLevel::Scalar;
}

CandidateKernel kernel_of(SimdLevel level) {
#if SNNCTRL_HAVE_AVX2_KERNEL
  if (level == SimdLevel::Avx2) return candidates_avx2;
#endif
  return candidates_scalar;
}

// Best level of this CPU, or the one SNNCTRL_ISA names: the switch the network kernels read
// too (network_kernels.cpp), so one variable forces a level everywhere; "sse2" is the
// portable scalar kernel here. A value the CPU cannot run is refused there, by name.
SimdLevel initial_level() {
  const char* env = std::getenv("SNNCTRL_ISA");
  if (env && std::strcmp(env, "sse2") == 0) return SimdLevel::Scalar;
  return cpu_has(SimdLevel::Avx2) ? SimdLevel::Avx2 : SimdLevel::Scalar;
}

std::atomic<SimdLevel>& level_in_use() {
  static std::atomic<SimdLevel> level{initial_level()};
  return level;
}

}  // namespace

CandidateKernel candidate_kernel() { return kernel_of(level_in_use().load(std::memory_order_relaxed)); }

}  // namespace snnctrl::detail

namespace snnctrl {

SimdLevel normal_kernel_level() { return detail::level_in_use().load(); }

bool set_normal_kernel_level(SimdLevel level) {
  if (!detail::cpu_has(level)) return false;
  detail::level_in_use().store(level);
  return true;
}

}  // namespace snnctrl

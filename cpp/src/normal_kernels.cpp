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

namespace {
std::uint64_t rotl64(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

void lane_normals_scalar(std::uint64_t* lanes, long n, double* out, std::uint64_t* words, std::uint64_t* accept) {
  const ZigguratTables& z = ziggurat();
  std::uint64_t* s0 = lanes;
  std::uint64_t* s1 = lanes + 4;
  std::uint64_t* s2 = lanes + 8;
  std::uint64_t* s3 = lanes + 12;
  std::memset(accept, 0, sizeof(std::uint64_t) * ((n + 63) / 64));
  for (long j = 0; j < n; j += 4)
    for (int l = 0; l < 4; ++l) {  // one xoshiro256** step of lane l
      const std::uint64_t w = rotl64(s1[l] * 5, 7) * 9;
      const std::uint64_t t = s1[l] << 17;
      s2[l] ^= s0[l];
      s3[l] ^= s1[l];
      s1[l] ^= s2[l];
      s0[l] ^= s3[l];
      s2[l] ^= t;
      s3[l] = rotl64(s3[l], 45);
      if (j + l >= n) continue;  // the call's last group: the word is dropped
      const int layer = static_cast<int>(w & 0x7F);
      const double u = lane_u(w);
      words[j + l] = w;
      out[j + l] = u * z.x[layer];
      accept[(j + l) >> 6] |= static_cast<std::uint64_t>(std::abs(u) < z.ratio[layer]) << ((j + l) & 63);
    }
}

#if SNNCTRL_HAVE_AVX2_KERNEL
namespace {
// The layers' (x, ratio) pairs of the four words at w, by 16-byte loads (gathers were
// slower), as two registers: x_layer and ratio_layer of each word, in word order.
__attribute__((target("avx2"))) inline void layer_pairs(const ZigguratTables& z, const std::uint64_t* w, __m256d& x,
                                                        __m256d& ratio) {
  const __m128d p0 = _mm_load_pd(z.x_ratio[w[0] & 0x7F]), p1 = _mm_load_pd(z.x_ratio[w[1] & 0x7F]);
  const __m128d p2 = _mm_load_pd(z.x_ratio[w[2] & 0x7F]), p3 = _mm_load_pd(z.x_ratio[w[3] & 0x7F]);
  const __m256d a = _mm256_insertf128_pd(_mm256_castpd128_pd256(p0), p2, 1);  // x0 r0 | x2 r2
  const __m256d b = _mm256_insertf128_pd(_mm256_castpd128_pd256(p1), p3, 1);  // x1 r1 | x3 r3
  x = _mm256_unpacklo_pd(a, b);
  ratio = _mm256_unpackhi_pd(a, b);
}
}  // namespace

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
    __m256d xl, rl;
    layer_pairs(z, bits + j, xl, rl);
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

namespace {
__attribute__((target("avx2"))) inline __m256i rotl_avx2(__m256i x, int k) {
  return _mm256_or_si256(_mm256_slli_epi64(x, k), _mm256_srli_epi64(x, 64 - k));
}
}  // namespace

// The four lanes in four registers (one per state word); x 5 and x 9 as shift-and-add
// (AVX2 has no 64-bit multiply), table pairs by layer_pairs as in candidates_avx2.
__attribute__((target("avx2"))) void lane_normals_avx2(std::uint64_t* lanes, long n, double* out,
                                                        std::uint64_t* words, std::uint64_t* accept) {
  const ZigguratTables& z = ziggurat();
  std::memset(accept, 0, sizeof(std::uint64_t) * ((n + 63) / 64));
  __m256i s0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(lanes));
  __m256i s1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(lanes + 4));
  __m256i s2 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(lanes + 8));
  __m256i s3 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(lanes + 12));
  const __m256i one_exponent = _mm256_set1_epi64x(0x3FF0000000000000LL);
  const __m256d three_halves = _mm256_set1_pd(1.5), two = _mm256_set1_pd(2.0), half_ulp = _mm256_set1_pd(0x1.0p-52),
                abs_mask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7FFFFFFFFFFFFFFFLL));
  std::uint64_t bits = 0;  // accept bits of the current 64 normals
  long j = 0;
  for (; j + 4 <= n; j += 4) {
    __m256i w = _mm256_add_epi64(s1, _mm256_slli_epi64(s1, 2));
    w = rotl_avx2(w, 7);
    w = _mm256_add_epi64(w, _mm256_slli_epi64(w, 3));
    const __m256i t = _mm256_slli_epi64(s1, 17);
    s2 = _mm256_xor_si256(s2, s0);
    s3 = _mm256_xor_si256(s3, s1);
    s1 = _mm256_xor_si256(s1, s2);
    s0 = _mm256_xor_si256(s0, s3);
    s2 = _mm256_xor_si256(s2, t);
    s3 = rotl_avx2(s3, 45);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(words + j), w);
    const __m256d d = _mm256_castsi256_pd(_mm256_or_si256(_mm256_srli_epi64(w, 12), one_exponent));
    const __m256d u = _mm256_add_pd(_mm256_mul_pd(_mm256_sub_pd(d, three_halves), two), half_ulp);
    __m256d xl, rl;
    layer_pairs(z, words + j, xl, rl);
    _mm256_storeu_pd(out + j, _mm256_mul_pd(u, xl));
    const int m = _mm256_movemask_pd(_mm256_cmp_pd(_mm256_and_pd(u, abs_mask), rl, _CMP_LT_OQ));
    bits |= static_cast<std::uint64_t>(m) << (j & 63);
    if ((j & 63) == 60) {  // a full accept word: one store per 64 normals, not a read-modify-write per 4
      accept[j >> 6] = bits;
      bits = 0;
    }
  }
  if (j & 63) accept[j >> 6] = bits;
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(lanes), s0);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(lanes + 4), s1);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(lanes + 8), s2);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(lanes + 12), s3);
  if (j < n) {  // the last, partial group (j is a multiple of 4)
    std::uint64_t tail[1];
    lane_normals_scalar(lanes, n - j, out + j, words + j, tail);
    accept[j >> 6] |= tail[0] << (j & 63);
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

LaneKernel lane_kernel() {
#if SNNCTRL_HAVE_AVX2_KERNEL
  if (level_in_use().load(std::memory_order_relaxed) == SimdLevel::Avx2) return lane_normals_avx2;
#endif
  return lane_normals_scalar;
}

}  // namespace snnctrl::detail

namespace snnctrl {

SimdLevel normal_kernel_level() { return detail::level_in_use().load(); }

bool set_normal_kernel_level(SimdLevel level) {
  if (!detail::cpu_has(level)) return false;
  detail::level_in_use().store(level);
  return true;
}

}  // namespace snnctrl

#include "snnctrl/rng.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "normal_kernels.hpp"

namespace snnctrl {

namespace {
std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
// One xoshiro256** step on s.
inline std::uint64_t xoshiro_next(std::array<std::uint64_t, 4>& s) {
  const std::uint64_t result = rotl(s[1] * 5, 7) * 9;
  const std::uint64_t t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rotl(s[3], 45);
  return result;
}
double unit_open(std::uint64_t bits) { return (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53; }
}  // namespace

Rng::Rng(std::uint64_t seed, Stream stream) {
  std::uint64_t x = seed * 0xD1B54A32D192ED03ULL + static_cast<std::uint64_t>(stream) * 0x8CB92BA72F3D8DD7ULL;
  for (auto& w : s_) w = splitmix64(x);
}

std::uint64_t Rng::next_u64() { return xoshiro_next(s_); }

double Rng::uniform() { return unit_open(next_u64()); }

double Rng::normal() {
  const double u1 = uniform(), u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

namespace {

using detail::ZigguratTables;

// The draw that missed the layer's box: the tail beyond R (Marsaglia's exponential
// rejection) or the wedge test. Further draws come from `draws`; false means rejected
// (the next draw starts a new attempt).
template <class Draws>
bool ziggurat_slow_path(std::uint64_t bits, const ZigguratTables& z, Draws& draws, double& out) {
  const int layer = static_cast<int>(bits & 0x7F);
  const double u = 2.0 * unit_open(bits) - 1.0;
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
  const double f_here = std::exp(-0.5 * (z.x[layer] * z.x[layer] - x * x));
  const double f_next = std::exp(-0.5 * (z.x[layer + 1] * z.x[layer + 1] - x * x));
  if (f_next + unit_open(draws()) * (f_here - f_next) < 1.0) {
    out = x;
    return true;
  }
  return false;
}

// Draws for the slow path inside fill_normal: the block's unused words first, then the
// generator itself. `next` ends as the index after the last word taken.
struct BlockDraws {
  const std::uint64_t* bits;
  long next, end;
  Rng& rng;
  std::uint64_t operator()() { return next < end ? bits[next++] : (++next, rng.next_u64()); }
};

#if defined(__GNUC__) || defined(__clang__)
int trailing_zeros(std::uint64_t w) { return __builtin_ctzll(w); }
#else
int trailing_zeros(std::uint64_t w) {
  int k = 0;
  while (!(w & 1)) w >>= 1, ++k;
  return k;
}
#endif

}  // namespace

double Rng::normal_ziggurat() {
  const ZigguratTables& z = detail::ziggurat();
  auto draws = [this] { return next_u64(); };
  for (;;) {
    const std::uint64_t bits = next_u64();
    const int layer = static_cast<int>(bits & 0x7F);
    const double u = 2.0 * unit_open(bits) - 1.0;
    if (std::abs(u) < z.ratio[layer]) return u * z.x[layer];
    double out;
    if (ziggurat_slow_path(bits, z, draws, out)) return out;
  }
}

void Rng::fill_normal(double* out, long n) {
  constexpr long kBlock = 256;
  const ZigguratTables& z = detail::ziggurat();
  const detail::CandidateKernel kernel = detail::candidate_kernel();
  std::uint64_t bits[kBlock], accept[kBlock / 64];
  double cand[kBlock];
  long produced = 0;
  while (produced < n) {
    // Every normal takes at least one draw: a block of the normals still wanted never
    // takes a draw the one-at-a-time generator would not.
    const long want = std::min(n - produced, kBlock);
    std::array<std::uint64_t, 4> st = s_;  // a local copy stays in registers (bits[] may alias s_)
    for (long j = 0; j < want; ++j) bits[j] = xoshiro_next(st);
    s_ = st;
    kernel(bits, want, cand, accept);
    long j = 0;
    while (j < want) {
      const int shift = static_cast<int>(j & 63);
      const std::uint64_t missed = ~(accept[j >> 6] >> shift);  // bits past the word's end count as missed
      const long run = std::min<long>(missed ? trailing_zeros(missed) : 64, want - j);
      std::memcpy(out + produced, cand + j, sizeof(double) * run);
      produced += run;
      j += run;
      if (j >= want || ((accept[j >> 6] >> (j & 63)) & 1)) continue;  // block end, or only a word end
      BlockDraws draws{bits, j + 1, want, *this};
      double v;
      if (ziggurat_slow_path(bits[j], z, draws, v)) out[produced++] = v;
      j = draws.next;
    }
  }
}

Vec Rng::normal_vector(long n) {
  Vec v(n);
  fill_normal(v.data(), n);
  return v;
}

Mat Rng::normal_matrix(long rows, long cols) {
  Mat m(rows, cols);
  for (long j = 0; j < cols; ++j)
    for (long i = 0; i < rows; ++i) m(i, j) = normal();
  return m;
}

}  // namespace snnctrl

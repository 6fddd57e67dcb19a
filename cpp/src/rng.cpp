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
}  // namespace

Rng::Rng(std::uint64_t seed, Stream stream) {
  std::uint64_t x = seed * 0xD1B54A32D192ED03ULL + static_cast<std::uint64_t>(stream) * 0x8CB92BA72F3D8DD7ULL;
  for (auto& w : s_) w = splitmix64(x);
}

std::uint64_t Rng::next_u64() { return xoshiro_next(s_); }

double Rng::uniform() { return detail::unit_open(next_u64()); }

double Rng::normal() {
  const double u1 = uniform(), u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

namespace {

using detail::trailing_zeros;
using detail::unit_open;
using detail::ziggurat_slow_path;
using detail::ZigguratTables;

// Draws for the slow path inside fill_normal: the block's unused words first, then the
// generator itself. `next` ends as the index after the last word taken.
struct BlockDraws {
  const std::uint64_t* bits;
  long next, end;
  Rng& rng;
  std::uint64_t operator()() { return next < end ? bits[next++] : (++next, rng.next_u64()); }
};


}  // namespace

double Rng::normal_ziggurat() {
  const ZigguratTables& z = detail::ziggurat();
  auto draws = [this] { return next_u64(); };
  for (;;) {
    const std::uint64_t bits = xoshiro_next(s_);  // next_u64(), inlined
    const int layer = static_cast<int>(bits & 0x7F);
    const double u = 2.0 * unit_open(bits) - 1.0;
    if (std::abs(u) < z.ratio[layer]) return u * z.x[layer];
    double out;
    if (ziggurat_slow_path(layer, u, z, draws, out)) return out;
  }
}

void Rng::fill_normal(double* out, long n) {
  // A few normals (the plant's process and sensor noise, every step of every run): one at
  // a time, the same stream (see the class comment) without the block's set-up.
  constexpr long kOneAtATime = 16;
  if (n < kOneAtATime) {
    for (long i = 0; i < n; ++i) out[i] = normal_ziggurat();
    return;
  }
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
      if (ziggurat_slow_path(static_cast<int>(bits[j] & 0x7F), 2.0 * unit_open(bits[j]) - 1.0, z, draws, v))
        out[produced++] = v;
      j = draws.next;
    }
  }
}

void Rng::jump() {
  static constexpr std::uint64_t kJump[4] = {0x180ec6d33cfd0abaULL, 0xd5a61266f0c9392cULL, 0xa9582618e03fc9aaULL,
                                             0x39abdc4529b1661cULL};
  std::array<std::uint64_t, 4> acc{};
  for (std::uint64_t word : kJump)
    for (int b = 0; b < 64; ++b) {
      if ((word >> b) & 1)
        for (int k = 0; k < 4; ++k) acc[k] ^= s_[k];
      next_u64();
    }
  s_ = acc;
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

#include "snnctrl/rng.hpp"

#include <cmath>

namespace snnctrl {

namespace {
std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

Rng::Rng(std::uint64_t seed, Stream stream) {
  std::uint64_t x = seed * 0xD1B54A32D192ED03ULL + static_cast<std::uint64_t>(stream) * 0x8CB92BA72F3D8DD7ULL;
  for (auto& w : s_) w = splitmix64(x);
}

std::uint64_t Rng::next_u64() {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() { return (static_cast<double>(next_u64() >> 11) + 0.5) * 0x1.0p-53; }

double Rng::normal() {
  const double u1 = uniform(), u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

// Layer edges x_i of a 128-layer ziggurat for the half normal exp(-x^2/2):
// x_1 = R, each layer has area V, x_0 = V / f(R) is the base layer's virtual width.
struct ZigguratTables {
  static constexpr int kLayers = 128;
  static constexpr double kR = 3.442619855899;
  static constexpr double kV = 9.91256303526217e-3;
  double x[kLayers + 1];
  double ratio[kLayers];  // x_{i+1} / x_i: below it a point is inside the next layer's box
  ZigguratTables() {
    double f = std::exp(-0.5 * kR * kR);
    x[0] = kV / f;
    x[1] = kR;
    x[kLayers] = 0.0;
    for (int i = 2; i < kLayers; ++i) {
      x[i] = std::sqrt(-2.0 * std::log(kV / x[i - 1] + f));
      f = std::exp(-0.5 * x[i] * x[i]);
    }
    for (int i = 0; i < kLayers; ++i) ratio[i] = x[i + 1] / x[i];
  }
};

namespace {
const ZigguratTables& ziggurat() {
  static const ZigguratTables t;
  return t;
}
}  // namespace

double Rng::normal_ziggurat() { return normal_ziggurat_with(ziggurat()); }

void Rng::fill_normal(double* out, long n) {
  const ZigguratTables& z = ziggurat();  // one guard check per vector, not per draw
  for (long i = 0; i < n; ++i) out[i] = normal_ziggurat_with(z);
}

inline double Rng::normal_ziggurat_with(const ZigguratTables& z) {
  for (;;) {
    const std::uint64_t bits = next_u64();
    const int layer = static_cast<int>(bits & 0x7F);
    const double u = 2.0 * ((static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53) - 1.0;
    if (std::abs(u) < z.ratio[layer]) return u * z.x[layer];
    if (layer == 0) {
      // Tail beyond R (Marsaglia's exponential rejection).
      double a, b;
      do {
        a = std::log(uniform()) / ZigguratTables::kR;
        b = std::log(uniform());
      } while (-2.0 * b < a * a);
      return u < 0 ? a - ZigguratTables::kR : ZigguratTables::kR - a;
    }
    const double x = u * z.x[layer];
    const double f_here = std::exp(-0.5 * (z.x[layer] * z.x[layer] - x * x));
    const double f_next = std::exp(-0.5 * (z.x[layer + 1] * z.x[layer + 1] - x * x));
    if (f_next + uniform() * (f_here - f_next) < 1.0) return x;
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

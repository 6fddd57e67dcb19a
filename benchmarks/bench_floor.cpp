// Floors for the SNN-LQR-MSIF step: the least work any exact greedy implementation must do,
// written as plain loops with no dependency on snnctrl (benchmarks/README.md, "Floors").
// bench_floors.py compiles this file with g++ -O3 (x86-64 baseline and -mavx2 -mfma) and runs
//
//   bench_floor compute N STEPS SPIKES REPEATS  the step's minimal arithmetic, STEPS steps with
//                                               SPIKES spike passes in all (spread evenly)
//   bench_floor stream N REPEATS                one streaming read of a 12 x N decoder, f64 and f32
//   bench_floor traffic N REPEATS               one drive pass and one spike pass of the
//                                               minimal-traffic greedy step (f64 and f32 decoder)
//   bench_floor check                           arithmetic self-test against naive loops
//
// Each prints one JSON line; times are per repeat, CPU time of the process and wall time.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <new>
#include <string>
#include <vector>

namespace {

constexpr int kM = 12;  // rows of the stacked decoder G = [D; Dbar] (2 x 6 states)

// The data arrays on a cache-line boundary, as the engine's (cpp/include/snnctrl/aligned_vector.hpp):
// at malloc's 16 bytes, where the 32-byte loads split lines would depend on the heap.
template <class T>
struct LineAllocator {
  typedef T value_type;
  LineAllocator() = default;
  template <class U>
  LineAllocator(const LineAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{64})); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t{64}); }
  bool operator==(const LineAllocator&) const { return true; }
  bool operator!=(const LineAllocator&) const { return false; }
};
template <class T>
using Buffer = std::vector<T, LineAllocator<T>>;

// ------------------------------------------------------------------ timing
double cpu_now() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
struct Times {
  std::vector<double> cpu, wall;
};
template <class F>
Times time_repeats(int repeats, F&& f) {
  Times t;
  for (int r = 0; r < repeats; ++r) {
    const double c0 = cpu_now(), w0 = wall_now();
    f();
    t.cpu.push_back(cpu_now() - c0);
    t.wall.push_back(wall_now() - w0);
  }
  return t;
}
std::string json_list(const std::vector<double>& v) {
  std::string s = "[";
  char buf[32];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%.9g", i ? ", " : "", v[i]);
    s += buf;
  }
  return s + "]";
}
std::string json_times(const char* key, const Times& t) {
  return std::string("\"") + key + "\": {\"cpu\": " + json_list(t.cpu) + ", \"wall\": " + json_list(t.wall) + "}";
}

// ------------------------------------------------------------------ random numbers
// xoshiro256+ (Blackman & Vigna): 64 bits per call, a handful of instructions.
struct Xoshiro {
  std::uint64_t s[4];
  explicit Xoshiro(std::uint64_t seed) {
    for (auto& w : s) {  // splitmix64 seeding
      seed += 0x9E3779B97F4A7C15ull;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      w = z ^ (z >> 31);
    }
  }
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t next() {
    const std::uint64_t out = s[0] + s[3], t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return out;
  }
  double uniform() { return ((next() >> 11) + 0.5) * 0x1.0p-53; }  // in (0, 1)
};

// Four xoshiro256+ lanes stepped side by side: the loop over lanes vectorises (-mavx2), so
// the random bits of a vector of normals cost a few instructions each, as in the engine's
// four-lane voltage-noise generator (cpp/src/normal_kernels.cpp).
struct Xoshiro4 {
  std::uint64_t s[4][4];  // s[k][l]: word k of lane l
  explicit Xoshiro4(Xoshiro& seeder) {
    for (auto& word : s)
      for (auto& lane : word) lane = seeder.next();
  }
  void next4(std::uint64_t* out) {
    for (int l = 0; l < 4; ++l) {
      out[l] = s[0][l] + s[3][l];
      const std::uint64_t t = s[1][l] << 17;
      s[2][l] ^= s[0][l];
      s[3][l] ^= s[1][l];
      s[1][l] ^= s[2][l];
      s[0][l] ^= s[3][l];
      s[2][l] ^= t;
      s[3][l] = Xoshiro::rotl(s[3][l], 45);
    }
  }
};

// Marsaglia & Tsang's 128-layer ziggurat, integer test on the fast path (about 98.8 % of
// draws: one 64-bit draw, a table load, a compare and a multiply). Layer index from the low
// 7 bits, the signed 32-bit abscissa from the high 32 bits, so the two are independent.
struct Ziggurat {
  std::uint32_t k[128];
  double w[128], f[128];
  static constexpr double kR = 3.442619855899;
  Ziggurat() {
    const double m1 = 2147483648.0, vn = 9.91256303526217e-3;
    double dn = kR, tn = dn;
    const double q = vn / std::exp(-0.5 * dn * dn);
    k[0] = static_cast<std::uint32_t>((dn / q) * m1);
    k[1] = 0;
    w[0] = q / m1;
    w[127] = dn / m1;
    f[0] = 1.0;
    f[127] = std::exp(-0.5 * dn * dn);
    for (int i = 126; i >= 1; --i) {
      dn = std::sqrt(-2.0 * std::log(vn / dn + std::exp(-0.5 * dn * dn)));
      k[i + 1] = static_cast<std::uint32_t>((dn / tn) * m1);
      tn = dn;
      f[i] = std::exp(-0.5 * dn * dn);
      w[i] = dn / m1;
    }
  }
  double operator()(Xoshiro& g) const { return from_bits(g.next(), g); }
  // One normal from 64 random bits; the rare rejections draw more from g.
  double from_bits(std::uint64_t bits, Xoshiro& g) const {
    for (;;) {
      const int i = static_cast<int>(bits & 127);
      const std::int32_t h = static_cast<std::int32_t>(bits >> 32);
      const std::uint32_t mag = h < 0 ? 0u - static_cast<std::uint32_t>(h) : static_cast<std::uint32_t>(h);
      if (mag < k[i]) return h * w[i];
      if (i == 0) {  // tail beyond R
        double x, y;
        do {
          x = -std::log(g.uniform()) / kR;
          y = -std::log(g.uniform());
        } while (y + y < x * x);
        return h > 0 ? kR + x : -kR - x;
      }
      const double x = h * w[i];
      if (f[i] + g.uniform() * (f[i - 1] - f[i]) < std::exp(-0.5 * x * x)) return x;
      bits = g.next();
    }
  }
  // n normals: the random bits first (four lanes at a time), then the ziggurat over them
  // (the out buffer holds the bits in between); rejections draw from g.
  void fill(Xoshiro4& lanes, Xoshiro& g, double* out, long n) const {
    for (long i = 0; i < n; i += 4) {
      std::uint64_t w[4];
      lanes.next4(w);
      std::memcpy(out + i, w, sizeof(double) * std::min<long>(4, n - i));
    }
    for (long j = 0; j < n; ++j) {
      std::uint64_t b;
      std::memcpy(&b, out + j, sizeof b);
      out[j] = from_bits(b, g);
    }
  }
};

// ------------------------------------------------------------------ the passes
// G is stored component-major (row c of G at G + c * N), the layout a pass over neurons
// reads as 12 unit-stride streams and the compiler vectorises across neurons.

// Every pass works in blocks of kBlock neurons: a loop the compiler vectorises writes the
// block's values, then a vectorisable 8-lane maximum finds whether the block holds a new
// arg-max (and only then a scan for its first index), so the search never blocks the SIMD.
constexpr long kBlock = 256;

// The 12 rows of a block as restrict pointers, so that the compiler needs no alias checks
// (with 12 streams it would otherwise run the scalar version).
template <class Real>
struct Rows {
  const Real* __restrict r[kM];
  Rows(const Real* G, long N, long j0) {
    for (int c = 0; c < kM; ++c) r[c] = G + c * N + j0;
  }
};

// out[j] = base[j] + sign * sum_c w[c] G[c][j0 + j] over one block, vectorised across j.
template <class Real>
inline void block_dot(const Rows<Real>& R, const double* __restrict w, long n, double* __restrict out) {
  const double w0 = w[0], w1 = w[1], w2 = w[2], w3 = w[3], w4 = w[4], w5 = w[5];
  const double w6 = w[6], w7 = w[7], w8 = w[8], w9 = w[9], w10 = w[10], w11 = w[11];
  for (long j = 0; j < n; ++j)
    out[j] += w0 * R.r[0][j] + w1 * R.r[1][j] + w2 * R.r[2][j] + w3 * R.r[3][j] + w4 * R.r[4][j] +
              w5 * R.r[5][j] + w6 * R.r[6][j] + w7 * R.r[7][j] + w8 * R.r[8][j] + w9 * R.r[9][j] +
              w10 * R.r[10][j] + w11 * R.r[11][j];
}

inline void block_argmax(const double* v, long n, long offset, double& top, long& arg) {
  double lane[8];
  for (double& l : lane) l = top;
  long j = 0;
  for (; j + 8 <= n; j += 8)
    for (int l = 0; l < 8; ++l) lane[l] = v[j + l] > lane[l] ? v[j + l] : lane[l];
  double bmax = top;
  for (double l : lane) bmax = l > bmax ? l : bmax;
  for (; j < n; ++j) bmax = v[j] > bmax ? v[j] : bmax;
  if (!(bmax > top)) return;
  for (j = 0; v[j] != bmax; ++j) {
  }
  top = bmax;
  arg = offset + j;
}

// Drive pass: m_j <- a m_j + b_j + sigma n_j + G_j . g, and the arg-max of the new margins.
template <class Real>
long drive_pass(const Real* G, long N, const double* g, double a, const double* b, double sigma,
                const double* noise, double* m, double& best) {
  long arg = -1;
  double top = 0.0;
  for (long j0 = 0; j0 < N; j0 += kBlock) {
    const long j1 = std::min(N, j0 + kBlock);
    double* __restrict mj = m + j0;
    for (long j = 0; j < j1 - j0; ++j) mj[j] = a * mj[j] + b[j0 + j] + sigma * noise[j0 + j];
    block_dot(Rows<Real>(G, N, j0), g, j1 - j0, mj);
    block_argmax(m + j0, j1 - j0, j0, top, arg);
  }
  best = top;
  return arg;
}

// Spike pass, writing: m_j -= G_j . G_i, and the next arg-max.
template <class Real>
long spike_pass(const Real* G, long N, const double* gi, double* m, double& best) {
  double neg[kM];
  for (int c = 0; c < kM; ++c) neg[c] = -gi[c];
  long arg = -1;
  double top = 0.0;
  for (long j0 = 0; j0 < N; j0 += kBlock) {
    const long j1 = std::min(N, j0 + kBlock);
    block_dot(Rows<Real>(G, N, j0), neg, j1 - j0, m + j0);
    block_argmax(m + j0, j1 - j0, j0, top, arg);
  }
  best = top;
  return arg;
}

// Minimal-traffic drive pass: the threshold is recomputed from the decoder column the pass
// reads anyway (T_j = (|G_j|^2 + t0) / divisor), so only G and the margin move: 12 s + 16
// bytes a neuron (s = sizeof(Real)). The previous step's fast resets arrive folded into g.
template <class Real>
long drive_pass_min_traffic(const Real* G, long N, const double* g, double a, double t0, double inv_div,
                            double* m, double& best) {
  long arg = -1;
  double top = 0.0;
  for (long j0 = 0; j0 < N; j0 += kBlock) {
    const long j1 = std::min(N, j0 + kBlock);
    const Rows<Real> R(G, N, j0);
    double* __restrict mj = m + j0;
    for (long j = 0; j < j1 - j0; ++j) {
      double acc = 0.0, sq = 0.0;
      for (int c = 0; c < kM; ++c) {
        const double v = R.r[c][j];
        acc += g[c] * v;
        sq += v * v;
      }
      mj[j] = a * mj[j] + (a - 1.0) * ((sq + t0) * inv_div) + acc;
    }
    block_argmax(m + j0, j1 - j0, j0, top, arg);
  }
  best = top;
  return arg;
}

// Minimal-traffic spike pass, read-only: the arg-max of m_j - G_j . s, s the sum of the
// columns fired so far this step: 12 s + 8 bytes a neuron (the block buffer stays in L1).
template <class Real>
long spike_pass_read_only(const Real* G, long N, const double* s, const double* m, double& best) {
  double neg[kM];
  for (int c = 0; c < kM; ++c) neg[c] = -s[c];
  long arg = -1;
  double top = 0.0, tmp[kBlock];
  for (long j0 = 0; j0 < N; j0 += kBlock) {
    const long j1 = std::min(N, j0 + kBlock);
    std::memcpy(tmp, m + j0, (j1 - j0) * sizeof(double));
    block_dot(Rows<Real>(G, N, j0), neg, j1 - j0, tmp);
    block_argmax(tmp, j1 - j0, j0, top, arg);
  }
  best = top;
  return arg;
}

template <class Real>
Buffer<Real> random_decoder(long N, double scale, std::uint64_t seed) {
  Xoshiro g(seed);
  Ziggurat z;
  Buffer<Real> G(static_cast<std::size_t>(kM) * N);
  for (auto& v : G) v = static_cast<Real>(scale * z(g));
  return G;
}

// ------------------------------------------------------------------ (a) compute floor
// One step's minimal arithmetic at small N (everything in cache): the 6 x 6 work of the plant,
// sensor, MSIF covariance and drive vector, N normals, the drive pass and the spike passes.
struct SmallDense {
  double Ad[36], Bd[18], C[18], Lq[36], Lr[9], Kxi[18], Kc[18], L[144], Phi[36], Qd[36];
  double x[6], u[3], z[3], P[36], y[kM], g[kM];
  explicit SmallDense(Xoshiro& r) {
    auto fill = [&](double* a, int n, double s) {
      for (int i = 0; i < n; ++i) a[i] = s * (r.uniform() - 0.5);
    };
    fill(Ad, 36, 1e-3), fill(Bd, 18, 1e-2), fill(C, 18, 1.0), fill(Lq, 36, 1e-6), fill(Lr, 9, 0.1);
    fill(Kxi, 18, 1e-2), fill(Kc, 18, 1e-3), fill(L, 144, 1e-3), fill(Phi, 36, 1e-3), fill(Qd, 36, 1e-9);
    for (int i = 0; i < 6; ++i) Ad[i * 7] += 0.999, Phi[i * 7] += 0.999;  // contractions: no blow-up
    fill(x, 6, 1.0), fill(P, 36, 1e-4), fill(y, kM, 1.0);
  }
};

template <int R, int K>
inline void matvec(const double* A, const double* v, double* out, bool add) {
  for (int i = 0; i < R; ++i) {
    double s = add ? out[i] : 0.0;
    for (int k = 0; k < K; ++k) s += A[i * K + k] * v[k];
    out[i] = s;
  }
}

// P <- Phi P Phi^T + Qd (6 x 6): the MSIF covariance step, no solve.
inline void lyapunov_step(const double* Phi, const double* Qd, double* P) {
  double T[36];
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      double s = 0.0;
      for (int k = 0; k < 6; ++k) s += Phi[i * 6 + k] * P[k * 6 + j];
      T[i * 6 + j] = s;
    }
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      double s = Qd[i * 6 + j];
      for (int k = 0; k < 6; ++k) s += T[i * 6 + k] * Phi[j * 6 + k];
      P[i * 6 + j] = s;
    }
}

double compute_floor_run(long N, long steps, long spikes, const Buffer<double>& G, std::uint64_t seed) {
  Xoshiro rng(seed);
  Xoshiro4 lanes(rng);
  Ziggurat zig;
  SmallDense d(rng);
  Buffer<double> m(N, -1.0), b(N), noise(N);
  for (long j = 0; j < N; ++j) b[j] = -1e-4 * (1.0 + rng.uniform());  // (e^{-lam h} - 1) T_j
  const double a = std::exp(-1e-4), el = a, phi = 0.1, psi = 0.1, sigma = 1e-8, reset = 1e-6;
  double checksum = 0.0, best = 0.0, gi[kM], n6[6];
  long fired = 0;
  for (long k = 0; k < steps; ++k) {
    // controller output and plant, sensor with their noise (6 + 3 normals)
    double e[6];
    for (int i = 0; i < 6; ++i) e[i] = d.y[i] - d.y[6 + i];
    matvec<3, 6>(d.Kc, e, d.u, false);
    double xn[6];
    matvec<6, 6>(d.Ad, d.x, xn, false);
    matvec<6, 3>(d.Bd, d.u, xn, true);
    for (int i = 0; i < 6; ++i) n6[i] = zig(rng);
    matvec<6, 6>(d.Lq, n6, xn, true);
    std::memcpy(d.x, xn, sizeof xn);
    matvec<3, 6>(d.C, d.x, d.z, false);
    for (int i = 0; i < 3; ++i) n6[i] = zig(rng);
    matvec<3, 3>(d.Lr, n6, d.z, true);
    // MSIF: gain ratios from diag(C P C^T), covariance step
    double ratio = 0.0;
    for (int i = 0; i < 3; ++i)
      for (int p = 0; p < 6; ++p)
        for (int q = 0; q < 6; ++q) ratio += d.C[i * 6 + p] * d.P[p * 6 + q] * d.C[i * 6 + q];
    lyapunov_step(d.Phi, d.Qd, d.P);
    // drive vector g = phi [Kxi z; 0] + psi L y
    for (int c = 0; c < kM; ++c) d.y[c] *= el;
    matvec<kM, kM>(d.L, d.y, d.g, false);
    double cz[6];
    matvec<6, 3>(d.Kxi, d.z, cz, false);
    for (int c = 0; c < kM; ++c) d.g[c] = psi * d.g[c] + (c < 6 ? phi * cz[c] : 0.0);
    // voltage noise, drive pass, spike passes (the measured count, spread evenly)
    zig.fill(lanes, rng, noise.data(), N);
    long arg = drive_pass(G.data(), N, d.g, a, b.data(), sigma, noise.data(), m.data(), best);
    const long target = (k + 1) * spikes / steps;
    for (; fired < target; ++fired) {
      const long i = arg >= 0 ? arg : fired % N;
      for (int c = 0; c < kM; ++c) gi[c] = G[c * N + i], d.y[c] += gi[c];
      m[i] -= reset;
      arg = spike_pass(G.data(), N, gi, m.data(), best);
    }
    checksum += best + ratio * 1e-30;
  }
  return checksum + m[0] + d.x[0] + d.P[0];
}

int run_compute(long N, long steps, long spikes, int repeats) {
  const Buffer<double> G = random_decoder<double>(N, 0.01, 1);
  double sink = 0.0;
  sink += compute_floor_run(N, steps, spikes, G, 7);  // warm-up
  const Times t = time_repeats(repeats, [&] { sink += compute_floor_run(N, steps, spikes, G, 7); });
  std::printf("{\"mode\": \"compute\", \"N\": %ld, \"steps\": %ld, \"spikes\": %ld, %s, \"checksum\": %.6g}\n", N,
              steps, spikes, json_times("run", t).c_str(), sink);
  return 0;
}

// ------------------------------------------------------------------ (b) bandwidth floors
template <class Real>
double stream_sum(const Real* a, std::size_t n) {
  // Eight independent partial sums: the read, not the add chain, sets the speed.
  double s[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8)
    for (int k = 0; k < 8; ++k) s[k] += a[i + k];
  for (; i < n; ++i) s[0] += a[i];
  return s[0] + s[1] + s[2] + s[3] + s[4] + s[5] + s[6] + s[7];
}

int run_stream(long N, int repeats) {
  const auto G64 = random_decoder<double>(N, 0.01, 1);
  const auto G32 = random_decoder<float>(N, 0.01, 1);
  double sink = stream_sum(G64.data(), G64.size()) + stream_sum(G32.data(), G32.size());
  Times t64, t32;
  for (int r = 0; r < repeats; ++r) {  // interleaved
    auto a = time_repeats(1, [&] { sink += stream_sum(G64.data(), G64.size()); });
    auto b = time_repeats(1, [&] { sink += stream_sum(G32.data(), G32.size()); });
    t64.cpu.push_back(a.cpu[0]), t64.wall.push_back(a.wall[0]);
    t32.cpu.push_back(b.cpu[0]), t32.wall.push_back(b.wall[0]);
  }
  std::printf("{\"mode\": \"stream\", \"N\": %ld, \"bytes_f64\": %zu, \"bytes_f32\": %zu, %s, %s, \"checksum\": %.6g}\n",
              N, G64.size() * sizeof(double), G32.size() * sizeof(float), json_times("f64", t64).c_str(),
              json_times("f32", t32).c_str(), sink);
  return 0;
}

template <class Real>
void traffic_passes(long N, int repeats, Times& drive, Times& spike, double& sink) {
  const auto G = random_decoder<Real>(N, 0.01, 1);
  Buffer<double> m(N, -1e-3);
  double g[kM], s[kM], best = 0.0;
  for (int c = 0; c < kM; ++c) g[c] = 1e-6 * (c + 1), s[c] = 1e-6 * (kM - c);
  const double a = std::exp(-1e-4), t0 = 1e-4, inv_div = 0.5;
  sink += drive_pass_min_traffic(G.data(), N, g, a, t0, inv_div, m.data(), best);  // warm-up
  for (int r = 0; r < repeats; ++r) {
    auto d = time_repeats(1, [&] { sink += drive_pass_min_traffic(G.data(), N, g, a, t0, inv_div, m.data(), best); });
    auto p = time_repeats(1, [&] { sink += spike_pass_read_only(G.data(), N, s, m.data(), best); });
    drive.cpu.push_back(d.cpu[0]), drive.wall.push_back(d.wall[0]);
    spike.cpu.push_back(p.cpu[0]), spike.wall.push_back(p.wall[0]);
  }
  sink += best + m[N / 2];
}

int run_traffic(long N, int repeats) {
  Times d64, s64, d32, s32;
  double sink = 0.0;
  traffic_passes<double>(N, repeats, d64, s64, sink);
  traffic_passes<float>(N, repeats, d32, s32, sink);
  std::printf("{\"mode\": \"traffic\", \"N\": %ld, %s, %s, %s, %s, \"checksum\": %.6g}\n", N,
              json_times("drive_f64", d64).c_str(), json_times("spike_f64", s64).c_str(),
              json_times("drive_f32", d32).c_str(), json_times("spike_f32", s32).c_str(), sink);
  return 0;
}

// ------------------------------------------------------------------ self-test
// The passes against naive loops over the row-major N x 12 layout, and the normals' moments.
int run_check() {
  const long N = 1001;
  const auto G = random_decoder<double>(N, 0.3, 3);
  auto col = [&](long j, int c) { return G[c * N + j]; };
  Xoshiro rng(5);
  Buffer<double> m(N), b(N), noise(N), m_ref;
  for (long j = 0; j < N; ++j) m[j] = rng.uniform() - 0.9, b[j] = -0.01 * rng.uniform(), noise[j] = rng.uniform();
  double g[kM], gi[kM];
  for (int c = 0; c < kM; ++c) g[c] = rng.uniform() - 0.3;
  const double a = 0.99, sigma = 0.05;
  double err = 0.0, best = 0.0;
  int failures = 0;
  m_ref = m;
  const long arg = drive_pass(G.data(), N, g, a, b.data(), sigma, noise.data(), m.data(), best);
  long ref_arg = -1;
  double ref_top = 0.0;
  for (long j = 0; j < N; ++j) {
    double dot = 0.0;
    for (int c = 0; c < kM; ++c) dot += col(j, c) * g[c];
    m_ref[j] = a * m_ref[j] + b[j] + sigma * noise[j] + dot;
    if (m_ref[j] > ref_top) ref_top = m_ref[j], ref_arg = j;
    err = std::max(err, std::abs(m_ref[j] - m[j]));
  }
  failures += arg != ref_arg;
  for (int c = 0; c < kM; ++c) gi[c] = col(arg, c);
  const long arg2 = spike_pass(G.data(), N, gi, m.data(), best);
  ref_arg = -1, ref_top = 0.0;
  for (long j = 0; j < N; ++j) {
    double dot = 0.0;
    for (int c = 0; c < kM; ++c) dot += col(j, c) * gi[c];
    m_ref[j] -= dot;
    if (m_ref[j] > ref_top) ref_top = m_ref[j], ref_arg = j;
    err = std::max(err, std::abs(m_ref[j] - m[j]));
  }
  failures += arg2 != ref_arg;
  // read-only pass with s = gi against the written margins of the previous pass
  Buffer<double> before(m_ref);
  for (long j = 0; j < N; ++j) {
    double dot = 0.0;
    for (int c = 0; c < kM; ++c) dot += col(j, c) * gi[c];
    before[j] += dot;
  }
  const long arg3 = spike_pass_read_only(G.data(), N, gi, before.data(), best);
  failures += arg3 != ref_arg;
  // minimal-traffic drive pass: threshold from the column
  Buffer<double> m2(N, 0.1), m2_ref(N, 0.1);
  drive_pass_min_traffic(G.data(), N, g, a, 0.2, 0.5, m2.data(), best);
  for (long j = 0; j < N; ++j) {
    double dot = 0.0, sq = 0.0;
    for (int c = 0; c < kM; ++c) dot += col(j, c) * g[c], sq += col(j, c) * col(j, c);
    m2_ref[j] = a * m2_ref[j] + (a - 1.0) * (sq + 0.2) * 0.5 + dot;
    err = std::max(err, std::abs(m2_ref[j] - m2[j]));
  }
  // normals: mean, variance, tail mass beyond 3 sigma (0.27 %)
  Ziggurat z;
  Xoshiro r2(11);
  Xoshiro4 lanes(r2);
  const long n = 2000000, chunk = 350;  // the compute floor's call size
  double s1 = 0.0, s2 = 0.0, s4 = 0.0, buf[chunk];
  long tail = 0;
  for (long i = 0; i < n; i += chunk) {
    z.fill(lanes, r2, buf, chunk);
    for (double v : buf) {
      s1 += v, s2 += v * v, s4 += v * v * v * v;
      tail += std::abs(v) > 3.0;
    }
  }
  const double mean = s1 / n, var = s2 / n - mean * mean, kurt = s4 / n;
  std::printf("{\"mode\": \"check\", \"max_abs_error\": %.3g, \"argmax_failures\": %d, \"normal_mean\": %.5g, "
              "\"normal_var\": %.5g, \"normal_fourth_moment\": %.5g, \"normal_tail_3sigma\": %.5g}\n",
              err, failures, mean, var, kurt, static_cast<double>(tail) / n);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  auto arg = [&](int i) { return std::atol(argv[i]); };
  if (mode == "compute" && argc == 6) return run_compute(arg(2), arg(3), arg(4), static_cast<int>(arg(5)));
  if (mode == "stream" && argc == 4) return run_stream(arg(2), static_cast<int>(arg(3)));
  if (mode == "traffic" && argc == 4) return run_traffic(arg(2), static_cast<int>(arg(3)));
  if (mode == "check" && argc == 2) return run_check();
  std::fprintf(stderr,
               "usage: bench_floor compute N STEPS SPIKES REPEATS | stream N REPEATS | traffic N REPEATS | check\n");
  return 2;
}

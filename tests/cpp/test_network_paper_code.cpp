// step_paper_code (one fused pass per RK4 stage) against the Eigen expressions it
// replaced, written out here as the reference: the same numbers bit for bit, with the
// published code's four stage draws and with one draw a step (network.paper_noise).
#include <gtest/gtest.h>

#include <cmath>

#include "snnctrl/network.hpp"
#include "snnctrl/network_isa.hpp"

using namespace snnctrl;

namespace {

struct NetSetup {
  NetworkConfig cfg;
  Mat G;
  Vec T;
  double dt = 0.05;
};

// The published-code step as it was written with Eigen temporaries (network.cpp before
// network_paper_code.cpp), on a saved network state.
void reference_step(const NetSetup& u, const Drive& d, SpikeCodingNetwork::State& st) {
  const NetworkConfig& cfg = u.cfg;
  const Mat& G = u.G;
  const Mat Gt = G.transpose();
  const long N = G.cols();
  const bool compensated = cfg.leak == VoltageLeak::Compensated;
  const double kappa = compensated ? cfg.mu * std::pow(cfg.lam, 3) : 0.0;
  const double reset_self = cfg.fast_weights == FastWeights::Boerlin ? cfg.mu * cfg.lam * cfg.lam : 0.0;
  const double h = u.dt, lam = cfg.lam, phi = 1.0, psi = 1.0;
  Vec s = Vec::Zero(N);
  for (int i : st.spikes) s(i) = 1.0;
  Vec drive = Vec::Zero(N);
  if (cfg.dense_reference) {
    const Mat W = G.transpose() * d.L * G;
    drive.noalias() += phi * (G.transpose() * d.c);
    drive.noalias() += psi * (W * st.r);
    if (d.L_held.size()) drive.noalias() += phi * (G.transpose() * d.L_held * G * st.r);
  } else {
    Vec w = phi * d.c;
    w.noalias() += psi * (d.L * st.y);
    if (d.L_held.size()) w.noalias() += phi * (d.L_held * st.y);
    drive.noalias() += Gt * w;
  }
  if (kappa != 0.0) drive += (psi * kappa) * st.r;
  if (!st.spikes.empty()) {
    const Mat GtG = G.transpose() * G;
    drive -= cfg.dense_reference ? Vec(GtG * s) : Vec(G.transpose() * (G * s));
    drive -= reset_self * s;
  }
  LaneRng rng(0, Stream::NetworkNoise);
  rng.set_state(st.rng);
  const bool one_draw = cfg.paper_noise == PaperNoise::OneDraw;
  const double sigma = cfg.voltage_noise, stage_sigma = one_draw ? 0.0 : sigma;
  Mat xi(N, one_draw ? 1 : 4);  // the step's normals in one call, column k for stage k
  if (sigma > 0) rng.fill_normal(xi.data(), xi.size());
  auto f = [&](const Vec& v, int stage) -> Vec {
    Vec out = -lam * v + drive;
    if (stage_sigma > 0) out += stage_sigma * xi.col(stage);
    return out;
  };
  Vec& V = st.V;
  const Vec k1 = h * f(V, 0);
  const Vec k2 = h * f(V + 0.5 * k1, 1);
  const Vec k3 = h * f(V + 0.5 * k2, 2);
  const Vec k4 = h * f(V + k3, 3);
  V += (k1 + 2 * k2 + 2 * k3 + k4) / 6.0;
  if (one_draw && sigma > 0) V += paper_one_draw_gain(h, lam, sigma) * xi.col(0);
  st.spikes.clear();
  s.setZero();
  for (long i = 0; i < N; ++i)
    if (st.active[i] && V(i) >= u.T(i)) {
      st.spikes.push_back(static_cast<int>(i));
      s(i) = 1.0;
    }
  auto g = [&](const Vec& r) -> Vec { return -lam * r + s; };
  Vec& r = st.r;
  const Vec q1 = h * g(r);
  const Vec q2 = h * g(r + 0.5 * q1);
  const Vec q3 = h * g(r + 0.5 * q2);
  const Vec q4 = h * g(r + q3);
  r += (q1 + 2 * q2 + 2 * q3 + q4) / 6.0;
  st.y = G * r;
  st.rng = rng.state();
}

void expect_bitwise(const Vec& a, const Vec& b, const char* what, long step) {
  ASSERT_EQ(a.size(), b.size());
  for (long i = 0; i < a.size(); ++i) ASSERT_EQ(a(i), b(i)) << what << "(" << i << ") at step " << step;
}

struct Variant {
  bool dense, noisy, boerlin, compensated, held;
  int N;
  PaperNoise noise = PaperNoise::StageDraws;
};

// Restores the instruction-set level a test switched.
class NetworkPaperCode : public ::testing::Test {
 protected:
  std::string before_ = isa_level();
  ~NetworkPaperCode() override { set_isa_level(before_); }
};

void check_against_reference() {
  const Variant variants[] = {
      {false, true, false, false, false, 350},  // the presets' N
      {false, true, false, false, false, 41},  // N odd (unaligned rows)
      {false, true, false, false, false, 301},  // N >= 128: Eigen sums G s in blocks of 16 columns
      {false, false, false, false, false, 40},
      {false, true, true, true, true, 33},
      {true, true, false, false, true, 24},
      {true, false, true, false, false, 24},
      {false, true, false, false, false, 350, PaperNoise::OneDraw},
      {false, true, false, false, false, 41, PaperNoise::OneDraw},
      {false, true, true, true, true, 33, PaperNoise::OneDraw},
      {true, true, false, false, true, 24, PaperNoise::OneDraw},
  };
  for (const Variant& v : variants) {
    NetSetup u;
    const int m = 4;
    u.cfg.N = v.N;
    u.cfg.spike_mode = SpikeMode::PaperCode;
    u.cfg.lam = 0.05;
    u.cfg.mu = 0.01;
    u.cfg.voltage_noise = v.noisy ? 3e-3 : 0.0;
    u.cfg.fast_weights = v.boerlin ? FastWeights::Boerlin : FastWeights::PaperCode;
    u.cfg.leak = v.compensated ? VoltageLeak::Compensated : VoltageLeak::Leaky;
    u.cfg.dense_reference = v.dense;
    u.cfg.paper_noise = v.noise;
    Rng draws(3, Stream::DecoderD);
    u.G = 0.1 * draws.normal_matrix(m, v.N);
    u.T = spike_thresholds(u.G, u.cfg.lam, u.cfg.mu, u.cfg.nu, 2.0);
    SpikeCodingNetwork net(u.cfg, u.G, u.T, u.dt, 17);
    net.set_rates(Vec::Constant(v.N, 0.5));
    Drive d;
    d.L = 0.3 * draws.normal_matrix(m, m);
    if (v.held) d.L_held = 0.2 * draws.normal_matrix(m, m);
    long spikes = 0;
    for (long k = 0; k < 300; ++k) {
      d.c = 2.0 * draws.normal_matrix(m, 1).col(0);
      // Silenced neurons never fire: the first, one in the middle, the last (a partial
      // group when N is not a multiple of the lanes).
      if (k == 150) net.silence({0, static_cast<int>(v.N / 2), static_cast<int>(v.N - 1)});
      SpikeCodingNetwork::State ref = net.save();
      reference_step(u, d, ref);
      net.step(d, k);
      const auto got = net.save();
      expect_bitwise(got.V, ref.V, "V", k);
      expect_bitwise(got.r, ref.r, "r", k);
      expect_bitwise(got.y, ref.y, "y", k);
      ASSERT_EQ(got.spikes, ref.spikes) << "step " << k;
      ASSERT_EQ(got.rng, ref.rng) << "step " << k;
      spikes += got.spikes.size();
    }
    EXPECT_GT(spikes, 50) << "N = " << v.N;  // the held-pulse branch was exercised
  }
}

}  // namespace

// At every instruction-set level (the RK4 passes run in that level's lanes, the N mod
// lanes rest in scalar code): the same bits as the scalar Eigen reference.
TEST_F(NetworkPaperCode, StepEqualsTheEigenReferenceBitForBitAtEveryLevel) {
  ASSERT_FALSE(isa_levels().empty());
  for (const std::string& level : isa_levels()) {
    SCOPED_TRACE("level " + level);
    set_isa_level(level);  // networks built from here on use it
    check_against_reference();
  }
}

// The one-draw gain against the stage weights read off the RK4 itself: V_new is linear in
// the stage draws, so stage i's weight is V_new for xi = e_i (V = 0, no drive), and one
// draw of h sigma sqrt(sum w_i^2) has the law of the four (independent standard normals).
TEST(NetworkPaperCodeNoise, OneDrawGainIsTheFourStageDrawsStandardDeviation) {
  for (double h : {0.05, 0.01, 0.5})
    for (double lam : {0.0, 0.023, 1.0, 3.0}) {
      const double sigma = 0.7;
      double sum_sq = 0;
      for (int i = 0; i < 4; ++i) {
        auto f = [&](double v, int stage) { return h * (-lam * v + sigma * (stage == i ? 1.0 : 0.0)); };
        const double k1 = f(0.0, 0), k2 = f(0.5 * k1, 1), k3 = f(0.5 * k2, 2), k4 = f(k3, 3);
        const double w = (k1 + 2 * k2 + 2 * k3 + k4) / 6.0;
        sum_sq += w * w;
      }
      EXPECT_NEAR(paper_one_draw_gain(h, lam, sigma), std::sqrt(sum_sq), 1e-14 * std::sqrt(sum_sq))
          << "h " << h << " lambda " << lam;
    }
  // The rendezvous preset's z = h lambda is small: the variance is then 10/36 (h sigma)^2.
  EXPECT_NEAR(paper_one_draw_gain(0.05, 0.0, 1.0), 0.05 * std::sqrt(10.0 / 36.0), 1e-15);
}

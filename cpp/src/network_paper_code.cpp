// The published code's network step (network.spike_mode = "paper-code"), kept apart from
// the impulse engine. One pass per RK4 stage over plain arrays, no temporaries: every
// element sees the same IEEE operations in the same order as the Eigen expressions
// it replaces (tests/cpp/test_network_paper_code.cpp keeps those as the reference).
#include "snnctrl/network.hpp"

namespace snnctrl {

void SpikeCodingNetwork::step_paper_code(const Drive& d) {
  // Published code: s held from the previous threshold check, r frozen in the RK4 of V,
  // a fresh noise draw at every stage, then RK4 of r' = -lambda r + s.
  const double h = dt_, lam = cfg_.lam, sigma = cfg_.voltage_noise;
  const long N = V_.size();
  const bool noisy = sigma > 0;
  // Scratch kept by the network (no allocation after the first step): the drive, G^T G s
  // and G s as Eigen vectors (the products write them as before); s and the noise.
  paper_drive_.setZero(N);
  add_drive(d, 1.0, 1.0, paper_drive_);
  paper_scratch_.resize(noisy ? 5 * N : N);
  double* s = paper_scratch_.data();
  double* xi = s + N;  // the four stages' noise, drawn in stage order
  Eigen::Map<Vec> s_v(s, N);
  s_v.setZero();
  for (int i : spikes_) s[i] = 1.0;
  const bool spiked = !spikes_.empty();
  if (spiked) {
    if (cfg_.dense_reference) {
      paper_gts_.noalias() = dense_GtG_ * s_v;
    } else {
      paper_gs_.noalias() = G_ * s_v;
      paper_gts_.noalias() = G_.transpose() * paper_gs_;
    }
  }
  if (noisy)
    for (int stage = 0; stage < 4; ++stage) rng_.fill_normal(xi + stage * N, N);
  const double* xi1 = xi;
  const double* xi2 = xi + N;
  const double* xi3 = xi + 2 * N;
  const double* xi4 = xi + 3 * N;
  const double* drive = paper_drive_.data();
  const double* gts = paper_gts_.data();
  double* V = V_.data();
  const double neg_lam = -lam;
  // f(v) = -lambda v + drive + sigma xi, k = h f(.), V += (k1 + 2 k2 + 2 k3 + k4) / 6.
  for (long i = 0; i < N; ++i) {
    double c = drive[i];
    if (spiked) c = (c - gts[i]) - reset_self_ * s[i];
    auto f = [&](double v, const double* noise) {
      double out = neg_lam * v + c;
      if (noisy) out = out + sigma * noise[i];
      return h * out;
    };
    const double k1 = f(V[i], xi1);
    const double k2 = f(V[i] + 0.5 * k1, xi2);
    const double k3 = f(V[i] + 0.5 * k2, xi3);
    const double k4 = f(V[i] + k3, xi4);
    V[i] = V[i] + (((k1 + 2 * k2) + 2 * k3) + k4) / 6.0;
  }
  spikes_.clear();
  for (long i = 0; i < N; ++i) {
    s[i] = 0.0;
    if (active_[i] && V[i] >= T_(i)) {
      spikes_.push_back(static_cast<int>(i));
      s[i] = 1.0;
    }
  }
  double* r = r_.data();
  for (long i = 0; i < N; ++i) {
    auto g = [&](double x) { return h * (neg_lam * x + s[i]); };
    const double q1 = g(r[i]);
    const double q2 = g(r[i] + 0.5 * q1);
    const double q3 = g(r[i] + 0.5 * q2);
    const double q4 = g(r[i] + q3);
    r[i] = r[i] + (((q1 + 2 * q2) + 2 * q3) + q4) / 6.0;
  }
  y_.noalias() = G_ * r_;
}

}  // namespace snnctrl

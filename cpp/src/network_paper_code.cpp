// The published code's network step (network.spike_mode = "paper-code"), kept apart from
// the impulse engine. One pass per RK4 stage over plain arrays, no temporaries: every
// element sees the same IEEE operations in the same order as the Eigen expressions
// it replaces (tests/cpp/test_network_paper_code.cpp keeps those as the reference).
#include <algorithm>

#include "snnctrl/network.hpp"

namespace snnctrl {

namespace {

// out = G s for the 0/1 vector s of the spiking columns, summing only those. Eigen's
// matrix-vector product, which this replaces, sums the columns in blocks (all of them
// below 128 columns, else 16 at a time: Eigen 3.4 GeneralMatrixVector.h), each block
// from 0 in ascending column order, and adds each block's sum to the result; a zero
// term changes no sum, so visiting only the spiking columns, block by block, gives the
// same bits (the test compares with Eigen's product).
void spike_column_sum(const Mat& G, const double* s, Vec& out, Vec& block) {
  const long m = G.rows(), cols = G.cols();
  const long per_block = cols < 128 ? cols : (m * static_cast<long>(sizeof(double)) < 32000 ? 16 : 4);
  out.setZero(m);
  block.resize(m);
  for (long j0 = 0; j0 < cols; j0 += per_block) {
    const long j1 = std::min(cols, j0 + per_block);
    bool any = false;
    for (long j = j0; j < j1; ++j) {
      if (s[j] == 0.0) continue;
      if (!any) block.setZero();
      any = true;
      const double* g = G.data() + j * m;
      for (long i = 0; i < m; ++i) block[i] = block[i] + g[i];
    }
    if (any)
      for (long i = 0; i < m; ++i) out[i] = out[i] + block[i];
  }
}

// The four RK4 stages of V' = -lambda V + c + sigma xi_s, c = drive (- G^T G s - reset s
// after spikes), per neuron in the order of the Eigen expressions of the reference.
template <bool kNoisy, bool kSpiked>
void rk4_voltages(long N, double h, double lam, double sigma, double reset_self, const double* drive,
                  const double* gts, const double* s, const double* xi, double* V) {
  const double neg_lam = -lam;
  const double *xi1 = xi, *xi2 = xi + N, *xi3 = xi + 2 * N, *xi4 = xi + 3 * N;
  for (long i = 0; i < N; ++i) {
    double c = drive[i];
    if constexpr (kSpiked) c = (c - gts[i]) - reset_self * s[i];
    auto f = [&](double v, const double* noise) {
      double out = neg_lam * v + c;
      if constexpr (kNoisy) out = out + sigma * noise[i];
      return h * out;
    };
    const double k1 = f(V[i], xi1);
    const double k2 = f(V[i] + 0.5 * k1, xi2);
    const double k3 = f(V[i] + 0.5 * k2, xi3);
    const double k4 = f(V[i] + k3, xi4);
    V[i] = V[i] + (((k1 + 2 * k2) + 2 * k3) + k4) / 6.0;
  }
}

}  // namespace

void SpikeCodingNetwork::step_paper_code(const Drive& d) {
  // Published code: s held from the previous threshold check, r frozen in the RK4 of V,
  // a fresh noise draw at every stage, then RK4 of r' = -lambda r + s.
  const double h = dt_, lam = cfg_.lam, sigma = cfg_.voltage_noise;
  const long N = V_.size();
  const bool noisy = sigma > 0;
  // Scratch kept by the network (no allocation after the first step): the drive, G^T G s,
  // G s and a block sum as Eigen vectors; s and the noise.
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
      spike_column_sum(G_, s, paper_gs_, paper_block_);
      paper_gts_.noalias() = G_.transpose() * paper_gs_;
    }
  }
  if (noisy)
    for (int stage = 0; stage < 4; ++stage) rng_.fill_normal(xi + stage * N, N);
  double* V = V_.data();
  const double *drive = paper_drive_.data(), *gts = paper_gts_.data();
  if (noisy && spiked)
    rk4_voltages<true, true>(N, h, lam, sigma, reset_self_, drive, gts, s, xi, V);
  else if (noisy)
    rk4_voltages<true, false>(N, h, lam, sigma, reset_self_, drive, gts, s, xi, V);
  else if (spiked)
    rk4_voltages<false, true>(N, h, lam, sigma, reset_self_, drive, gts, s, xi, V);
  else
    rk4_voltages<false, false>(N, h, lam, sigma, reset_self_, drive, gts, s, xi, V);
  spikes_.clear();
  for (long i = 0; i < N; ++i) {
    s[i] = 0.0;
    if (active_[i] && V[i] >= T_(i)) {
      spikes_.push_back(static_cast<int>(i));
      s[i] = 1.0;
    }
  }
  double* r = r_.data();
  const double neg_lam = -lam;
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

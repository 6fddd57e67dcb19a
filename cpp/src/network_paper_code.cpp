// The published code's network step (network.spike_mode = "paper-code"), kept apart from
// the impulse engine. The RK4 of V and of r are passes over plain arrays at the run-time
// instruction-set level (network_kernels.hpp), no temporaries: every element sees the
// same IEEE operations in the same order as the Eigen expressions it replaces (tests/cpp/test_network_paper_code.cpp keeps those as the reference).
#include <algorithm>
#include <cmath>

#include "snnctrl/network.hpp"
#include "snnctrl/network_kernels.hpp"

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

// Doubles in one of Eigen's packets where this file is compiled (the baseline level).
constexpr int kEigenPacketDoubles = Eigen::internal::packet_traits<double>::size;

}  // namespace

void SpikeCodingNetwork::transposed_product(const Vec& x, Vec& out) const {
  // G^T x in the run-time level's kernel, which sums as Eigen's row-major product with
  // packets of two doubles does (network_kernels.hpp); Eigen's own product elsewhere (other
  // packet widths, and one neuron, which Eigen takes as a dot product).
  const long N = G_.cols();
  out.resize(N);
  if (kEigenPacketDoubles != 2 || N < 2 || Gt_.rows() != N) {
    out.noalias() = G_.transpose() * x;
    return;
  }
  kernels_->transposed_gemv(kernels::TransposedProduct{Gt_.data(), N, G_.rows(), x.data(), out.data()});
}

double paper_one_draw_gain(double h, double lam, double sigma) {
  // RK4 of V' = -lam V + c + sigma xi_i with xi_i fresh at stage i adds
  // h sigma (w1 xi_1 + w2 xi_2 + w3 xi_3 + w4 xi_4) to V (z = h lam); independent
  // standard normals sum to a normal of variance w1^2 + w2^2 + w3^2 + w4^2.
  const double z = h * lam;
  const double w1 = 1.0 / 6 - z / 6 + z * z / 12 - z * z * z / 24, w2 = 1.0 / 3 - z / 6 + z * z / 12,
               w3 = 1.0 / 3 - z / 6, w4 = 1.0 / 6;
  return h * sigma * std::sqrt(w1 * w1 + w2 * w2 + w3 * w3 + w4 * w4);
}

void SpikeCodingNetwork::step_paper_code(const Drive& d) {
  // Published code: s held from the previous threshold check, r frozen in the RK4 of V,
  // a fresh noise draw at every stage (paper_noise = stage-draws; one-draw: one draw of
  // their summed variance, equal in law), then RK4 of r' = -lambda r + s.
  const double h = dt_, lam = cfg_.lam, sigma = cfg_.voltage_noise;
  const long N = V_.size();
  const bool noisy = sigma > 0, one_draw = cfg_.paper_noise == PaperNoise::OneDraw;
  const long draws = one_draw ? N : 4 * N;
  // Scratch kept by the network (no allocation after the first step): the drive, G^T G s,
  // G s and a block sum as Eigen vectors; s and the noise.
  paper_drive_.setZero(N);
  add_drive(d, 1.0, 1.0, paper_drive_);
  paper_scratch_.resize(noisy ? N + draws : N);
  double* s = paper_scratch_.data();
  double* xi = s + N;  // the step's draw, or the four stages' in stage order
  Eigen::Map<Vec> s_v(s, N);
  s_v.setZero();
  for (int i : spikes_) s[i] = 1.0;
  const bool spiked = !spikes_.empty();
  if (spiked) {
    if (cfg_.dense_reference) {
      paper_gts_.noalias() = dense_GtG_ * s_v;
    } else {
      spike_column_sum(G_, s, paper_gs_, paper_block_);
      transposed_product(paper_gs_, paper_gts_);
    }
  }
  if (noisy) rng_.fill_normal(xi, draws);  // one-draw: N normals; else stage k's N at xi + k N
  // The RK4 stages at the network's instruction-set level (network_kernels.hpp).
  kernels::PaperVoltagePass pass;
  pass.V = V_.data();
  pass.drive = paper_drive_.data();
  pass.gts = spiked ? paper_gts_.data() : nullptr;
  pass.s = s;
  pass.xi = noisy ? xi : nullptr;
  pass.N = N;
  pass.h = h;
  pass.lam = lam;
  pass.sigma = sigma;
  pass.reset_self = reset_self_;
  pass.one_draw = one_draw;
  pass.one_draw_gain = one_draw ? paper_one_draw_gain(h, lam, sigma) : 0.0;
  kernels_->paper_voltages(pass);
  // The threshold check and RK4 of r in one pass; the spikes in increasing neuron order.
  spikes_.resize(static_cast<std::size_t>(N));  // within the capacity reserved for N
  kernels::PaperRatePass rates;
  rates.r = r_.data();
  rates.s = s;
  rates.V = V_.data();
  rates.T = T_eff_.data();  // NaN where silenced
  rates.spikes = spikes_.data();
  rates.N = N;
  rates.h = h;
  rates.lam = lam;
  spikes_.resize(static_cast<std::size_t>(kernels_->paper_fire_rates(rates)));
  y_.setZero();  // y = G r as Eigen evaluates it: zero, then the product added
  add_product(G_, r_, y_);
}

}  // namespace snnctrl

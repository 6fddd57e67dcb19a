#include "snnctrl/network.hpp"

#include <algorithm>
#include <cmath>

namespace snnctrl {

PaperWeights paper_weights(const Mat& A, const Mat& B, const Mat& C, const Mat& K, const Mat& Kc,
                           const Mat& D, const Mat& Dbar, double lam, double mu) {
  const long N = D.cols(), n = A.rows();
  const Mat I = Mat::Identity(N, N);
  PaperWeights w;
  w.F = D.transpose() * B;                                                // (9)
  w.Omega_s = D.transpose() * (A + lam * Mat::Identity(n, n)) * D;        // (10)
  w.Omega_f = -(D.transpose() * D + mu * lam * lam * I);                  // (11)
  w.Omega_k = -D.transpose() * K * C * D;                                 // (12)
  w.F_k = D.transpose() * K;                                              // (13)
  w.Omega_c = -D.transpose() * B * Kc * D;                                // (22)
  w.Omega_bar = D.transpose() * B * Kc * Dbar;                            // (23)
  w.Omega_bar_f = -(Dbar.transpose() * Dbar + mu * lam * lam * I);        // (24)
  w.D_u = -Kc * (D - Dbar);                                               // (26)
  return w;
}

Vec spike_thresholds(const Mat& G, double lam, double mu, double nu, double divisor) {
  return (G.colwise().squaredNorm().transpose().array() + nu * lam + mu * lam * lam) / divisor;
}

SpikeCodingNetwork::SpikeCodingNetwork(const NetworkConfig& cfg, Mat G, Vec thresholds, double dt,
                                       std::uint64_t seed)
    : cfg_(cfg), G_(std::move(G)), T_(std::move(thresholds)), dt_(dt), rng_(seed, Stream::NetworkNoise) {
  const long N = G_.cols();
  const bool compensated = cfg_.leak == VoltageLeak::Compensated;
  a_ = compensated ? 0.0 : cfg_.lam;
  kappa_ = compensated ? cfg_.mu * std::pow(cfg_.lam, 3) : 0.0;
  reset_self_ = cfg_.fast_weights == FastWeights::Boerlin ? cfg_.mu * cfg_.lam * cfg_.lam : 0.0;
  V_ = Vec::Zero(N);
  r_ = Vec::Zero(N);
  active_.assign(N, 1);
  n_active_ = static_cast<int>(N);
  // The greedy loop always ends (each spike lowers the coding loss by 2 (V_i - T_i) > 0);
  // the cap only turns a runaway network into an error instead of a hang.
  // Default 4 N + 100: an outlier of 200 sigma on the rendezvous needs about N / 2.
  cap_ = cfg_.max_spikes_per_step > 0 ? cfg_.max_spikes_per_step : static_cast<int>(std::min<long>(4 * N + 100, 1L << 30));
  if (cfg_.dense_reference) dense_GtG_ = G_.transpose() * G_;
  Gt_ = G_.transpose();
  y_.resize(G_.rows());
  w_.resize(G_.rows());
  buffer_.resize(N);
}

void SpikeCodingNetwork::set_rates(const Vec& r) {
  r_ = r;
  y_.noalias() = G_ * r_;
}

void SpikeCodingNetwork::silence(const std::vector<int>& neurons) {
  for (int i : neurons) {
    if (active_[i]) --n_active_;
    active_[i] = 0;
  }
}

void SpikeCodingNetwork::add_drive(const Drive& d, double phi, double psi, Vec& out) {
  if (cfg_.dense_reference) {
    const Mat W = G_.transpose() * d.L * G_;  // slow weights, formed densely
    out.noalias() += phi * (G_.transpose() * d.c);
    out.noalias() += psi * (W * r_);
    if (d.L_held.size()) out.noalias() += phi * (G_.transpose() * d.L_held * G_ * r_);
  } else {
    w_.noalias() = phi * d.c;
    w_.noalias() += psi * (d.L * y_);
    if (d.L_held.size()) w_.noalias() += phi * (d.L_held * y_);
    out.noalias() += Gt_ * w_;
  }
  if (kappa_ != 0.0) out += (psi * kappa_) * r_;
}

int SpikeCodingNetwork::most_excited() const {
  int best = -1;
  double best_margin = 0.0;
  const long N = V_.size();
  for (long i = 0; i < N; ++i) {
    const double m = V_(i) - T_(i);
    if (m > best_margin && active_[i]) {
      best_margin = m;
      best = static_cast<int>(i);
    }
  }
  return best;
}

void SpikeCodingNetwork::step(const Drive& d, long step_index) {
  if (cfg_.spike_mode == SpikeMode::Impulse)
    step_impulse(d, step_index);
  else
    step_paper_code(d);
}

int SpikeCodingNetwork::fire_and_find_next(int i) {
  r_(i) += 1.0;
  y_ += G_.col(i);
  V_(i) -= reset_self_;
  if (cfg_.dense_reference)
    V_ -= dense_GtG_.col(i);
  else
    V_.noalias() -= Gt_ * G_.col(i);
  return most_excited();
}

void SpikeCodingNetwork::step_impulse(const Drive& d, long step_index) {
  const double h = dt_, lam = cfg_.lam;
  const double ea = std::exp(-a_ * h), el = std::exp(-lam * h);
  const double phi = a_ > 0 ? (1.0 - ea) / a_ : h;
  const double psi = std::abs(a_ - lam) > 1e-14 ? (el - ea) / (a_ - lam) : h * el;
  V_ *= ea;
  add_drive(d, phi, psi, V_);
  if (cfg_.voltage_noise > 0) {
    rng_.fill_normal(buffer_.data(), buffer_.size());
    V_ += (cfg_.voltage_noise * std::sqrt(h)) * buffer_;
  }
  r_ *= el;
  y_ *= el;
  spikes_.clear();
  for (int best = most_excited(), count = 0; best >= 0; ++count) {
    if (count >= cap_)
      throw SimulationDiverged("network", step_index, -1,
                               "more than max_spikes_per_step = " + std::to_string(cap_) +
                                   " spikes in one step (runaway network)");
    spikes_.push_back(best);
    best = fire_and_find_next(best);
  }
}

// step_paper_code: network_paper_code.cpp

void SpikeCodingNetwork::restore(const State& s) {
  V_ = s.V;
  r_ = s.r;
  y_ = s.y;
  spikes_ = s.spikes;
  active_ = s.active;
  n_active_ = 0;
  for (char a : active_) n_active_ += a;
  rng_.set_state(s.rng);
}

void SpikeCodingNetwork::save(ByteWriter& w) const {
  State st = save();
  st.for_each_field([&](const auto& field) { w.put(field); });
}

void SpikeCodingNetwork::load(ByteReader& r) {
  State st;
  r.get_like(st.V, V_, "network V");
  r.get_like(st.r, r_, "network r");
  r.get_like(st.y, y_, "network y");
  r.get(st.spikes);
  r.get(st.active);
  r.get_rng(st.rng, "network noise");
  const int n = size();
  if (static_cast<long>(st.spikes.size()) > std::max(cap_, n))
    throw InvalidArgument("state", "network: more spikes in one step than the cap allows");
  for (int i : st.spikes)
    if (i < 0 || i >= n) throw InvalidArgument("state", "network: spike of neuron " + std::to_string(i) + " of " + std::to_string(n));
  if (static_cast<int>(st.active.size()) != n) throw InvalidArgument("state", "network: active flags do not match N");
  for (char a : st.active)
    if (a != 0 && a != 1) throw InvalidArgument("state", "network: an active flag is neither 0 nor 1");
  restore(st);
}

}  // namespace snnctrl

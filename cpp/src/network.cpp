#include "snnctrl/network.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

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

namespace {

// A silenced neuron's threshold in the hot loop: its margin V - T is never > 0.
template <class S>
constexpr S kNeverFires = std::numeric_limits<S>::infinity();

// G (m x N) in the block layout of network_kernels.hpp, padding lanes zero.
template <class S>
AlignedVector<S> decoder_panel(const Mat& G) {
  const long N = G.cols(), m = G.rows(), L = kernels::kLanes;
  AlignedVector<S> panel(static_cast<std::size_t>((N + L - 1) / L * m * L), S(0));
  for (long k = 0; k < N; ++k)
    for (long j = 0; j < m; ++j) panel[static_cast<std::size_t>(((k / L) * m + j) * L + k % L)] = static_cast<S>(G(j, k));
  return panel;
}

long step_kernel(const kernels::KernelSet& k, const kernels::Panel<double>& p, const kernels::StepPass<double>& a) {
  return k.step_f64(p, a);
}
long step_kernel(const kernels::KernelSet& k, const kernels::Panel<float>& p, const kernels::StepPass<float>& a) {
  return k.step_f32(p, a);
}

// The fused step pass at precision S: V = V ea + G^T w [+ rate_gain r] [+ noise_gain noise], r = r el.
// (float64 with deferred spikes: their pass, the pending spikes applied first.)
template <class S>
long impulse_step_pass(const kernels::KernelSet& k, const AlignedVector<S>& panel, int m, S* V, const S* T, Vec& r,
                       const S* w, double ea, double el, double rate_gain, const double* noise, double noise_gain,
                       DeferredSpikes<S>* deferred = nullptr) {
  kernels::StepPass<S> a;
  a.V = V;
  a.r = r.data();
  a.T = T;
  a.noise = noise;
  a.w = w;
  a.decay = static_cast<S>(ea);
  a.use_rate_gain = rate_gain != 0.0;
  a.rate_gain = rate_gain;
  a.noise_gain = noise_gain;
  a.rate_decay = el;
  const kernels::Panel<S> p{panel.data(), static_cast<long>(r.size()), m};
  return deferred ? deferred->pass(k, p, a, true) : step_kernel(k, p, a);
}

}  // namespace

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
  // No growth in the loop (the paper-code step writes up to N spikes into it).
  spikes_.reserve(static_cast<std::size_t>(cfg_.spike_mode == SpikeMode::PaperCode ? N : std::min<long>(cap_, 4 * N + 100)));
  if (cfg_.dense_reference) dense_GtG_ = G_.transpose() * G_;
  // Large float64 networks stream memory every pass: there Eigen's column-major products
  // over G^T (12 column streams) ran faster than the fused panel passes (docs/notes/performance.md),
  // with the same sums in the same order, so the same bits.
  const bool panel = cfg_.spike_mode == SpikeMode::Impulse && !cfg_.dense_reference;
  deferred_ = panel && N >= deferred_min_neurons();
  column_major_ = panel && !deferred_ && cfg_.precision != Precision::Float32 && N >= column_major_min_neurons();
  if (cfg_.spike_mode == SpikeMode::PaperCode || column_major_) Gt_ = G_.transpose();
  kernels_ = &kernels::active_kernels();
  if (cfg_.spike_mode == SpikeMode::Impulse && !cfg_.dense_reference) {
    if (cfg_.precision == Precision::Float32) {
      panel32_ = decoder_panel<float>(G_);
      if (deferred_) deferred32_ = DeferredSpikes<float>(G_, T_, static_cast<float>(reset_self_));
      V32_.assign(N, 0.0f);
      w32_.resize(G_.rows());
      g32_.resize(G_.rows());
    } else if (!column_major_) {
      panel64_ = decoder_panel<double>(G_);
      if (deferred_)
        deferred64_ = DeferredSpikes<double>(G_, T_, reset_self_);
      else if (N <= gram_max_neurons())
        gram_slot_.assign(N, -1);  // gram_ itself at the first spike
    }
  }
  update_effective_thresholds();
  y_.resize(G_.rows());
  w_.resize(G_.rows());
  buffer_.resize(N);
}

void SpikeCodingNetwork::update_effective_thresholds() {
  const long N = T_.size();
  if (float32()) {
    T32_.resize(N);
    for (long i = 0; i < N; ++i) T32_[i] = active_[i] ? static_cast<float>(T_(i)) : kNeverFires<float>;
  } else {
    // The paper-code rule fires at V >= T: there +inf would still fire an infinite V, a NaN
    // never fires (the impulse loop takes margins V - T > 0, where +inf never fires).
    const double never = cfg_.spike_mode == SpikeMode::PaperCode ? std::numeric_limits<double>::quiet_NaN()
                                                                   : kNeverFires<double>;
    T_eff_.resize(N);
    for (long i = 0; i < N; ++i) T_eff_(i) = active_[i] ? T_(i) : never;
  }
}

bool SpikeCodingNetwork::spikes_pending() const {
  return deferred_ && (float32() ? deferred32_.has_pending() : deferred64_.has_pending());
}

Vec SpikeCodingNetwork::V() const {
  const long N = V_.size();
  const int m = static_cast<int>(G_.rows());
  if (spikes_pending()) {
    Vec out(N);
    if (float32()) {
      const kernels::Panel<float> p{panel32_.data(), N, m};
      for (long j = 0; j < N; ++j) out(j) = deferred32_.settled(p, V32_.data(), j);
    } else {
      const kernels::Panel<double> p{panel64_.data(), N, m};
      for (long j = 0; j < N; ++j) out(j) = deferred64_.settled(p, V_.data(), j);
    }
    return out;
  }
  if (!float32()) return V_;
  Vec out(V_.size());
  for (long i = 0; i < out.size(); ++i) out(i) = V32_[i];
  return out;
}


long SpikeCodingNetwork::first_non_finite_voltage() const {
  if (spikes_pending()) {
    if (float32() ? deferred32_.settled_finite() : deferred64_.settled_finite()) return -1;
    const Vec v = V();
    return kernels_->first_non_finite_f64(v.data(), v.size());
  }
  return float32() ? kernels_->first_non_finite_f32(V32_.data(), static_cast<long>(V32_.size()))
                   : kernels_->first_non_finite_f64(V_.data(), V_.size());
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
  update_effective_thresholds();
}

void SpikeCodingNetwork::drive_weights(const Drive& d, double phi, double psi) {
  w_.noalias() = phi * d.c;
  w_.noalias() += psi * (d.L * y_);
  if (d.L_held.size()) w_.noalias() += phi * (d.L_held * y_);
}

void SpikeCodingNetwork::add_drive(const Drive& d, double phi, double psi, Vec& out) {
  if (cfg_.dense_reference) {
    const Mat W = G_.transpose() * d.L * G_;  // slow weights, formed densely
    out.noalias() += phi * (G_.transpose() * d.c);
    out.noalias() += psi * (W * r_);
    if (d.L_held.size()) out.noalias() += phi * (G_.transpose() * d.L_held * G_ * r_);
  } else {
    drive_weights(d, phi, psi);
    add_product(Gt_, w_, out);
  }
  if (kappa_ != 0.0) out += (psi * kappa_) * r_;
}

void SpikeCodingNetwork::add_product(const Mat& A, const Vec& x, Vec& out) const {
  if (A.rows() < 2) {  // Eigen takes a dot product there
    out.noalias() += A * x;
    return;
  }
  kernels::ColumnMajorProduct p;
  p.A = A.data();
  p.rows = A.rows();
  p.cols = A.cols();
  p.x = x.data();
  p.out = out.data();
  kernels_->gemv_add(p);
}

long SpikeCodingNetwork::most_excited() const {
  long best = -1;
  double best_margin = 0.0;
  const double *V = V_.data(), *T = T_eff_.data();  // silenced: T = +inf, never above
  for (long i = 0; i < V_.size(); ++i) {
    const double m = V[i] - T[i];
    if (m > best_margin) best_margin = m, best = i;
  }
  return best;
}

void SpikeCodingNetwork::step(const Drive& d, long step_index) {
  if (cfg_.spike_mode == SpikeMode::Impulse)
    step_impulse(d, step_index);
  else
    step_paper_code(d);
}

long SpikeCodingNetwork::fire_and_find_next(long i) {
  r_(i) += 1.0;
  y_ += G_.col(i);
  if (cfg_.dense_reference || column_major_) {
    V_(i) -= reset_self_;
    if (cfg_.dense_reference)
      V_ -= dense_GtG_.col(i);
    else
      V_.noalias() -= Gt_ * G_.col(i);
    return most_excited();
  }
  const long N = V_.size(), L = kernels::kLanes;
  const int m = static_cast<int>(G_.rows());
  if (float32()) {
    if (!deferred_) V32_[i] -= static_cast<float>(reset_self_);
    for (int j = 0; j < m; ++j) g32_[j] = panel32_[static_cast<std::size_t>(((i / L) * m + j) * L + i % L)];
    if (deferred_)
      return deferred32_.fire(*kernels_, kernels::Panel<float>{panel32_.data(), N, m}, i, g32_.data(), V32_.data(),
                              T32_.data());
    kernels::SpikePass<float> a;
    a.V = V32_.data();
    a.T = T32_.data();
    a.g = g32_.data();
    return kernels_->spike_f32(kernels::Panel<float>{panel32_.data(), N, m}, a);
  }
  const kernels::Panel<double> panel{panel64_.data(), N, m};
  if (deferred_) return deferred64_.fire(*kernels_, panel, i, G_.col(i).data(), V_.data(), T_eff_.data());
  V_(i) -= reset_self_;
  if (!gram_slot_.empty()) {
    // Columns in the order of first spikes (only those are ever touched: 239 of 350 in
    // the rendezvous run), the room for all reserved once, so no column moves.
    const std::size_t n = static_cast<std::size_t>(N);
    if (gram_slot_[i] < 0) {
      if (gram_.capacity() < n * n) gram_.reserve(n * n);
      gram_slot_[i] = static_cast<long>(gram_.size());
      gram_.resize(gram_.size() + n);
      kernels_->gram_column_f64(panel, G_.col(i).data(), gram_.data() + gram_slot_[i]);
    }
    const double* col = gram_.data() + gram_slot_[i];
    kernels::GramSpikePass a;
    a.V = V_.data();
    a.T = T_eff_.data();
    a.col = col;
    a.N = N;
    return kernels_->spike_gram_f64(a);
  }
  kernels::SpikePass<double> a;
  a.V = V_.data();
  a.T = T_eff_.data();
  a.g = G_.col(i).data();
  return kernels_->spike_f64(panel, a);
}

long SpikeCodingNetwork::integrate_impulse_step(const Drive& d, double ea, double el, double phi, double psi) {
  const bool noisy = cfg_.voltage_noise > 0;
  const double noise_gain = cfg_.voltage_noise * std::sqrt(dt_);
  if (noisy) rng_.fill_normal(buffer_.data(), buffer_.size());
  if (cfg_.dense_reference || column_major_) {  // one Eigen pass per term, in the fused pass's order
    V_ *= ea;
    add_drive(d, phi, psi, V_);
    if (noisy) V_ += noise_gain * buffer_;
    r_ *= el;
    return most_excited();
  }
  drive_weights(d, phi, psi);
  const double rate_gain = psi * kappa_;
  const double* noise = noisy ? buffer_.data() : nullptr;
  const int m = static_cast<int>(G_.rows());
  if (float32()) {
    for (int j = 0; j < m; ++j) w32_[j] = static_cast<float>(w_(j));
    return impulse_step_pass(*kernels_, panel32_, m, V32_.data(), T32_.data(), r_, w32_.data(), ea, el, rate_gain,
                             noise, noise_gain, deferred_ ? &deferred32_ : nullptr);
  }
  return impulse_step_pass(*kernels_, panel64_, m, V_.data(), T_eff_.data(), r_, w_.data(), ea, el, rate_gain, noise,
                           noise_gain, deferred_ ? &deferred64_ : nullptr);
}

namespace {
std::atomic<long> g_column_major_min_neurons{65536};
}  // namespace

long column_major_min_neurons() { return g_column_major_min_neurons.load(); }
void set_column_major_min_neurons(long n) { g_column_major_min_neurons.store(n); }

namespace {
std::atomic<long> g_deferred_min_neurons{65536};
}  // namespace

long deferred_min_neurons() { return g_deferred_min_neurons.load(); }
void set_deferred_min_neurons(long n) { g_deferred_min_neurons.store(n); }

namespace {
std::atomic<long> g_gram_max_neurons{1024};
}  // namespace

long gram_max_neurons() { return g_gram_max_neurons.load(); }
void set_gram_max_neurons(long n) { g_gram_max_neurons.store(n); }

void SpikeCodingNetwork::step_impulse(const Drive& d, long step_index) {
  const double h = dt_, lam = cfg_.lam;
  const double ea = std::exp(-a_ * h), el = std::exp(-lam * h);
  const double phi = a_ > 0 ? (1.0 - ea) / a_ : h;
  const double psi = std::abs(a_ - lam) > 1e-14 ? (el - ea) / (a_ - lam) : h * el;
  long best = integrate_impulse_step(d, ea, el, phi, psi);
  y_ *= el;
  spikes_.clear();
  for (int count = 0; best >= 0; ++count) {
    if (count >= cap_)
      throw SimulationDiverged("network", step_index, -1,
                               "more than max_spikes_per_step = " + std::to_string(cap_) +
                                   " spikes in one step (runaway network)");
    spikes_.push_back(static_cast<int>(best));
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
  deferred64_.forget();  // s.V is settled
  deferred32_.forget();
  if (float32())
    for (long i = 0; i < V_.size(); ++i) V32_[i] = static_cast<float>(V_(i));  // exact: saved from floats
  update_effective_thresholds();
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

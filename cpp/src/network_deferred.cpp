// Deferred spikes (network_deferred.hpp). Compiled with -ffp-contract=off (CMakeLists.txt):
// settled() must round as the kernels' lanes do.
#include "snnctrl/network_deferred.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

namespace snnctrl {

namespace {
constexpr int kMaxPending = 64;   // then a flush: the slack grows with every pending spike
constexpr long kMaxListed = 1024;  // survivors of a bound search evaluated exactly
constexpr double kUsableVoltage = 1e30;  // float margins and slacks stay finite below it

float rounded_up(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) < x) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}
}  // namespace

template <class S>
DeferredSpikes<S>::DeferredSpikes(const Mat& G, const Vec& T, S reset)
    : m_(static_cast<int>(G.rows())), N_(G.cols()), reset_(reset) {
  const long L = kernels::kLanes, bytes = kernels::bound_block_bytes(m_), blocks = (N_ + L - 1) / L;
  bound_.assign(static_cast<std::size_t>(blocks * bytes), 0);
  g_max_ = G.size() ? G.cwiseAbs().maxCoeff() : 0.0;
  for (long k = 0; k < T.size(); ++k)
    if (std::isfinite(T(k))) t_max_ = std::max(t_max_, std::abs(T(k)));
  possible_ = g_max_ <= 1e12 && t_max_ <= 1e30;
  for (long b = 0; b < blocks; ++b) {
    unsigned char* base = bound_.data() + b * bytes;
    float margins[kernels::kLanes], scales[kernels::kLanes] = {};
    std::int8_t* q = reinterpret_cast<std::int8_t*>(base + kernels::kBoundHead);
    for (long l = 0; l < L; ++l) {
      margins[l] = -std::numeric_limits<float>::infinity();  // padding lanes stay so
      const long k = b * L + l;
      if (k >= N_) continue;
      // The scale rounded up, so |G_jk| / scale <= 127 and every code fits an int8.
      const float s = rounded_up(G.col(k).cwiseAbs().maxCoeff() / 127.0);
      scales[l] = s;
      if (s == 0) continue;  // a zero column: codes 0
      // Rounded half away from zero, without branches or libm calls (12 N of them at
      // set-up; a branch on the sign mispredicted half the time); |G_jk / s - q_jk| <=
      // 0.5 + 127 2^-52 with the reciprocal's rounding.
      const double inv = 1.0 / s;
      for (int j = 0; j < m_; ++j) {
        double x = G(j, k) * inv;
        x = x < -127.0 ? -127.0 : x;
        x = x > 127.0 ? 127.0 : x;
        q[j * L + l] = static_cast<std::int8_t>(x + std::copysign(0.5, x));
      }
    }
    std::memcpy(base, margins, sizeof margins);
    std::memcpy(base + sizeof margins, scales, sizeof scales);
  }
  pending_.reserve(static_cast<std::size_t>(kMaxPending + 1) * m_);
  pending_neuron_.reserve(kMaxPending + 1);
  sum_ = Vec::Zero(m_);
  sum32_.resize(m_);
  listed_.resize(kMaxListed);
  upper_.resize(kMaxListed);
}

template <class S>
long DeferredSpikes<S>::pass(const kernels::KernelSet& k, const kernels::Panel<S>& panel, const kernels::StepPass<S>& a,
                             bool with_step) {
  kernels::DeferredPass<S> d;
  d.step = a;
  d.with_step = with_step;
  d.pending = pending_.data();
  d.pending_neuron = pending_neuron_.data();
  d.p = static_cast<int>(pending_neuron_.size());
  d.reset = reset_;
  d.bound = bound_.data();
  bool nan = false;
  d.abs_max = &abs_max_;
  d.any_nan = &nan;
  long best;
  if constexpr (std::is_same_v<S, double>)
    best = k.deferred_f64(panel, d);
  else
    best = k.deferred_f32(panel, d);
  forget();
  usable_ = possible_ && !nan && abs_max_ <= kUsableVoltage;
  return best;
}

template <class S>
long DeferredSpikes<S>::flush(const kernels::KernelSet& k, const kernels::Panel<S>& panel, S* V, const S* T) {
  kernels::StepPass<S> a;
  a.V = V;
  a.T = T;
  return pass(k, panel, a, false);
}

template <class S>
void DeferredSpikes<S>::forget() {
  pending_.clear();
  pending_neuron_.clear();
  sum_.setZero();
  l1_ = 0;
}

template <class S>
S DeferredSpikes<S>::settled(const kernels::Panel<S>& panel, const S* V, long j) const {
  constexpr long L = kernels::kLanes;
  const S* g = panel.data + (j / L) * m_ * L + j % L;  // row r at g[r L]
  S v = V[j];
  for (std::size_t t = 0; t < pending_neuron_.size(); ++t) {
    if (pending_neuron_[t] == j) v = v - reset_;
    const S* col = pending_.data() + t * static_cast<std::size_t>(m_);
    S c = 0;
    for (int r = 0; r < m_; ++r) c = c + g[r * L] * col[r];
    v = v - c;
  }
  return v;
}

template <class S>
bool DeferredSpikes<S>::settled_finite() const {
  // |settled V_k| <= |V_k| + p |reset| + (1 + (m + 1) u) max|G| sum_t |g_t|_1 (u of S).
  const double p = static_cast<double>(pending_neuron_.size());
  return usable_ && abs_max_ + p * std::abs(static_cast<double>(reset_)) + 1.01 * g_max_ * l1_ <
                        0.01 * std::numeric_limits<S>::max();
}

template <class S>
long DeferredSpikes<S>::fire(const kernels::KernelSet& k, const kernels::Panel<S>& panel, long i, const S* g, S* V,
                             const S* T) {
  pending_neuron_.push_back(i);
  pending_.insert(pending_.end(), g, g + m_);
  if (!usable_ || pending_neuron_.size() > static_cast<std::size_t>(kMaxPending)) return flush(k, panel, V, T);
  double sigma = 0;
  for (int r = 0; r < m_; ++r) {
    sum_(r) = sum_(r) + g[r];
    l1_ += std::abs(static_cast<double>(g[r]));
    sum32_[r] = static_cast<float>(sum_(r));
    sigma += std::abs(static_cast<double>(sum32_[r]));
  }
  // The slack (network_kernels.hpp, BoundSearch), in units of each neuron's scale s_k:
  // codes within s_k / 2 of G (0.5 sigma); the float dot product, the float sum of the
  // columns and, in float32 mode, the panel's rounding of G ((m + 5) 2^-24 relative, times
  // the codes' 127); the rounding of the exact sums and subtractions in S ((2 p + 20) u,
  // u = 2^-53 or 2^-24, of sum_t |g_t|_1, times 127 as max|G_k| <= 127 s_k). rel_slack:
  // the float margins, the bound's own float operations and the exact path's rounding of
  // V; abs_slack: the pending resets (which the codes ignore) and the rounding of the
  // thresholds.
  const double f = 0x1p-24, u = std::numeric_limits<S>::epsilon() / 2, p = static_cast<double>(pending_neuron_.size());
  kernels::BoundSearch b;
  b.bound = bound_.data();
  b.N = N_;
  b.m = m_;
  b.s = sum32_.data();
  b.scale_slack = rounded_up((0.5001 * sigma + 127.0 * ((m_ + 5) * f * sigma + (2 * p + 20) * u * l1_)) * (1 + 8 * f));
  b.rel_slack = rounded_up(8 * f + 2 * (p + 2) * u);
  b.abs_slack = rounded_up((p * std::abs(static_cast<double>(reset_)) + 4 * (p + 2) * u * t_max_) * (1 + 8 * f) + 1e-37);
  b.listed = listed_.data();
  b.upper = upper_.data();
  b.cap = kMaxListed;
  if (!k.bound_search(b)) return flush(k, panel, V, T);
  long best = -1;
  S best_margin = 0;
  for (long c = 0; c < b.count; ++c) {
    const long j = listed_[c];
    const S margin = settled(panel, V, j) - T[j];
    if (margin > best_margin || (margin == best_margin && best >= 0 && j < best)) best_margin = margin, best = j;
  }
  return best;
}

template class DeferredSpikes<double>;
template class DeferredSpikes<float>;

}  // namespace snnctrl

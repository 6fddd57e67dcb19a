#include "snnctrl/network_lazy.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "snnctrl/network_kernels.hpp"

namespace snnctrl {

namespace {
constexpr long kBlock = kernels::kLanes;
std::atomic<long> g_min_neurons{8192};
}  // namespace

long lazy_greedy_min_neurons() { return g_min_neurons.load(); }
void set_lazy_greedy_min_neurons(long n) { g_min_neurons.store(n); }

namespace {
void (*deferred_kernel(const kernels::KernelSet& k, double*))(const kernels::DeferredSpikes<double>&) {
  return k.deferred_f64;
}
void (*deferred_kernel(const kernels::KernelSet& k, float*))(const kernels::DeferredSpikes<float>&) {
  return k.deferred_f32;
}
}  // namespace

template <class S>
void LazyGreedy<S>::init(const kernels::KernelSet& k, const S* panel, long N, int m, int max_spikes) {
  deferred_ = deferred_kernel(k, static_cast<S*>(nullptr));
  panel_ = panel;
  N_ = N;
  m_ = m;
  blocks_ = (N + kBlock - 1) / kBlock;
  block_max_.assign(blocks_, S(0));
  applied_.assign(blocks_, 0);
  col_norm_max_.assign(blocks_, 0.0);
  t_abs_max_.assign(blocks_, 0.0);
  capacity_ = max_spikes;
  columns_.assign(static_cast<std::size_t>(max_spikes) * m, S(0));
  norm_prefix_.assign(max_spikes + 1, 0.0);
  candidates_.reserve(blocks_);
  for (long b = 0; b < blocks_; ++b) {
    const S* blk = panel + b * m * kBlock;
    double mx = 0;
    for (long l = 0; l < kBlock; ++l) {
      double s = 0;
      for (int j = 0; j < m; ++j) s += static_cast<double>(blk[j * kBlock + l]) * static_cast<double>(blk[j * kBlock + l]);
      mx = std::max(mx, std::sqrt(s));
    }
    col_norm_max_[b] = mx;
  }
}

template <class S>
void LazyGreedy<S>::set_thresholds(const S* T) {
  for (long b = 0; b < blocks_; ++b) {
    double mx = 0;
    for (long k = b * kBlock; k < std::min(N_, (b + 1) * kBlock); ++k)
      if (std::isfinite(T[k])) mx = std::max(mx, std::abs(static_cast<double>(T[k])));
    t_abs_max_[b] = mx;
  }
}

template <class S>
S LazyGreedy<S>::block_max(long b, const S* V, const S* T) const {
  S mx = -std::numeric_limits<S>::infinity();  // NaN margins never fire (as in the kernels)
  for (long k = b * kBlock; k < std::min(N_, (b + 1) * kBlock); ++k) {
    const S margin = V[k] - T[k];
    if (margin > mx) mx = margin;
  }
  return mx;
}

template <class S>
void LazyGreedy<S>::begin_step(const S* V, const S* T) {
  p_ = 0;
  gave_up_ = false;
  searched_ = 0;
  for (long b = 0; b < blocks_; ++b) {
    block_max_[b] = block_max(b, V, T);
    applied_[b] = 0;
  }
}

// The spikes recorded since the block was last up to date, by the kernels of the
// network's instruction-set level (network_kernels.hpp: the spike pass's per-lane order).
template <class S>
void LazyGreedy<S>::catch_up(long b, S* V) {
  if (applied_[b] == p_) return;
  kernels::DeferredSpikes<S> d;
  d.block = panel_ + b * m_ * kBlock;
  d.columns = columns_.data();
  d.V = V + b * kBlock;
  d.m = m_;
  d.q0 = applied_[b];
  d.q1 = p_;
  d.lanes = std::min(N_ - b * kBlock, kBlock);
  deferred_(d);
  applied_[b] = p_;
}

// Upper bound on any margin of block b now. Rounding slack: every update's sum of m
// products and each subtraction round within a few eps of |V| + |c| <= |margin| + |T| + |c|.
template <class S>
double LazyGreedy<S>::bound(long b) const {
  const double mx = static_cast<double>(block_max_[b]);
  if (mx == -std::numeric_limits<double>::infinity()) return mx;  // every neuron silenced
  const double change = col_norm_max_[b] * (norm_prefix_[p_] - norm_prefix_[applied_[b]]);
  const double eps = std::numeric_limits<S>::epsilon();
  const double slack = 4.0 * (p_ + m_ + 2) * eps * (std::abs(mx) + t_abs_max_[b] + col_norm_max_[b] * norm_prefix_[p_]);
  return mx + change * (1.0 + 4.0 * (m_ + 2) * eps) + slack;
}

template <class S>
long LazyGreedy<S>::fire_and_find_next(long i, const S* g, S* V, const S* T) {
  const long bi = i / kBlock;
  std::copy(g, g + m_, columns_.begin() + static_cast<std::size_t>(p_) * m_);
  double norm = 0;
  for (int j = 0; j < m_; ++j) norm += static_cast<double>(g[j]) * static_cast<double>(g[j]);
  norm_prefix_[p_ + 1] = norm_prefix_[p_] + std::sqrt(norm);
  ++p_;
  catch_up(bi, V);  // the spiking neuron's block first: its own reset is already in V[i]
  block_max_[bi] = block_max(bi, V, T);
  // Candidates: every block whose bound is positive; the largest bound is searched first,
  // then every other candidate whose bound reaches the best exact margin found.
  candidates_.clear();
  long top = -1;
  double top_bound = 0;
  for (long b = 0; b < blocks_; ++b) {
    const double u = bound(b);
    if (u > 0) {
      candidates_.push_back(b);
      if (u > top_bound) top_bound = u, top = b;
    }
  }
  S best = 0;
  long at = -1;
  auto search = [&](long b) {
    catch_up(b, V);
    for (long k = b * kBlock; k < std::min(N_, (b + 1) * kBlock); ++k) {
      const S margin = V[k] - T[k];
      if (margin > best || (margin == best && best > 0 && k < at)) best = margin, at = k;
    }
    block_max_[b] = block_max(b, V, T);
    ++searched_;
  };
  if (top >= 0) search(top);
  for (long b : candidates_)
    if (b != top && bound(b) >= static_cast<double>(best)) search(b);
  if (searched_ > blocks_ / 4 || p_ == capacity_) gave_up_ = true;
  return at;
}

template <class S>
void LazyGreedy<S>::finish_step(S* V) {
  if (p_ > 0)
    for (long b = 0; b < blocks_; ++b)
      if (applied_[b] < p_) catch_up(b, V);
  p_ = 0;
}

template class LazyGreedy<double>;
template class LazyGreedy<float>;

}  // namespace snnctrl

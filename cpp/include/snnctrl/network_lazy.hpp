// Exact greedy resolution with deferred spike updates, for large networks.
//
// The eager rule takes every spike's column off every voltage (one pass over the 12 x N
// decoder panel per spike) and then finds the next arg-max. Here a spike is only recorded;
// the next arg-max is found among the blocks of kernels::kLanes neurons that can hold it:
// a block whose largest margin (V - T) when it was last brought up to date, plus the
// largest possible change since (Cauchy-Schwarz: |G_k . g| <= |G_k| |g|, with rounding
// slack), does not reach the best exact margin found cannot contain the arg-max. Only the
// blocks that can are brought up to date and searched exactly. At the end of the step the
// remaining blocks are brought up to date: every voltage goes through the same IEEE
// operations in the same order as with the eager passes (per spike, in spike order:
// c = sum_j G_jk g_j from 0 in row order, V = V - c), so the result is bit for bit the
// eager one; only the memory traffic changes (about 2 passes a step instead of 1 + spikes).
#pragma once
#include <vector>

#include "snnctrl/network_kernels.hpp"

namespace snnctrl {

template <class S>
class LazyGreedy {
 public:
  // k: the network's kernels; panel: their block layout (network_kernels.hpp), N neurons, m rows; at most
  // max_spikes spikes a step are deferred (then the caller goes on with eager passes).
  void init(const kernels::KernelSet& k, const S* panel, long N, int m, int max_spikes);
  // Thresholds changed (silencing): the per-block threshold magnitudes are recomputed.
  void set_thresholds(const S* T);
  // After the step's drive pass, which left every voltage exact: per-block maxima.
  void begin_step(const S* V, const S* T);
  // Records neuron i's spike (its block is up to date; the caller has applied its own
  // reset to V[i]) with column g (m values); returns the next neuron to fire or -1.
  long fire_and_find_next(long i, const S* g, S* V, const S* T);
  // Brings every block up to date (end of the step). Afterwards V is the eager result.
  void finish_step(S* V);
  // Spikes of this step recorded so far (for the caller's fallback decision).
  int pending() const { return p_; }
  // True once searching costs more than the eager passes would (too many blocks searched)
  // or max_spikes are deferred: the caller then calls finish_step and goes on eagerly.
  bool gave_up() const { return gave_up_; }

 private:
  void catch_up(long b, S* V);
  S block_max(long b, const S* V, const S* T) const;
  double bound(long b) const;

  void (*deferred_)(const kernels::DeferredSpikes<S>&) = nullptr;  // the level's catch-up kernel
  const S* panel_ = nullptr;
  long N_ = 0, blocks_ = 0;
  int m_ = 0, p_ = 0, capacity_ = 0;
  bool gave_up_ = false;
  long searched_ = 0;                 // blocks brought up to date and searched this step
  std::vector<S> block_max_;          // largest margin of each block when it was last up to date
  std::vector<int> applied_;          // spikes of this step applied to each block
  std::vector<double> col_norm_max_;  // largest |G_k| in each block
  std::vector<double> t_abs_max_;     // largest finite |T_k| in each block
  std::vector<S> columns_;            // the step's spike columns, m each, in spike order
  std::vector<double> norm_prefix_;   // sums of |g| of the first q spike columns
  std::vector<long> candidates_;      // scratch: blocks to search
};

extern template class LazyGreedy<double>;
extern template class LazyGreedy<float>;

// Networks built from now on with at least this many neurons (impulse mode, not the dense
// reference) use LazyGreedy; below, a pass is cheap and stays in cache and the
// bookkeeping would cost more than it saves. Default 8192; tests and benchmarks move it
// (the results do not depend on it).
long lazy_greedy_min_neurons();
void set_lazy_greedy_min_neurons(long n);
// Spikes a step that LazyGreedy defers at most (its column buffer).
constexpr int kLazyGreedyMaxDeferred = 1024;

}  // namespace snnctrl

// Deferred spikes: the spike rule of large impulse networks, in either precision S of the
// voltages (network.cpp, deferred_min_neurons). Exact greedy resolution needs, after each
// spike, the neuron with the largest margin V - T > 0 once that spike's column is off
// every voltage. The eager rule takes the column off all N voltages (a pass over the
// 12 x N decoder) per spike.
// Here a spike only joins the step's pending list; the next spiker is found from a bound
// panel of 20 bytes a neuron (int8 codes of the decoder, a scale and the float margin) with
// a rigorous slack, and only the few neurons that bound cannot rule out are evaluated
// exactly. The next pass over the decoder (the next step's, or a flush) applies the
// pending spikes with the eager pass's very operations, so every voltage, spike and
// output keeps its bits (docs/notes/performance.md, "Deferred spikes").
#pragma once
#include <cstdint>
#include <vector>

#include "snnctrl/aligned_vector.hpp"
#include "snnctrl/network_kernels.hpp"
#include "snnctrl/types.hpp"

namespace snnctrl {

template <class S>
class DeferredSpikes {
 public:
  DeferredSpikes() = default;
  // G: the m x N decoder (the codes are made from it); T: thresholds; reset: the spiker's
  // own reset (mu lambda^2 or 0), as the eager passes apply it (in S).
  DeferredSpikes(const Mat& G, const Vec& T, S reset);

  // A pass over the panel: the pending spikes applied, then the step's terms (with_step),
  // margins refreshed; returns the most excited neuron or -1, as the step pass does.
  long pass(const kernels::KernelSet& k, const kernels::Panel<S>& panel, const kernels::StepPass<S>& a, bool with_step);
  // Records a spike of neuron i (g: its column in S, as the eager pass takes it off) and
  // returns the next most excited neuron or -1: the bound search and exact margins of its
  // survivors, or a flush pass when the bound cannot be used (a NaN or huge voltage, too
  // many pending spikes, too many survivors).
  long fire(const kernels::KernelSet& k, const kernels::Panel<S>& panel, long i, const S* g, S* V, const S* T);

  bool has_pending() const { return !pending_neuron_.empty(); }
  // Neuron j's voltage with the pending spikes applied (the passes' operations, in scalars,
  // on the panel's weights).
  S settled(const kernels::Panel<S>& panel, const S* V, long j) const;
  // True when every settled voltage is certainly finite (checked from the last pass's
  // largest |V| and the pending spikes' sizes; no pass over V).
  bool settled_finite() const;
  // Drops the pending spikes (the voltages were restored from a saved state).
  void forget();

 private:
  long flush(const kernels::KernelSet& k, const kernels::Panel<S>& panel, S* V, const S* T);

  int m_ = 0;
  long N_ = 0;
  S reset_ = 0;
  double g_max_ = 0, t_max_ = 0;
  bool possible_ = false;  // decoder and thresholds small enough for float bounds
  AlignedVector<unsigned char> bound_;
  AlignedVector<S> pending_;                  // columns of the pending spikes, m each
  std::vector<std::int64_t> pending_neuron_;  // their neurons, in spike order
  Vec sum_;                                   // the pending columns' sum
  double l1_ = 0;                             // sum of the pending columns' 1-norms
  AlignedVector<float> sum32_;
  std::vector<long> listed_;
  AlignedVector<float> upper_;
  double abs_max_ = 0;  // of the voltages after the last pass
  bool usable_ = false;  // the last pass left no NaN and no |V| above 1e30
};

}  // namespace snnctrl

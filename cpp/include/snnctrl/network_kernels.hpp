// The impulse-mode hot loop of the spike coding network as two fused passes over the
// decoder panel, compiled once per instruction-set level and chosen at run time.
//
// Panel layout: neurons in blocks of kLanes; block b stores, row after row of G (m x N),
// the kLanes weights of its neurons contiguously: data[(b m + j) kLanes + l] = G(j, b kLanes + l).
// A pass reads the panel strictly front to back (one stream, what the prefetchers like),
// and a block row is 8 AVX2 vectors of doubles: independent add chains. Padding lanes
// hold zero weights.
//
// Reproducibility: every lane does the same IEEE operations in the same order at every
// level (no FMA contraction, sums from 0 in row order j = 0..m-1, as Eigen's GEMV does),
// so results are bit-identical across levels. The argmax returns the smallest index of
// the largest margin V - T > 0 (silenced neurons carry T = +inf), or -1.
#pragma once
#include <cstdint>

namespace snnctrl {
namespace kernels {

constexpr int kLanes = 32;

template <class S>
struct Panel {
  const S* data = nullptr;  // blocks(N) * m * kLanes values
  long N = 0;
  int m = 0;
};

// One step's fused pass, per neuron k in this order:
//   V = V * decay;  V = V + sum_j G_jk w_j;  [V = V + S(rate_gain r_k)];  [V = V + S(noise_gain noise_k)];
//   r_k = r_k * rate_decay;  margin = V - T.
// The bracketed terms only when use_rate_gain / noise != nullptr.
template <class S>
struct StepPass {
  S* V = nullptr;
  double* r = nullptr;
  const S* T = nullptr;
  const double* noise = nullptr;
  const S* w = nullptr;  // m
  S decay = 1;
  double rate_gain = 0, noise_gain = 0, rate_decay = 1;
  bool use_rate_gain = false;
};

// One spike's fused pass: V_k = V_k - sum_j G_jk g_j for every k, then the argmax.
template <class S>
struct SpikePass {
  S* V = nullptr;
  const S* T = nullptr;
  const S* g = nullptr;  // m: the spiking neuron's column
};

struct KernelSet {
  const char* name;
  long (*step_f64)(const Panel<double>&, const StepPass<double>&);
  long (*spike_f64)(const Panel<double>&, const SpikePass<double>&);
  long (*step_f32)(const Panel<float>&, const StepPass<float>&);
  long (*spike_f32)(const Panel<float>&, const SpikePass<float>&);
};

// The level networks built from now on use: the best the CPU supports, or SNNCTRL_ISA
// (read once) if set.
const KernelSet& active_kernels();

}  // namespace kernels
}  // namespace snnctrl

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

// The RK4 passes of the paper-code step (network_paper_code.cpp), per neuron i:
//   c = drive_i  [c = (c - gts_i) - reset_self s_i];  f(v, xi) = h ((-lam v + c) [+ sigma xi_i]);
//   k1 = f(V_i, xi1), k2 = f(V_i + 0.5 k1, xi2), k3 = f(V_i + 0.5 k2, xi3), k4 = f(V_i + k3, xi4);
//   V_i = V_i + (((k1 + 2 k2) + 2 k3) + k4) / 6.
// The bracketed terms only when gts / xi != nullptr (xi: the four stages' N normals in a row).
// one_draw: the stages without the noise term, then V_i = V_i + one_draw_gain xi_i with xi
// N normals (the four stage terms are linear in their draws, so one draw of their summed
// variance gives V_i the same law: network_paper_code.cpp).
struct PaperVoltagePass {
  double* V = nullptr;
  const double* drive = nullptr;
  const double* gts = nullptr;  // G^T G s, with s the 0/1 spikes of the last step
  const double* s = nullptr;
  const double* xi = nullptr;
  long N = 0;
  double h = 0, lam = 0, sigma = 0, reset_self = 0;
  bool one_draw = false;
  double one_draw_gain = 0;
};
// The threshold check and the rates, in one pass: s_i = 1 where V_i >= T_i (never for a
// NaN T_i), else 0 (written to s, the indices of the s_i = 1 to spikes in increasing
// order, their number returned); then r_i' = -lam r_i + s_i by RK4: q(x) = h (-lam x +
// s_i), stages as above.
struct PaperRatePass {
  double* r = nullptr;
  double* s = nullptr;
  const double* V = nullptr;
  const double* T = nullptr;  // NaN for a neuron that must not fire (silenced)
  int* spikes = nullptr;      // room for N
  long N = 0;
  double h = 0, lam = 0;
};

// out = out + alpha (A x) for a column-major rows x cols matrix A (rows >= 2), summed as
// Eigen 3.4's matrix-vector kernel does (GeneralMatrixVector.h), so bit-identical to
// out.noalias() += alpha * A * x: the columns in blocks (all of them below 128 columns,
// else 16, or 4 when a column exceeds 32000 bytes); per block and row, c = 0,
// c = c + A(i, j) x_j in ascending j, then out_i = out_i + c alpha.
struct ColumnMajorProduct {
  const double* A = nullptr;
  long rows = 0, cols = 0;
  const double* x = nullptr;
  double alpha = 1;
  double* out = nullptr;
};

// out = G^T x for a column-major m x N matrix G given as Gt (G^T, N x m column-major:
// row j of G is contiguous), summed as Eigen 3.4's row-major matrix-vector kernel with
// packets of two doubles (SSE2, NEON) sums `out.noalias() = G.transpose() * x`: per
// output i, c_e = 0 and c_o = 0, c_e = G(j, i) x_j + c_e over even j and c_o likewise
// over odd j in ascending order (pairs only), then c = c_e + c_o, c = c + G(j, i) x_j for
// an odd m's last j, and out_i = 0 + c.
struct TransposedProduct {
  const double* Gt = nullptr;
  long N = 0, m = 0;
  const double* x = nullptr;
  double* out = nullptr;
};

// Gram columns (small float64 networks, network.cpp): gram_column_f64 writes
// out_k = sum_j G_jk g_j for every neuron k, each sum the spike pass's (from 0, rows in
// order), so it is the very value a spike pass subtracts from V_k; spike_gram_f64 then
// does that spike pass from the stored column: V_k = V_k - col_k and the arg-max, the same
// bits as spike_f64 at a tenth of the arithmetic.
struct GramSpikePass {
  double* V = nullptr;
  const double* T = nullptr;
  const double* col = nullptr;  // N: the spiking neuron's Gram column
  long N = 0;
};

// Deferred spikes (large networks, network_deferred.cpp). A spike is not taken off
// the voltages at once: the columns of a step's spikes wait as `pending` and the next pass
// over the panel applies them, per lane in spike order exactly as the eager spike passes
// would (V_k = V_k - reset [k the spiking neuron only], V_k = V_k - sum_j G_jk g_j), so the
// same bits. Between passes the next spiker is found by bound_search over the bound panel.
//
// Bound panel: per block of kLanes neurons, kBoundHead floats of margins (V - T as float,
// written by every deferred pass), kLanes floats of scales s_k and m x kLanes int8 codes
// q_jk, row after row, with |G_jk - s_k q_jk| <= s_k / 2 (rounding).
constexpr int kBoundHead = 2 * kLanes * 4;  // bytes: the margins and the scales
inline long bound_block_bytes(int m) { return kBoundHead + static_cast<long>(m) * kLanes; }

// One deferred pass at precision S: the pending spikes applied, then (with_step) the step's
// terms as in StepPass; margins written to the bound panel; returns the arg-max as the step pass does.
// abs_max gets the largest |V| after the pass, any_nan whether some V is NaN.
template <class S>
struct DeferredPass {
  StepPass<S> step;  // only V, r, T, noise and the terms when with_step; V and T always
  bool with_step = false;
  const S* pending = nullptr;                    // p columns of m values, in spike order
  const std::int64_t* pending_neuron = nullptr;  // p
  int p = 0;
  S reset = 0;
  unsigned char* bound = nullptr;
  double* abs_max = nullptr;
  bool* any_nan = nullptr;
};

// Every neuron whose margin after the pending spikes may be the largest one > 0, from the
// bound panel alone: with A_k = s_k (q_k . s) in float (s: the pending columns' sum, as
// float), slack S_k = s_k scale_slack + rel_slack (|M_k| + |A_k|) + abs_slack chosen by
// the caller so that |exact margin - (M_k - A_k)| <= S_k, neuron k is listed when
// U_k = M_k - A_k + S_k > 0 and U_k >= tau, tau the largest lower bound M - A - S seen so
// far (from 0). Every neuron not listed is then strictly below the largest exact margin
// among the listed ones, or not above threshold. Returns false when more than cap neurons
// stay listed (the caller then applies the pending spikes eagerly).
struct BoundSearch {
  const unsigned char* bound = nullptr;
  long N = 0;
  int m = 0;
  const float* s = nullptr;  // m
  float scale_slack = 0, rel_slack = 0, abs_slack = 0;
  long* listed = nullptr;   // cap entries
  float* upper = nullptr;   // cap entries: U of each listed neuron
  long cap = 0;
  long count = 0;  // out
};

// first_non_finite: the index of the first inf or NaN of v[0 .. n-1], or -1 (the per-step
// divergence check, network.cpp).
struct KernelSet {
  const char* name;
  void (*paper_voltages)(const PaperVoltagePass&);
  long (*paper_fire_rates)(const PaperRatePass&);
  void (*gemv_add)(const ColumnMajorProduct&);
  void (*transposed_gemv)(const TransposedProduct&);
  long (*step_f64)(const Panel<double>&, const StepPass<double>&);
  long (*spike_f64)(const Panel<double>&, const SpikePass<double>&);
  long (*step_f32)(const Panel<float>&, const StepPass<float>&);
  long (*spike_f32)(const Panel<float>&, const SpikePass<float>&);
  void (*gram_column_f64)(const Panel<double>&, const double* g, double* out);
  long (*spike_gram_f64)(const GramSpikePass&);
  long (*deferred_f64)(const Panel<double>&, const DeferredPass<double>&);
  long (*deferred_f32)(const Panel<float>&, const DeferredPass<float>&);
  bool (*bound_search)(BoundSearch&);
  long (*first_non_finite_f64)(const double* v, long n);
  long (*first_non_finite_f32)(const float* v, long n);
};

// The level networks built from now on use: the best the CPU supports, or SNNCTRL_ISA
// (read once) if set.
const KernelSet& active_kernels();

}  // namespace kernels
}  // namespace snnctrl

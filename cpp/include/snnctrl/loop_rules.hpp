// Rules of the closed loop: when the true state and the estimator count as diverged
// (applied by the stepping plant and controller, stepping.cpp, which every entry point
// wraps), what share of the neurons was active (the records of simulate and the FMU),
// and the one memory estimate every entry point checks before it allocates.
#pragma once
#include <string>
#include <vector>

#include "snnctrl/controllers.hpp"
#include "snnctrl/scenario.hpp"

namespace snnctrl {

// |x_i| beyond this bound counts as diverged: divergence_limit * max(1, max_i |x0_i|).
double divergence_bound(const Scenario& s);

// Why the true-state element `xi` counts as diverged under `bound`, or null when it
// does not ("true state is not finite", "|x| exceeds divergence_limit").
const char* state_divergence(double xi, double bound);

// Why the estimator counts as diverged: the measurement z, the estimate, the diagonal
// of its covariance or (spiking methods) a neuron's voltage is not finite, or a variance
// is negative; null when none is, else *index is the element. Every method, engine and
// FMU alike.
const char* estimator_divergence(const Controller& c, const Vec& z, long* index);
// The same with c.estimate() and c.covariance_diagonal() at hand (the engine records them).
const char* estimator_divergence(const Controller& c, const Vec& z, const Vec& xhat, const Vec& p_diag, long* index);

// The one memory estimate of the core, in bytes, by what holds it: simulate's records
// (the time series), the scenario's reference (nx x (steps + 1), 0 when it has none) and
// a spiking controller's network (0 without one: N is then unused). Spike events come
// on top. Every entry point that allocates per step or per neuron checks its part
// against the machine's memory before allocating.
struct MemoryEstimate {
  double records = 0, reference = 0, network = 0;
};
MemoryEstimate memory_estimate(const Scenario& s);
// The reference part alone, for the loader before the reference exists.
double reference_memory_bytes(long nx, long steps);
// What a recorded run of `s` needs: records, the reference (counted as if it had one,
// as in the estimate simulate has always used) and the network.
double run_memory_bytes(const Scenario& s);
// Throws InvalidArgument(parameter, "<what> needs at least X GB of memory (...) ...;
// <advice>") when `need` bytes exceed this machine's physical memory (no limit where it
// is unknown).
void check_memory(double need, const std::string& parameter, const std::string& what, const Scenario& s,
                  const char* advice);
// check_memory of run_memory_bytes(s): InvalidArgument("simulation", "the run needs ...").
void check_run_memory(const Scenario& s);

// Number of distinct neurons among `fired` (neuron indices, repeats allowed).
int distinct_neurons(const std::vector<int>& fired);
// Share of the `n_neurons` neurons that fired at least once: distinct / n_neurons.
double active_fraction(int distinct, int n_neurons);

}  // namespace snnctrl

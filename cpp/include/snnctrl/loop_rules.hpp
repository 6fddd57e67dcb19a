// Two rules of the closed loop that more than one driver of the core applies: when the
// true state counts as diverged, and what share of the neurons was active. The engine
// (closed_loop.cpp) and the FMU adapters (fmu/src) must agree on them to the last bit.
#pragma once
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

// Memory a recorded run of `s` needs at least (the time series, the network's
// matrices; spike events come on top), in bytes.
double run_memory_bytes(const Scenario& s);
// Throws InvalidArgument("simulation", ...) with the estimate when a recorded run of
// `s` cannot fit into this machine's physical memory (no limit where it is unknown).
void check_run_memory(const Scenario& s);

// Number of distinct neurons among `fired` (neuron indices, repeats allowed).
int distinct_neurons(const std::vector<int>& fired);
// Share of the `n_neurons` neurons that fired at least once: distinct / n_neurons.
double active_fraction(int distinct, int n_neurons);

}  // namespace snnctrl

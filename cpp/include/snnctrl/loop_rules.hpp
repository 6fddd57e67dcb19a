// Two rules of the closed loop that more than one driver of the core applies: when the
// true state counts as diverged, and what share of the neurons was active. The engine
// (closed_loop.cpp) and the FMU adapters (fmu/src) must agree on them to the last bit.
#pragma once
#include <vector>

#include "snnctrl/scenario.hpp"

namespace snnctrl {

// |x_i| beyond this bound counts as diverged: divergence_limit * max(1, max_i |x0_i|).
double divergence_bound(const Scenario& s);

// Why the true-state element `xi` counts as diverged under `bound`, or null when it
// does not ("true state is not finite", "|x| exceeds divergence_limit").
const char* state_divergence(double xi, double bound);

// Number of distinct neurons among `fired` (neuron indices, repeats allowed).
int distinct_neurons(const std::vector<int>& fired);
// Share of the `n_neurons` neurons that fired at least once: distinct / n_neurons.
double active_fraction(int distinct, int n_neurons);

}  // namespace snnctrl

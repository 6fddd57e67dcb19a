// The one registry of estimator-controller methods. Everything that lists, labels or
// decides by method (the loop, the FMU, Python's CLI, reports and figures) reads it.
#pragma once
#include <string>
#include <vector>

namespace snnctrl {

// Which estimator a method runs, as a filter or as the network's estimate.
enum class EstimatorKind { Kalman, MSIF, SIF };

// How estimation and control are arranged.
enum class Architecture {
  FilterLqr,       // a conventional filter feeding an LQR
  SpikingFilter,   // spiking estimator, conventional LQR (the paper's Fig. 2)
  SingleNetwork,   // one network estimates and controls (Fig. 3)
};

struct MethodInfo {
  std::string name;          // what users type: "snn-lqr-msif"
  std::string label;         // what tables and figures print: "SNN-LQR-MSIF"
  EstimatorKind estimator;
  Architecture architecture;
  bool in_default_run;       // among the methods `snnctrl run` compares by default
  std::string description;   // one line
  bool spiking() const { return architecture != Architecture::FilterLqr; }
  // The sliding boundary layer `estimator.delta` applies (every filter but Kalman's).
  bool uses_delta() const { return estimator != EstimatorKind::Kalman; }
};

// In the order `snnctrl run` lists them.
const std::vector<MethodInfo>& method_registry();
// Throws InvalidArgument("method", ...) naming the known methods.
const MethodInfo& method_info(const std::string& name);
const char* architecture_name(Architecture a);  // "filter+lqr", "fig2", "fig3"

// Shorthands kept for the callers that only need a name list or the spiking flag.
const std::vector<std::string>& method_names();
bool is_spiking_method(const std::string& method);

}  // namespace snnctrl

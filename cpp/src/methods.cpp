#include "snnctrl/methods.hpp"

#include "snnctrl/suggest.hpp"
#include "snnctrl/types.hpp"

namespace snnctrl {

const std::vector<MethodInfo>& method_registry() {
  using A = Architecture;
  using E = EstimatorKind;
  static const std::vector<MethodInfo> registry = {
      {"lqg", "LQG", E::Kalman, A::FilterLqr, true, "Kalman filter + LQR"},
      {"lqr-msif", "LQR-MSIF", E::MSIF, A::FilterLqr, true, "modified sliding innovation filter + LQR"},
      {"snn-lqr-msif", "SNN-LQR-MSIF", E::MSIF, A::SingleNetwork, true,
       "one spiking network estimates (MSIF) and controls (LQR), Fig. 3"},
      {"snn-msif+lqr", "SNN-MSIF+LQR", E::MSIF, A::SpikingFilter, true,
       "spiking MSIF feeding a conventional LQR, Fig. 2"},
      {"lqr-sif", "LQR-SIF", E::SIF, A::FilterLqr, false, "sliding innovation filter + LQR"},
      {"snn-lqg", "SNN-LQG", E::Kalman, A::SingleNetwork, false,
       "one spiking network estimates (the Kalman filter of lqg) and controls (LQR), Fig. 3"},
      {"snn-kf+lqr", "SNN-KF+LQR", E::Kalman, A::SpikingFilter, false,
       "spiking Kalman filter feeding a conventional LQR, Fig. 2"},
  };
  return registry;
}

const MethodInfo& method_info(const std::string& name) {
  // Case-insensitive: "LQG" is lqg (callers report the entry's name).
  for (const auto& m : method_registry())
    if (m.name.size() == name.size() && edit_distance(m.name, name) == 0) return m;
  throw InvalidArgument("method", did_you_mean(name, method_names()) + "unknown method '" + name + "' (known: " +
                                      short_list(method_names()) + ")");
}

const char* architecture_name(Architecture a) {
  switch (a) {
    case Architecture::FilterLqr: return "filter+lqr";
    case Architecture::SpikingFilter: return "fig2";
    case Architecture::SingleNetwork: return "fig3";
  }
  return "";
}

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& m : method_registry()) n.push_back(m.name);
    return n;
  }();
  return names;
}

bool is_spiking_method(const std::string& method) {
  for (const auto& m : method_registry())
    if (m.name == method) return m.spiking();
  return false;
}

}  // namespace snnctrl

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "snnctrl/methods.hpp"

namespace py = pybind11;
using namespace snnctrl;

void bind_methods(py::module_& m) {
  py::class_<MethodInfo>(m, "MethodInfo", "One estimator-controller method of the core's registry.")
      .def_readonly("name", &MethodInfo::name, "what users type, e.g. 'snn-lqr-msif'")
      .def_readonly("label", &MethodInfo::label, "what tables and figures print, e.g. 'SNN-LQR-MSIF'")
      .def_property_readonly("spiking", &MethodInfo::spiking, "runs a spike coding network")
      .def_property_readonly(
          "architecture", [](const MethodInfo& i) { return std::string(architecture_name(i.architecture)); },
          "'filter+lqr', 'fig2' (spiking estimator + LQR) or 'fig3' (one network)")
      .def_property_readonly(
          "estimator",
          [](const MethodInfo& i) {
            switch (i.estimator) {
              case EstimatorKind::Kalman: return std::string("kalman");
              case EstimatorKind::MSIF: return std::string("msif");
              case EstimatorKind::SIF: return std::string("sif");
            }
            return std::string();
          },
          "'kalman', 'msif' or 'sif'")
      .def_readonly("in_default_run", &MethodInfo::in_default_run, "compared by `snnctrl run` by default")
      .def_property_readonly("uses_delta", &MethodInfo::uses_delta, "estimator.delta applies")
      .def_readonly("description", &MethodInfo::description, "one line")
      .def("__repr__", [](const MethodInfo& i) { return "<MethodInfo " + i.name + ">"; });
  m.def("method_registry", &method_registry, py::return_value_policy::reference,
        "Every method, in the order `snnctrl run` lists them.");
  m.def("method_info", &method_info, py::arg("name"), py::return_value_policy::reference,
        "The registry entry of one method; ValueError naming the known ones otherwise.");
  m.def("method_names", &method_names, "Names of every method, in registry order.");
  m.def("is_spiking_method", &is_spiking_method, py::arg("method"),
        "True for a method that runs a spike coding network (False for unknown names).");
}

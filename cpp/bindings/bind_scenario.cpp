#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "snnctrl/scenario_io.hpp"

namespace py = pybind11;
using namespace snnctrl;

void bind_scenario(py::module_& m) {
  py::class_<Scenario>(m, "Scenario")
      .def_static("from_text", &scenario_from_text)
      .def("to_text", &scenario_to_text)
      .def_property_readonly("nx", [](const Scenario& s) { return s.model.nx(); })
      .def_property_readonly("nu", [](const Scenario& s) { return s.model.nu(); })
      .def_property_readonly("nz", [](const Scenario& s) { return s.model.nz(); })
      .def_readonly("dt", &Scenario::dt)
      .def_readonly("steps", &Scenario::steps)
      .def_readonly("t_avg", &Scenario::t_avg)
      .def_readonly("name", &Scenario::name)
      .def_property_readonly("A", [](const Scenario& s) { return s.model.A; })
      .def_property_readonly("B", [](const Scenario& s) { return s.model.B; })
      .def_property_readonly("C", [](const Scenario& s) { return s.model.C; })
      .def_property_readonly("N", [](const Scenario& s) { return s.network.N; });
}

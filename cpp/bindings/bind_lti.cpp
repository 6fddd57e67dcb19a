#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "snnctrl/filters.hpp"
#include "snnctrl/lti.hpp"
#include "snnctrl/presets.hpp"
#include "snnctrl/riccati.hpp"

namespace py = pybind11;
using namespace snnctrl;

void bind_lti(py::module_& m) {
  m.def("lqr", [](const Mat& A, const Mat& B, const Mat& Q, const Mat& R) {
    auto r = lqr(A, B, Q, R);
    return py::make_tuple(r.K, r.S, r.E);
  });
  m.def("care", &solve_care);
  m.def("care_residual", &care_residual);
  m.def("expm", &expm);
  m.def("zoh", [](const Mat& A, const Mat& B, double dt) {
    auto d = zoh(A, B, dt);
    return py::make_tuple(d.Ad, d.Bd);
  });
  m.def("process_noise_covariance", &process_noise_covariance);
  m.def("controllability_rank", &controllability_rank);
  m.def("is_controllable", &is_controllable);
  m.def("is_observable", &is_observable);
  m.def("is_stabilizable", &is_stabilizable);
  m.def("mean_motion", &mean_motion);
  m.def("msif_gain", &msif_gain, py::arg("C"), py::arg("P"), py::arg("R"), py::arg("delta"),
        py::arg("first_only") = false);
  m.def("double_integrator", []() {
    auto s = double_integrator();
    return py::make_tuple(s.A, s.B, s.C);
  });
  m.def("clohessy_wiltshire", [](double mu, double radius, const std::string& variant) {
    if (variant != "corrected" && variant != "paper-code")
      throw InvalidArgument("variant", "must be 'corrected' or 'paper-code'");
    auto s = clohessy_wiltshire(mu, radius, variant == "corrected" ? CwVariant::Corrected : CwVariant::PaperCode);
    return py::make_tuple(s.A, s.B, s.C);
  });
}

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "snnctrl/filters.hpp"
#include "snnctrl/lti.hpp"
#include "snnctrl/presets.hpp"
#include "snnctrl/riccati.hpp"
#include "snnctrl/scenario_enums.hpp"

namespace py = pybind11;
using namespace snnctrl;

void bind_lti(py::module_& m) {
  m.def(
      "lqr",
      [](const Mat& A, const Mat& B, const Mat& Q, const Mat& R) {
        auto r = lqr(A, B, Q, R);
        return py::make_tuple(r.K, r.S, r.E);
      },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"),
      "Continuous-time LQR: (K, S, E) with u = -K x, S the Riccati solution, E the closed-loop eigenvalues.");
  m.def(
      "dlqr",
      [](const Mat& A, const Mat& B, const Mat& Q, const Mat& R) {
        auto r = dlqr(A, B, Q, R);
        return py::make_tuple(r.K, r.S, r.E);
      },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"),
      "Discrete-time LQR: (K, S, E) with u[k] = -K x[k], S the Riccati solution, E the closed-loop eigenvalues.");
  m.def("dare", &solve_dare, py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"),
        "Stabilising solution of the discrete algebraic Riccati equation.");
  m.def("dare_residual", &dare_residual, py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::arg("S"),
        "Frobenius norm of the discrete Riccati residual at S.");
  m.def("care", &solve_care, py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"),
        "Stabilising solution of the continuous algebraic Riccati equation.");
  m.def("care_residual", &care_residual, py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::arg("S"),
        "Frobenius norm of the continuous Riccati residual at S.");
  m.def("expm", &expm, py::arg("M"), "Matrix exponential.");
  m.def(
      "zoh",
      [](const Mat& A, const Mat& B, double dt) {
        auto d = zoh(A, B, dt);
        return py::make_tuple(d.Ad, d.Bd);
      },
      py::arg("A"), py::arg("B"), py::arg("dt"), "Exact zero-order-hold discretisation: (Ad, Bd).");
  m.def("process_noise_covariance", &process_noise_covariance, py::arg("A"), py::arg("Q"), py::arg("dt"),
        "Covariance over dt of white process noise of spectral density Q.");
  m.def("controllability_rank", &controllability_rank, py::arg("A"), py::arg("B"),
        "Rank of the controllability matrix.");
  m.def("is_controllable", &is_controllable, py::arg("A"), py::arg("B"), "Rank test of controllability.");
  m.def("is_observable", &is_observable, py::arg("A"), py::arg("C"), "Rank test of observability.");
  m.def("is_stabilizable", &is_stabilizable, py::arg("A"), py::arg("B"),
        "PBH test: every uncontrollable mode is strictly stable.");
  m.def("is_stabilizable_discrete", &is_stabilizable_discrete, py::arg("A"), py::arg("B"),
        "PBH test, discrete time: every uncontrollable mode has |lambda| < 1.");
  m.def("mean_motion", &mean_motion, py::arg("mu"), py::arg("orbit_radius"), "Mean motion sqrt(mu / Ro^3) (rad/s).");
  m.def("msif_gain", &msif_gain, py::arg("C"), py::arg("P"), py::arg("R"), py::arg("delta"),
        py::arg("first_only") = false, "MSIF gain of Eq. (14) (first_only: the published case-2 bug).");
  m.def(
      "double_integrator",
      []() {
        auto s = double_integrator();
        return py::make_tuple(s.A, s.B, s.C);
      },
      "(A, B, C) of the workbench (Eq. 27 corrected).");
  m.def(
      "clohessy_wiltshire",
      [](double mu, double radius, const std::string& variant) {
        CwVariant v{};
        if (!enum_from_name(kCwVariantNames, variant, v))
          throw InvalidArgument("variant", "must be 'corrected' or 'paper-code'");
        auto s = clohessy_wiltshire(mu, radius, v);
        return py::make_tuple(s.A, s.B, s.C);
      },
      py::arg("mu"), py::arg("orbit_radius"), py::arg("variant"),
      "(A, B, C) of the rendezvous, state [x y z vx vy vz], positions measured.");
}

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "snnctrl/closed_loop.hpp"

namespace py = pybind11;
using namespace snnctrl;

void bind_closed_loop(py::module_& m) {
  m.def(
      "simulate",
      [](const Scenario& s, const std::string& method, std::uint64_t seed, py::object progress, long every) {
        SimulationResult r;
        {
          py::gil_scoped_release release;
          Progress cb = nullptr;
          if (!progress.is_none()) {
            cb = [&progress](long k, long n) {
              py::gil_scoped_acquire acquire;
              if (PyErr_CheckSignals() != 0) throw py::error_already_set();
              return progress(k, n).cast<bool>();
            };
          }
          r = simulate(s, method, seed, cb, every);
        }
        py::dict d;
        d["method"] = r.method;
        d["seed"] = r.seed;
        d["t"] = r.t;
        d["x"] = r.x;
        d["x_hat"] = r.x_hat;
        d["u"] = r.u;
        d["z"] = r.z;
        d["P_diag"] = r.P_diag;
        d["lqr_gain"] = r.lqr_gain;
        d["spike_steps"] = py::array_t<long>(r.spike_steps.size(), r.spike_steps.data());
        d["spike_neurons"] = py::array_t<int>(r.spike_neurons.size(), r.spike_neurons.data());
        d["active_fraction"] = r.active_fraction;
        d["N"] = r.N;
        d["wall_seconds"] = r.wall_seconds;
        return d;
      },
      py::arg("scenario"), py::arg("method"), py::arg("seed"), py::arg("progress") = py::none(),
      py::arg("progress_every") = 0);
}

#include <pybind11/pybind11.h>

#include "snnctrl/covariance_memo.hpp"

namespace py = pybind11;
using namespace snnctrl;

void bind_covariance_memo(py::module_& m) {
  m.def(
      "configure_covariance_memo",
      [](long long max_bytes) {
        if (max_bytes < 0) throw InvalidArgument("max_bytes", "must be >= 0 (0 switches the memo off)");
        covariance_memo::configure(static_cast<std::size_t>(max_bytes));
      },
      py::arg("max_bytes"),
      "Keep the filters' data-independent covariance sequences (Kalman, MSIF) of this process "
      "for later runs of the same filter, up to max_bytes; 0 (the default) switches it off. "
      "Results are the same bits either way.");
  m.def(
      "covariance_memo_stats",
      []() {
        const CovarianceMemoStats s = covariance_memo::stats();
        py::dict d;
        d["read_steps"] = s.read_steps;
        d["computed_steps"] = s.computed_steps;
        d["tracks"] = s.tracks;
        d["bytes"] = s.bytes;
        return d;
      },
      "Steps read from and computed beside the memo, records kept and their bytes (finished runs).");
}

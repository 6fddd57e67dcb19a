// Value references of the snnctrl FMUs, declared once. The modelDescription.xml
// generator (python/snnctrl/fmu_export.py, VR_* constants) mirrors this table; the
// fmpy tests drive the FMUs by the names in the XML, so a mismatch fails them.
//
// Scalars have fixed references below 1000. A vector variable v of length n has the
// base reference b: FMI 2 exposes it as the scalars v[1..n] with references b .. b+n-1,
// FMI 3 as one array variable with reference b. Matrices exist in FMI 3 only.
#pragma once

namespace snnctrl::fmu::vr {

// Parameters (causality parameter, variability fixed: settable until initialisation).
constexpr unsigned seed = 1;
constexpr unsigned N = 2;
constexpr unsigned max_spikes_per_step = 3;
constexpr unsigned lambda = 10;
constexpr unsigned mu = 11;
constexpr unsigned nu = 12;
constexpr unsigned delta = 13;
constexpr unsigned D_scale = 14;
constexpr unsigned Dbar_scale = 15;
constexpr unsigned voltage_noise = 16;
constexpr unsigned threshold_divisor = 17;
constexpr unsigned model_scale = 18;

// Scalar outputs of the spiking controllers.
constexpr unsigned spikes = 30;
constexpr unsigned active_fraction = 31;

// FMI 3 only: the scenario's matrices as array parameters, the LQR gain as an array
// calculated parameter.
constexpr unsigned A = 100;
constexpr unsigned B = 101;
constexpr unsigned C = 102;
constexpr unsigned Q = 103;
constexpr unsigned R = 104;
constexpr unsigned Qc = 105;
constexpr unsigned Rc = 106;
constexpr unsigned P0 = 107;
constexpr unsigned x0 = 108;
constexpr unsigned xhat0 = 109;
constexpr unsigned Kc = 120;
constexpr unsigned time = 999;  // FMI 3's independent variable

// Vectors: base references (at most 1000 elements each).
constexpr unsigned z = 1000;       // controller input, plant output
constexpr unsigned x_ref = 2000;   // controller input
constexpr unsigned x_true = 3000;  // controller input (feedback "true-state", filter methods only)
constexpr unsigned u = 4000;       // controller output, plant input
constexpr unsigned x_hat = 5000;   // controller output
constexpr unsigned x = 6000;       // plant output: the true state
constexpr unsigned max_vector_length = 1000;

}  // namespace snnctrl::fmu::vr

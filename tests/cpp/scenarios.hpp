// Small scenarios shared by the C++ tests.
#pragma once
#include "snnctrl/presets.hpp"
#include "snnctrl/scenario.hpp"

namespace snnctrl::fixtures {

// The corrected workbench preset (docs/theory.md), shortened.
inline Scenario workbench(long steps = 300, int N = 60) {
  Scenario s;
  s.name = "workbench-test";
  s.model = double_integrator();
  s.dt = 0.01;
  s.steps = steps;
  s.t_avg = 0.0;
  s.x0 = (Vec(2) << 10.0, 1.0).finished();
  s.xhat0 = s.x0;
  s.P0 = (Vec(2) << 0.1, 0.2).finished().asDiagonal();
  s.Qc = Mat::Identity(2, 2);
  s.Rc = Mat::Identity(1, 1);
  s.noise.Q = 1e-3 * Mat::Identity(2, 2);
  s.noise.R = 1e-2 * Mat::Identity(1, 1);
  s.network.N = N;
  s.network.lam = 0.01;
  s.network.mu = 0.005;
  s.network.nu = 0.005;
  s.network.D_scale = 0.02;
  s.network.Dbar_scale = 0.002;
  s.network.voltage_noise = 1e-7;
  return s;
}

inline Scenario rendezvous(long steps = 200, int N = 80) {
  Scenario s = workbench(steps, N);
  s.name = "rendezvous-test";
  s.model = clohessy_wiltshire(398600.0, 6771.0);
  s.dt = 0.1;
  s.x0 = (Vec(6) << 70, 30, -5, -1.7, -0.9, 0.25).finished();
  s.xhat0 = s.x0;
  s.P0 = (Vec(6) << 1e-4, 1e-4, 1e-4, 2e-10, 2e-10, 2e-10).finished().asDiagonal();
  s.Qc = 1e-6 * Mat::Identity(6, 6);
  s.Rc = Mat::Identity(3, 3);
  s.noise.Q = 1e-12 * Mat::Identity(6, 6);
  s.noise.R = 1e-2 * Mat::Identity(3, 3);
  s.network.lam = 0.001;
  s.network.mu = 1.0;
  s.network.nu = 1e-4;
  s.network.D_scale = 0.014;
  s.network.Dbar_scale = 0.002;
  return s;
}

}  // namespace snnctrl::fixtures

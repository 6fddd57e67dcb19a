// The paper's two systems.
#pragma once
#include "snnctrl/lti.hpp"

namespace snnctrl {

// Case study 1: the double integrator (Eq. 27 corrected, see docs/theory.md).
LinearModel double_integrator();

// Mean motion n = sqrt(mu / Ro^3) (mu in km^3/s^2, Ro in km).
double mean_motion(double mu, double orbit_radius);

enum class CwVariant { Corrected, PaperCode };
// Case study 2: Clohessy-Wiltshire, state [x y z vx vy vz] (V-bar, H-bar, R-bar),
// positions measured. PaperCode reproduces the published matrix (Eq. 41 and the code).
LinearModel clohessy_wiltshire(double mu, double orbit_radius, CwVariant variant = CwVariant::Corrected);

}  // namespace snnctrl

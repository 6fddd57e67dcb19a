// Nonlinear relative orbital motion, the truth plant of `model.truth = "two-body"`.
//
// Target and chaser each follow Newtonian gravity about a point mass (optionally with
// J2), integrated in the inertial frame. The chaser is carried as its inertial offset
// from the target (Encke form, so small separations keep full precision); the state a
// controller sees is the offset expressed in the target's LVLH frame with the axes of
// the Clohessy-Wiltshire preset: x along-track (V-bar), y minus orbit normal (H-bar),
// z towards the centre (R-bar). Units: metres and seconds; mu in m^3/s^2.
#pragma once
#include <array>

#include "snnctrl/types.hpp"

namespace snnctrl {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// Earth's J2 and equatorial radius (m), used when a scenario asks for J2.
constexpr double kEarthJ2 = 1.08262668e-3;
constexpr double kEarthRadius = 6378137.0;

struct GravityModel {
  double mu = 0;             // m^3/s^2
  double j2 = 0;             // 0: point mass
  double body_radius = 0;    // m, equatorial radius for J2
  Vec3 acceleration(const Vec3& r) const;
  // g(r + rho) - g(r) without cancellation for |rho| << |r| (Battin's f(q) form).
  Vec3 difference(const Vec3& r, const Vec3& rho) const;
};

// Inertial position and velocity of one body.
struct Kepler {
  Vec3 r, v;
};

// Orbital elements of the target at t = 0: semi-major axis a (m), eccentricity e,
// inclination (rad); it starts at periapsis, ascending node on the inertial x axis.
Kepler orbit_at_periapsis(double mu, double a, double e, double inclination);

// The LVLH frame of a body: columns are the x (V-bar), y (H-bar), z (R-bar) axes in
// inertial coordinates, and the frame's angular velocity (inertial coordinates).
struct LvlhFrame {
  Mat3 axes;
  Vec3 omega;
};
LvlhFrame lvlh_frame(const Kepler& target, const Vec3& target_acceleration);

class TwoBodyRelative {
 public:
  // x0_lvlh: [x y z vx vy vz] of the chaser relative to the target, LVLH, m and m/s.
  TwoBodyRelative(const GravityModel& g, const Kepler& target0, const Vec& x0_lvlh);

  // Advance by dt with the control acceleration u (m/s^2, LVLH axes) held constant
  // in the rotating LVLH frame. Internally: Gragg-Bulirsch-Stoer steps of order 2 L,
  // L = levels_for(substep) in [2, 6].
  void step(const Vec& u_lvlh, double dt);

  Vec x_lvlh() const;                 // relative state seen by sensors and controller
  void set_x_lvlh(const Vec& x);      // e.g. after adding process noise
  const Kepler& target() const { return target_; }
  Kepler chaser() const { return {target_.r + rho_, target_.v + rho_dot_}; }
  double max_substep() const { return max_substep_; }

  // Everything needed to resume bit for bit: target r, v, offset rho, rho_dot.
  std::array<double, 12> state() const;
  void set_state(const std::array<double, 12>& s);

  // The integrator's right-hand side, public for the tests: y = [target r, v; rho,
  // rho_dot] (inertial), u in LVLH axes.
  using State = Eigen::Matrix<double, 12, 1>;
  State derivative(const State& y, const Vec3& u_lvlh) const;
  // out[l] = derivative(*in[l], u) for l < count, several lanes side by side (the same
  // bits as one at a time).
  void derivatives(const State* const* in, State* const* out, int count, const Vec3& u_lvlh) const;

  // Extrapolation levels L (order 2 L) of a GBS substep of length h: the fewest from
  // kMinLevels whose error estimate at the initial state, relative to the target's |r|
  // and |v|, is within kLevelTolerance (else kMaxLevels). Depends only on the initial
  // state and h; the last h's answer is kept.
  static constexpr int kMinLevels = 2, kMaxLevels = 6;
  static constexpr double kLevelTolerance = 0x1p-46;  // 64 units of round-off
  int levels_for(double h);
  // One GBS substep of length h with L levels (public for the tests).
  State gbs(const State& y, const Vec3& u_lvlh, double h, int levels) const;

 private:
  void midpoint_levels(const State& y0, const Vec3& u_lvlh, double h, int levels, State* T) const;
  State packed() const;  // [target r, v; rho, rho_dot], the integrator's state
  GravityModel g_;
  Kepler target_;
  Vec3 rho_, rho_dot_;
  double max_substep_;  // integration step bound: period / 200
  State initial_;       // the state at construction, for levels_for
  double levels_h_ = 0;  // levels_for's last substep length (0: none yet) and answer
  int levels_ = kMaxLevels;
};

// Specific orbital energy and angular momentum of a body (for conservation checks).
double orbital_energy(const GravityModel& g, const Kepler& b);
Vec3 angular_momentum(const Kepler& b);

}  // namespace snnctrl

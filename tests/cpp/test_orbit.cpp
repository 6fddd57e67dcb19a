// Checks of the nonlinear truth plant that do not rely on its own code: conservation
// laws, Kepler's equation solved in closed form, and the Clohessy-Wiltshire limit.
#include <gtest/gtest.h>

#include <cmath>

#include "snnctrl/lti.hpp"
#include "snnctrl/orbit.hpp"
#include "snnctrl/presets.hpp"

using namespace snnctrl;

namespace {

constexpr double kMuKm = 398600.0, kRadiusKm = 6771.0;
const GravityModel kEarth{kMuKm * 1e9, 0, 0};
constexpr double kRadius = kRadiusKm * 1e3;

double period(double a) { return 2 * M_PI * std::sqrt(a * a * a / kEarth.mu); }

// Position on an elliptic orbit that starts at periapsis, from Kepler's equation.
Vec3 kepler_position(double a, double e, double inclination, double t) {
  const double M = std::sqrt(kEarth.mu / (a * a * a)) * t;
  double E = M;
  for (int i = 0; i < 50; ++i) E -= (E - e * std::sin(E) - M) / (1 - e * std::cos(E));
  const double xp = a * (std::cos(E) - e), yp = a * std::sqrt(1 - e * e) * std::sin(E);
  return Vec3(xp, yp * std::cos(inclination), yp * std::sin(inclination));
}

Vec relative_state(double scale) {
  Vec x(6);
  const double n = mean_motion(kMuKm, kRadiusKm);
  x << 1.0, 0.4, -0.3, 0.2 * n, -0.1 * n, 0.3 * n;
  return scale * x;
}

}  // namespace

TEST(Orbit, EnergyAndAngularMomentumConservedOverTenOrbits) {
  const Kepler t0 = orbit_at_periapsis(kEarth.mu, kRadius, 0.01, 0.9);
  TwoBodyRelative p(kEarth, t0, relative_state(1000.0));
  const Kepler c0 = p.chaser();
  const double e_t = orbital_energy(kEarth, t0), e_c = orbital_energy(kEarth, c0);
  const Vec3 h_t = angular_momentum(t0), h_c = angular_momentum(c0);
  const double T = period(kRadius);
  const Vec zero = Vec::Zero(3);
  for (int k = 0; k < 1000; ++k) p.step(zero, T / 100);  // 10 orbits
  EXPECT_LT(std::abs(orbital_energy(kEarth, p.target()) / e_t - 1), 1e-10);
  EXPECT_LT(std::abs(orbital_energy(kEarth, p.chaser()) / e_c - 1), 1e-10);
  EXPECT_LT((angular_momentum(p.target()) - h_t).norm() / h_t.norm(), 1e-10);
  EXPECT_LT((angular_momentum(p.chaser()) - h_c).norm() / h_c.norm(), 1e-10);
}

TEST(Orbit, TargetFollowsKeplersEquation) {
  const double a = kRadius, e = 0.1, inc = 0.5;
  TwoBodyRelative p(kEarth, orbit_at_periapsis(kEarth.mu, a, e, inc), Vec::Zero(6));
  const double dt = 10.0;
  double worst = 0;
  for (int k = 1; k <= 1200; ++k) {  // about 2.2 orbits
    p.step(Vec::Zero(3), dt);
    worst = std::max(worst, (p.target().r - kepler_position(a, e, inc, k * dt)).norm());
  }
  // Metres against a 6771 km orbit: 1.5e-11 relative (measured: 1.7e-5 m, the round-off
  // of 1200 extrapolated steps; truncation is below 1e-15).
  EXPECT_LT(worst, 1e-4);
}

TEST(Orbit, LvlhAxesAndRoundTrip) {
  const Kepler t0 = orbit_at_periapsis(kEarth.mu, kRadius, 0.0, 0.0);
  const LvlhFrame f = lvlh_frame(t0, kEarth.acceleration(t0.r));
  EXPECT_LT((f.axes.col(0) - t0.v.normalized()).norm(), 1e-15);   // V-bar along the velocity
  EXPECT_LT((f.axes.col(2) + t0.r.normalized()).norm(), 1e-15);   // R-bar towards the centre
  EXPECT_LT((f.axes.transpose() * f.axes - Mat3::Identity()).norm(), 1e-15);
  const Vec x = relative_state(250.0);
  TwoBodyRelative p(kEarth, t0, x);
  EXPECT_LT((p.x_lvlh() - x).norm(), 1e-12 * x.norm());
}

// For a separation d the nonlinear relative motion differs from CW by O(d / r): the
// relative difference after one orbit grows tenfold when d grows tenfold.
TEST(Orbit, TendsToCwAsTheSeparationShrinks) {
  const LinearModel cw = clohessy_wiltshire(kMuKm, kRadiusKm);
  const double T = period(kRadius);
  const int steps = 360;
  const Mat Phi = expm(cw.A * (T / steps));
  std::vector<double> rel;
  for (double d : {10.0, 100.0, 1000.0, 10000.0}) {
    TwoBodyRelative p(kEarth, orbit_at_periapsis(kEarth.mu, kRadius, 0.0, 0.3), relative_state(d));
    Vec x_cw = relative_state(d);
    double worst = 0;
    for (int k = 0; k < steps; ++k) {
      p.step(Vec::Zero(3), T / steps);
      x_cw = Phi * x_cw;
      worst = std::max(worst, (p.x_lvlh().head(3) - x_cw.head(3)).norm());
    }
    rel.push_back(worst / d);
    // Measured: 115 d / r (the quadratic terms accumulate over the orbit).
    EXPECT_LT(worst / d, 200 * d / kRadius) << "d = " << d;
  }
  for (size_t i = 1; i < rel.size(); ++i) {
    const double slope = std::log10(rel[i] / rel[i - 1]);
    EXPECT_GT(slope, 0.9);
    EXPECT_LT(slope, 1.1);
  }
}

TEST(Orbit, ThrustInLvlhMatchesCwForSmallSeparations) {
  const LinearModel cw = clohessy_wiltshire(kMuKm, kRadiusKm);
  const double dt = 1.0;
  const auto d = zoh(cw.A, cw.B, dt);
  TwoBodyRelative p(kEarth, orbit_at_periapsis(kEarth.mu, kRadius, 0.0, 0.0), Vec::Zero(6));
  Vec x = Vec::Zero(6), u(3);
  u << 1e-3, -2e-3, 5e-4;
  for (int k = 0; k < 100; ++k) {
    p.step(u, dt);
    x = d.Ad * x + d.Bd * u;
  }
  // 100 s of thrust moves the chaser about 10 m; CW and the truth agree to O(d^2 / r).
  EXPECT_LT((p.x_lvlh() - x).head(3).norm(), 1e-4 * x.head(3).norm());
}

TEST(Orbit, RejectsBadInput) {
  EXPECT_THROW(orbit_at_periapsis(kEarth.mu, kRadius, 1.2, 0), InvalidArgument);
  EXPECT_THROW(TwoBodyRelative(kEarth, orbit_at_periapsis(kEarth.mu, kRadius, 0, 0), Vec::Zero(5)), InvalidArgument);
}

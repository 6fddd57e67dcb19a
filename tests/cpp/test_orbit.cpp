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

// The substep's extrapolation levels: more for longer substeps and faster orbits, and the
// chosen count's step equals the full six levels' to within the tolerance.
TEST(Orbit, LevelsGrowWithTheSubstepAndKeepTheirTolerance) {
  const double T = period(kRadius);
  for (double e : {0.0, 0.1, 0.5}) {
    TwoBodyRelative p(kEarth, orbit_at_periapsis(kEarth.mu, kRadius, e, 0.4), relative_state(1000.0));
    TwoBodyRelative::State y;
    const auto s = p.state();
    for (int i = 0; i < 12; ++i) y(i) = s[i];
    int previous = TwoBodyRelative::kMinLevels;
    for (double h = 0.01; h <= T / 200; h *= 1.7) {
      const int levels = p.levels_for(h);
      EXPECT_GE(levels, previous) << "e " << e << " h " << h;
      EXPECT_LE(levels, TwoBodyRelative::kMaxLevels);
      previous = levels;
      const TwoBodyRelative::State d =  // a State, not auto: an Eigen expression would outlive its operands
          p.gbs(y, Vec3::Zero(), h, levels) - p.gbs(y, Vec3::Zero(), h, TwoBodyRelative::kMaxLevels);
      EXPECT_LE(d.segment<3>(0).norm() / y.segment<3>(0).norm(), TwoBodyRelative::kLevelTolerance) << e << " " << h;
      EXPECT_LE(d.segment<3>(3).norm() / y.segment<3>(3).norm(), TwoBodyRelative::kLevelTolerance) << e << " " << h;
    }
  }
  // The rendezvous preset's 0.1 s step takes three levels (13 derivatives), not six (43).
  TwoBodyRelative leo(kEarth, orbit_at_periapsis(kEarth.mu, kRadius, 0.01, 0.0), relative_state(100.0));
  EXPECT_LE(leo.levels_for(0.1), 3);
}

// With the levels chosen for 0.1 s, 3000 steps with thrust keep the chaser's offset as
// close to a reference of four times finer steps at six levels as six levels do: both
// are round-off of the 6771 km orbit (measured: 2e-9 to 1.4e-8 m over 9000 steps).
TEST(Orbit, ChosenLevelsKeepTheOffsetAtRoundOff) {
  for (double e : {0.0, 0.01}) {
    for (double d : {100.0, 10000.0}) {
      TwoBodyRelative p(kEarth, orbit_at_periapsis(kEarth.mu, kRadius, e, 0.0), relative_state(d));
      TwoBodyRelative::State chosen, six, fine;
      const auto s = p.state();
      for (int i = 0; i < 12; ++i) chosen(i) = s[i];
      six = fine = chosen;
      const int levels = p.levels_for(0.1);
      double worst_chosen = 0, worst_six = 0;
      for (int k = 0; k < 3000; ++k) {
        const Vec3 u(0.01 * std::sin(0.01 * k), -0.005, 0.02 * std::cos(0.013 * k));
        chosen = p.gbs(chosen, u, 0.1, levels);
        six = p.gbs(six, u, 0.1, TwoBodyRelative::kMaxLevels);
        for (int j = 0; j < 4; ++j) fine = p.gbs(fine, u, 0.025, TwoBodyRelative::kMaxLevels);
        worst_chosen = std::max(worst_chosen, (chosen.segment<3>(6) - fine.segment<3>(6)).norm());
        worst_six = std::max(worst_six, (six.segment<3>(6) - fine.segment<3>(6)).norm());
      }
      EXPECT_LT(worst_chosen, 1.5 * worst_six + 1e-10) << "e " << e << " d " << d;
      EXPECT_LT(worst_chosen, 1e-7) << "e " << e << " d " << d;
    }
  }
}

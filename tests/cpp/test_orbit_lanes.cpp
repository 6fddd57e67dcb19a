// The two-body integrator evaluates its derivatives several at a time (the GBS levels
// side by side). These tests hold it to the plain form, bit for bit, with and without J2
// and thrust: derivative() equals the right-hand side written here one expression after
// the other, each lane of derivatives() equals derivative(), and a step equals a
// level-after-level Gragg-Bulirsch-Stoer written here from the textbook.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <random>

#include "snnctrl/orbit.hpp"

using namespace snnctrl;

namespace orbit_lanes_test {

using State = TwoBodyRelative::State;

constexpr double kLanesMu = 398600.0e9, kLanesRadius = 6771.0e3;

bool same_bits(const State& a, const State& b) { return std::memcmp(a.data(), b.data(), sizeof(double) * 12) == 0; }

GravityModel gravity(bool j2) { return j2 ? GravityModel{kLanesMu, kEarthJ2, kEarthRadius} : GravityModel{kLanesMu, 0, 0}; }

Vec x0_lvlh(double scale) {
  Vec x(6);
  x << 0.9 * scale, -0.3 * scale, 0.2 * scale, 1e-3 * scale, -2e-3 * scale, 5e-4 * scale;
  return x;
}

// A random inertial state near a low orbit: target r, v; offset rho, rho_dot.
State random_state(std::mt19937_64& gen, double separation) {
  std::normal_distribution<double> n(0.0, 1.0);
  State y;
  for (int i = 0; i < 3; ++i) {
    y(i) = kLanesRadius * (i == 0 ? 1.0 : 0.3 * n(gen));
    y(3 + i) = 7600.0 * (i == 1 ? 1.0 : 0.2 * n(gen));
    y(6 + i) = separation * n(gen);
    y(9 + i) = 1e-3 * separation * n(gen);
  }
  return y;
}

// The right-hand side as plain expressions: gravity of the target, the relative difference
// without cancellation (Battin's F(q)), the thrust turned from the LVLH axes.
State reference_derivative(const GravityModel& g, const State& y, const Vec3& u) {
  const Vec3 r = y.segment<3>(0), v = y.segment<3>(3), rho = y.segment<3>(6);
  const double r2 = r.squaredNorm(), rn = std::sqrt(r2), central = -g.mu / (r2 * rn);
  Vec3 a = central * r;
  if (g.j2 != 0) {
    const double z2 = r.z() * r.z() / r2;
    const double k = -1.5 * g.j2 * g.mu * g.body_radius * g.body_radius / (r2 * r2 * rn);
    a += k * Vec3(r.x() * (1 - 5 * z2), r.y() * (1 - 5 * z2), r.z() * (3 - 5 * z2));
  }
  const double q = rho.dot(rho + 2 * r) / r2;
  const double F = q * (3 + 3 * q + q * q) / (1 + (1 + q) * std::sqrt(1 + q));
  Vec3 diff = central * (rho - (r + rho) * (F / (1 + F)));
  if (g.j2 != 0) {
    GravityModel point = g;
    point.j2 = 0;
    diff += (g.acceleration(r + rho) - point.acceleration(r + rho)) - (g.acceleration(r) - point.acceleration(r));
  }
  const Vec3 h = r.cross(v);
  const double hn = h.norm();
  const Vec3 z = -(r2 > 0 ? Vec3(r / rn) : r), yaxis = -Vec3(h / hn);
  Mat3 axes;
  axes.col(0) = yaxis.cross(z);
  axes.col(1) = yaxis;
  axes.col(2) = z;
  State d;
  d << v, a, y.segment<3>(9), diff + axes * u;
  return d;
}

// Level-after-level GBS with the sequence 2, 4, ..., 2 levels and Neville extrapolation.
State reference_gbs(const TwoBodyRelative& p, const State& y0, const Vec3& u, double H, int levels) {
  std::array<State, TwoBodyRelative::kMaxLevels> T;
  const State d0 = p.derivative(y0, u);
  for (int j = 0; j < levels; ++j) {
    const int n = 2 * (j + 1);
    const double h = H / n;
    State zm = y0, z = y0 + h * d0;
    for (int m = 1; m < n; ++m) {
      State next = zm + 2 * h * p.derivative(z, u);
      zm = z;
      z = next;
    }
    T[j] = 0.5 * (z + zm + h * p.derivative(z, u));
    for (int k = j - 1; k >= 0; --k) {
      const double ratio = double(n) / (2 * (k + 1));
      T[k] = T[k + 1] + (T[k + 1] - T[k]) / (ratio * ratio - 1);
    }
  }
  return T[0];
}

State as_state(const std::array<double, 12>& s) {
  State y;
  for (int i = 0; i < 12; ++i) y(i) = s[i];
  return y;
}

}  // namespace orbit_lanes_test

using namespace orbit_lanes_test;

TEST(OrbitLanes, DerivativeEqualsThePlainExpressions) {
  std::mt19937_64 gen(5);
  for (bool j2 : {false, true}) {
    const GravityModel g = gravity(j2);
    const TwoBodyRelative p(g, orbit_at_periapsis(kLanesMu, kLanesRadius, 0.01, 0.5), x0_lvlh(100.0));
    for (int trial = 0; trial < 200; ++trial) {
      const State y = random_state(gen, std::pow(10.0, -2 + trial % 7));  // 1 cm .. 10 km
      const Vec3 u(0.01 * (trial % 5 - 2), -0.02 * (trial % 3), 0.03);
      ASSERT_TRUE(same_bits(p.derivative(y, u), reference_derivative(g, y, u))) << "j2 " << j2 << " trial " << trial;
    }
  }
}

TEST(OrbitLanes, EveryLaneEqualsTheSingleDerivative) {
  std::mt19937_64 gen(11);
  for (bool j2 : {false, true}) {
    const TwoBodyRelative p(gravity(j2), orbit_at_periapsis(kLanesMu, kLanesRadius, 0.01, 0.5), x0_lvlh(100.0));
    for (int trial = 0; trial < 200; ++trial) {
      const double separation = std::pow(10.0, -2 + trial % 7);  // 1 cm .. 10 km
      State in[8], out[8];
      const State* pin[8];
      State* pout[8];
      for (int l = 0; l < 8; ++l) {
        in[l] = random_state(gen, separation);
        pin[l] = &in[l];
        pout[l] = &out[l];
      }
      const Vec3 u(0.01 * (trial % 5 - 2), -0.02 * (trial % 3), 0.03);
      const int count = 1 + trial % 8;  // more than four: taken four at a time
      p.derivatives(pin, pout, count, u);
      for (int l = 0; l < count; ++l)
        ASSERT_TRUE(same_bits(out[l], p.derivative(in[l], u))) << "j2 " << j2 << " trial " << trial << " lane " << l;
    }
  }
}

TEST(OrbitLanes, StepEqualsTheLevelAfterLevelIntegrator) {
  for (bool j2 : {false, true}) {
    for (double e : {0.0, 0.01}) {
      for (double scale : {1.0, 100.0, 10000.0}) {
        TwoBodyRelative p(gravity(j2), orbit_at_periapsis(kLanesMu, kLanesRadius, e, 0.9), x0_lvlh(scale));
        // dt beyond the sub-step bound too, so a step takes several GBS pieces.
        for (double dt : {0.1, 1.3 * p.max_substep()}) {
          for (int k = 0; k < 50; ++k) {
            const Vec3 u(0.02 * std::sin(0.1 * k), -0.01, 0.05 * std::cos(0.07 * k));
            Vec u_dyn(3);
            u_dyn << u(0), u(1), u(2);
            State y = as_state(p.state());
            const int pieces = static_cast<int>(std::ceil(dt / p.max_substep()));
            const int levels = p.levels_for(dt / pieces);
            for (int i = 0; i < pieces; ++i) y = reference_gbs(p, y, u, dt / pieces, levels);
            p.step(u_dyn, dt);
            ASSERT_TRUE(same_bits(as_state(p.state()), y)) << "j2 " << j2 << " e " << e << " scale " << scale << " step " << k;
          }
        }
      }
    }
  }
}

TEST(OrbitLanes, EveryLevelCountEqualsTheLevelAfterLevelIntegrator) {
  TwoBodyRelative p(gravity(true), orbit_at_periapsis(kLanesMu, kLanesRadius, 0.01, 0.9), x0_lvlh(1000.0));
  const State y = as_state(p.state());
  const Vec3 u(0.01, -0.02, 0.03);
  for (int levels = 1; levels <= TwoBodyRelative::kMaxLevels; ++levels)
    for (double h : {0.1, 30.0})
      ASSERT_TRUE(same_bits(p.gbs(y, u, h, levels), reference_gbs(p, y, u, h, levels))) << levels << " levels, h " << h;
}

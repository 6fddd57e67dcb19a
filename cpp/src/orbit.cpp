#include "snnctrl/orbit.hpp"

#include <algorithm>
#include <cmath>

namespace snnctrl {

namespace {

// |r|^2, |r| and the point mass's factor -mu / |r|^3. One derivative of the relative
// orbit needs them three times (acceleration, relative difference, frame): computed
// once they are the same bits as the separate evaluations.
struct Radius {
  double r2, rn, central;
  Radius() = default;  // uninitialised: filled lane by lane in derivative_lanes()
  Radius(const Vec3& r, double mu) : r2(r.squaredNorm()), rn(std::sqrt(r2)), central(-mu / (r2 * rn)) {}
};

// Zonal J2 about the inertial z axis (out of line: the point-mass terms around its calls
// stay small enough to inline).
[[gnu::noinline]] Vec3 j2_acceleration(const GravityModel& g, const Vec3& r, const Radius& R) {
  const double z2 = r.z() * r.z() / R.r2;
  const double k = -1.5 * g.j2 * g.mu * g.body_radius * g.body_radius / (R.r2 * R.r2 * R.rn);
  return k * Vec3(r.x() * (1 - 5 * z2), r.y() * (1 - 5 * z2), r.z() * (3 - 5 * z2));
}

// The point-mass helpers below are forced inline: derivative_lanes() calls them once per
// lane, and out of line (GCC's choice) they added about 5 % to an orbit run's instructions.
[[gnu::always_inline]] inline Vec3 acceleration_at(const GravityModel& g, const Vec3& r, const Radius& R) {
  Vec3 a = R.central * r;
  if (g.j2 != 0) a += j2_acceleration(g, r, R);
  return a;
}

// J2's part of the relative difference. It is small: its plain difference loses nothing
// that matters.
[[gnu::noinline]] Vec3 j2_difference(const GravityModel& g, const Vec3& r, const Vec3& rho) {
  GravityModel central = g;
  central.j2 = 0;
  return (g.acceleration(r + rho) - central.acceleration(r + rho)) - (g.acceleration(r) - central.acceleration(r));
}

// x^{3/2} as x sqrt(x): correctly rounded square root and one product, within an ulp
// of pow's value and a fifth of its cost (pow was a fifth of an orbit run's time).
inline double three_halves_power(double x) { return x * std::sqrt(x); }

// |r + rho|^2 / |r|^2 = 1 + q.
double relative_q(const Vec3& r, const Vec3& rho, const Radius& R) { return rho.dot(rho + 2 * r) / R.r2; }

// difference_at from q and p = (1 + q)^{3/2} (split there so that several derivatives can
// take their square roots side by side).
[[gnu::always_inline]] inline Vec3 difference_from(const GravityModel& g, const Vec3& r, const Vec3& rho, const Radius& R, double q, double p) {
  // F = (1 + q)^{3/2} - 1 evaluated without cancellation.
  const double F = q * (3 + 3 * q + q * q) / (1 + p);
  Vec3 d = R.central * (rho - (r + rho) * (F / (1 + F)));
  if (g.j2 != 0) d += j2_difference(g, r, rho);
  return d;
}

Vec3 difference_at(const GravityModel& g, const Vec3& r, const Vec3& rho, const Radius& R) {
  const double q = relative_q(r, rho, R);
  return difference_from(g, r, rho, R, q, three_halves_power(1 + q));
}

// The LVLH axes of lvlh_frame, keeping h = r x v, |h|, h / |h| and r / |r| for its rate.
struct Axes {
  Mat3 axes;
  Vec3 h, h_unit, r_unit;
  double hn;
};

// From r, h = r x v and |h| (computed apart so that several derivatives can take their
// square roots side by side).
[[gnu::always_inline]] inline Axes axes_from(const Vec3& r, const Vec3& h, double hn, const Radius& R) {
  Axes f;
  f.h = h;
  f.hn = hn;
  f.r_unit = R.r2 > 0 ? Vec3(r / R.rn) : r;  // Eigen's normalized()
  f.h_unit = f.h / f.hn;
  const Vec3 z = -f.r_unit;
  const Vec3 y = -f.h_unit;  // (-h) / |h|: the same bits
  f.axes.col(0) = y.cross(z);
  f.axes.col(1) = y;
  f.axes.col(2) = z;
  return f;
}

Axes lvlh_axes(const Kepler& t, const Radius& R) {
  const Vec3 h = t.r.cross(t.v);
  return axes_from(t.r, h, h.norm(), R);
}

}  // namespace

Vec3 GravityModel::acceleration(const Vec3& r) const { return acceleration_at(*this, r, Radius(r, mu)); }

Vec3 GravityModel::difference(const Vec3& r, const Vec3& rho) const {
  return difference_at(*this, r, rho, Radius(r, mu));
}

Kepler orbit_at_periapsis(double mu, double a, double e, double inclination) {
  require_positive(mu, "mu");
  require_positive(a, "orbit_radius");
  if (!(e >= 0 && e < 1)) throw InvalidArgument("model.eccentricity", "must be in [0, 1)");
  const double rp = a * (1 - e);
  const double vp = std::sqrt(mu * (1 + e) / rp);
  const double ci = std::cos(inclination), si = std::sin(inclination);
  return {Vec3(rp, 0, 0), Vec3(0, vp * ci, vp * si)};
}

LvlhFrame lvlh_frame(const Kepler& t, const Vec3& acc) {
  const Radius R(t.r, 0.0);
  const Axes a = lvlh_axes(t, R);
  LvlhFrame f;
  f.axes = a.axes;
  // Orbit-normal rate h / r^2, plus the roll rate an out-of-plane force causes.
  f.omega = a.h / R.r2 + (R.rn * acc.dot(a.h_unit) / a.hn) * a.r_unit;
  return f;
}

TwoBodyRelative::TwoBodyRelative(const GravityModel& g, const Kepler& target0, const Vec& x0)
    : g_(g), target_(target0) {
  require_positive(g.mu, "mu");
  require_shape(x0, 6, 1, "x0");
  require_finite(x0, "x0");
  const double r = target0.r.norm(), v2 = target0.v.squaredNorm();
  const double a = 1 / (2 / r - v2 / g.mu);
  if (!(a > 0)) throw InvalidArgument("model", "the target orbit must be elliptic");
  max_substep_ = 2 * M_PI * std::sqrt(a * a * a / g.mu) / 200;
  set_x_lvlh(x0);
  initial_ = packed();
}

Vec TwoBodyRelative::x_lvlh() const {
  const LvlhFrame f = lvlh_frame(target_, g_.acceleration(target_.r));
  Vec x(6);
  x.head<3>() = f.axes.transpose() * rho_;
  x.tail<3>() = f.axes.transpose() * (rho_dot_ - f.omega.cross(rho_));
  return x;
}

void TwoBodyRelative::set_x_lvlh(const Vec& x) {
  const LvlhFrame f = lvlh_frame(target_, g_.acceleration(target_.r));
  rho_ = f.axes * x.head<3>();
  rho_dot_ = f.axes * x.tail<3>() + f.omega.cross(rho_);
}

namespace {

using State = TwoBodyRelative::State;
constexpr int kMaxLanes = 4;

// The derivatives of up to kMaxLanes states. One derivative is a chain of long latencies
// (square roots, divisions, pow) with little work beside it, so each stage below runs for
// every lane before the next stage and the core overlaps the lanes' chains; a lane's
// values are the same whatever the other lanes hold (tests/cpp/test_orbit_lanes.cpp).
void derivative_lanes(const GravityModel& g, const State* const* in, State* const* out, int count, const Vec3& u) {
  Vec3 r[kMaxLanes], rho[kMaxLanes], h[kMaxLanes];
  Radius R[kMaxLanes];
  double q[kMaxLanes], p[kMaxLanes], hn[kMaxLanes];
  for (int l = 0; l < count; ++l) {
    r[l] = in[l]->segment<3>(0);
    rho[l] = in[l]->segment<3>(6);
    R[l] = Radius(r[l], g.mu);
    h[l] = r[l].cross(Vec3(in[l]->segment<3>(3)));
  }
  for (int l = 0; l < count; ++l) {
    q[l] = relative_q(r[l], rho[l], R[l]);
    hn[l] = h[l].norm();
  }
  for (int l = 0; l < count; ++l) p[l] = three_halves_power(1 + q[l]);
  for (int l = 0; l < count; ++l) {
    State& d = *out[l];
    d.segment<3>(0) = in[l]->segment<3>(3);
    d.segment<3>(3) = acceleration_at(g, r[l], R[l]);
    d.segment<3>(6) = in[l]->segment<3>(9);
    // Thrust fixed in the rotating LVLH frame: its inertial direction follows the target.
    d.segment<3>(9) = difference_from(g, r[l], rho[l], R[l], q[l], p[l]) + axes_from(r[l], h[l], hn[l], R[l]).axes * u;
  }
}

}  // namespace

TwoBodyRelative::State TwoBodyRelative::derivative(const State& y, const Vec3& u) const {
  const State* in = &y;
  State d;
  State* out = &d;
  derivative_lanes(g_, &in, &out, 1, u);
  return d;
}

void TwoBodyRelative::derivatives(const State* const* in, State* const* out, int count, const Vec3& u) const {
  for (int l = 0; l < count; l += kMaxLanes) derivative_lanes(g_, in + l, out + l, std::min(kMaxLanes, count - l), u);
}

// The extrapolated modified midpoint rule (Gragg-Bulirsch-Stoer) with the fixed sequence
// 2, 4, ..., 2 L for L levels: order 2 L, no step-size control, so every run takes the
// same arithmetic path (bit-for-bit reproducible). L is chosen once per substep length
// (levels_for).
//
// The levels' midpoint chains are independent of each other (each starts from y0 and
// d0), so they run side by side, their derivatives evaluated together (derivatives()):
// lane 0 runs the last level alone and the other lanes pair level j with level
// L - 2 - j, which together take as many evaluations as the last (2 L); for L = 6 that is
// levels 6 | 5 then 1 | 4 then 2 | 3. Every level performs exactly the operations it
// performed alone, so the raw results T[j] have the same bits in any lane plan.
void TwoBodyRelative::midpoint_levels(const State& y0, const Vec3& u, double H, int levels, State* T) const {
  struct Chain {
    State zm, z, slope;
    double h;
    int n, m;  // substeps of the level, derivative evaluations done
  };
  std::array<Chain, kMaxLevels> c;
  const State d0 = derivative(y0, u);  // every level's first slope
  for (int j = 0; j < levels; ++j) {
    c[j].n = 2 * (j + 1);
    c[j].h = H / c[j].n;
    c[j].zm = y0;
    c[j].z = y0 + c[j].h * d0;
    c[j].m = 1;
  }
  // Each lane runs its first level, then its second (-1: none).
  int first[kMaxLevels], second[kMaxLevels], lanes_used = 0;
  first[lanes_used] = levels - 1, second[lanes_used++] = -1;
  for (int j = 0; j <= levels - 2 - j; ++j) {
    first[lanes_used] = levels - 2 - j;
    second[lanes_used++] = j < levels - 2 - j ? j : -1;
  }
  int level[kMaxLevels];
  for (int l = 0; l < lanes_used; ++l) level[l] = first[l];
  for (;;) {
    const State* in[kMaxLevels];
    State* out[kMaxLevels];
    int lanes[kMaxLevels], count = 0;
    for (int l = 0; l < lanes_used; ++l) {
      if (level[l] < 0) continue;
      Chain& k = c[level[l]];
      in[count] = &k.z;
      out[count] = &k.slope;
      lanes[count++] = l;
    }
    if (count == 0) break;
    derivatives(in, out, count, u);
    for (int i = 0; i < count; ++i) {
      const int l = lanes[i], j = level[l];
      Chain& k = c[j];
      if (k.m < k.n) {
        State next = k.zm + 2 * k.h * k.slope;
        k.zm = k.z;
        k.z = next;
        ++k.m;
      } else {
        T[j] = 0.5 * (k.z + k.zm + k.h * k.slope);
        level[l] = j == first[l] ? second[l] : -1;
      }
    }
  }
}

namespace {

// Neville extrapolation to h -> 0 in powers of h^2, level after level, in place: after
// level j, T[0] is the extrapolation of levels 0..j (written to diagonal[j] if given).
void extrapolate(State* T, int levels, State* diagonal) {
  for (int j = 0; j < levels; ++j) {
    const int n = 2 * (j + 1);
    for (int k = j - 1; k >= 0; --k) {
      const double ratio = double(n) / (2 * (k + 1));
      T[k] = T[k + 1] + (T[k + 1] - T[k]) / (ratio * ratio - 1);
    }
    if (diagonal) diagonal[j] = T[0];
  }
}

}  // namespace

TwoBodyRelative::State TwoBodyRelative::gbs(const State& y0, const Vec3& u, double H, int levels) const {
  std::array<State, kMaxLevels> T;
  midpoint_levels(y0, u, H, levels, T.data());
  extrapolate(T.data(), levels, nullptr);
  return T[0];
}

int TwoBodyRelative::levels_for(double h) {
  if (h == levels_h_) return levels_;
  // From the initial state (the target at periapsis, where the orbit turns fastest),
  // unthrusted: the difference of successive extrapolations estimates the error of the
  // coarser one. The first level whose estimate, relative to the target's |r| and |v|,
  // is within kLevelTolerance is taken; its own error is smaller by about the step's
  // (rate x h)^2 again. The chaser's offset and the thrust turn at the same orbital rate.
  std::array<State, kMaxLevels> T, diagonal;
  midpoint_levels(initial_, Vec3::Zero(), h, kMaxLevels, T.data());
  extrapolate(T.data(), kMaxLevels, diagonal.data());
  const double rn = initial_.segment<3>(0).norm(), vn = initial_.segment<3>(3).norm();
  int chosen = kMaxLevels;
  for (int k = kMinLevels; k <= kMaxLevels; ++k) {
    const State d = diagonal[k - 1] - diagonal[k - 2];
    const double estimate = std::max(d.segment<3>(0).norm() / rn, d.segment<3>(3).norm() / vn);
    if (estimate <= kLevelTolerance) {
      chosen = k;
      break;
    }
  }
  levels_h_ = h;
  levels_ = chosen;
  return chosen;
}

void TwoBodyRelative::step(const Vec& u_lvlh, double dt) {
  require_shape(u_lvlh, 3, 1, "u");
  require_positive(dt, "dt");
  // A bounded number of sub-steps (the double-to-int conversion is undefined beyond int).
  if (!(dt / max_substep_ <= 1e6)) throw InvalidArgument("simulation.dt", "too long for the two-body truth's integrator");
  const int pieces = static_cast<int>(std::ceil(dt / max_substep_));
  const double h = dt / pieces;
  State y = packed();
  const Vec3 u = u_lvlh;
  const int levels = levels_for(h);
  for (int i = 0; i < pieces; ++i) y = gbs(y, u, h, levels);
  target_ = {y.segment<3>(0), y.segment<3>(3)};
  rho_ = y.segment<3>(6);
  rho_dot_ = y.segment<3>(9);
}

TwoBodyRelative::State TwoBodyRelative::packed() const {
  State y;
  y << target_.r, target_.v, rho_, rho_dot_;
  return y;
}

std::array<double, 12> TwoBodyRelative::state() const {
  std::array<double, 12> s;
  for (int i = 0; i < 3; ++i) {
    s[i] = target_.r(i);
    s[3 + i] = target_.v(i);
    s[6 + i] = rho_(i);
    s[9 + i] = rho_dot_(i);
  }
  return s;
}

void TwoBodyRelative::set_state(const std::array<double, 12>& s) {
  for (int i = 0; i < 3; ++i) {
    target_.r(i) = s[i];
    target_.v(i) = s[3 + i];
    rho_(i) = s[6 + i];
    rho_dot_(i) = s[9 + i];
  }
}

double orbital_energy(const GravityModel& g, const Kepler& b) {
  return 0.5 * b.v.squaredNorm() - g.mu / b.r.norm();
}

Vec3 angular_momentum(const Kepler& b) { return b.r.cross(b.v); }

}  // namespace snnctrl

#include "snnctrl/plant.hpp"

#include <algorithm>
#include <cmath>

#include "column_product.hpp"

namespace snnctrl {

Plant::Plant(const Scenario& s, std::uint64_t seed)
    : A_(s.model.A),
      B_(s.model.B),
      C_(s.model.C),
      dt_(s.dt),
      process_(s.noise.process),
      x_(s.x0),
      process_rng_(seed, Stream::PlantNoise),
      sensor_rng_(seed, Stream::SensorNoise) {
  if (process_ == ProcessNoiseModel::ZohSpectralDensity) {
    const auto d = zoh(A_, B_, dt_);
    Ad_ = d.Ad;
    Bd_ = d.Bd;
    Lq_ = psd_factor(process_noise_covariance(A_, s.noise.Q, dt_));
  } else {
    Lq_ = psd_factor(s.noise.Q);
  }
  Lr_ = psd_factor(s.noise.R);
  if (s.truth.kind == Truth::TwoBody) {
    // Scenario units are km; the orbit works in metres, like the relative state.
    GravityModel g{s.truth.mu * 1e9, s.truth.j2 ? kEarthJ2 : 0.0, s.truth.j2 ? kEarthRadius : 0.0};
    orbit_.emplace(g, orbit_at_periapsis(g.mu, s.truth.orbit_radius * 1e3, s.truth.eccentricity,
                                       s.truth.inclination_deg * M_PI / 180),
                   s.x0);
  }
  for (const auto& o : s.noise.outliers) {
    const long k = s.outlier_step(o);
    if (k < 0 || k > s.steps) continue;
    auto at = std::lower_bound(outlier_factors_.begin(), outlier_factors_.end(), std::make_pair(k, -HUGE_VAL));
    if (at == outlier_factors_.end() || at->first != k) at = outlier_factors_.insert(at, {k, 1.0});
    at->second *= o.factor;  // several outliers of one step multiply, in the order given
  }
}

Vec Plant::dynamics(const Vec& x, const Vec& u, const Vec& w) const { return A_ * x + B_ * u + w; }

void Plant::step(const Vec& u) {
  const long n = x_.size();
  if (orbit_) {
    // The nonlinear flow over dt, then the same ZOH process noise as the linear plant.
    orbit_->step(u, dt_);
    x_ = orbit_->x_lvlh() + Lq_ * process_rng_.normal_vector(n);
    orbit_->set_x_lvlh(x_);
  } else if (process_ == ProcessNoiseModel::ZohSpectralDensity) {
    step_zoh(u);
  } else {
    step_paper_code_rk4(u);
  }
  ++k_;
}

void Plant::step_paper_code_rk4(const Vec& u) {
  // Published code: RK4 of A x + B u + sqrt(Q) randn, a fresh draw in every stage.
  const long n = x_.size();
  if (!detail::column_order_product(A_) || !detail::column_order_product(B_) ||
      !detail::column_order_product(Lq_)) {  // Eigen's own order there: keep its expression
    const Vec k1 = dt_ * dynamics(x_, u, Lq_ * process_rng_.normal_vector(n));
    const Vec k2 = dt_ * dynamics(x_ + 0.5 * k1, u, Lq_ * process_rng_.normal_vector(n));
    const Vec k3 = dt_ * dynamics(x_ + 0.5 * k2, u, Lq_ * process_rng_.normal_vector(n));
    const Vec k4 = dt_ * dynamics(x_ + k3, u, Lq_ * process_rng_.normal_vector(n));
    x_ += (k1 + 2 * k2 + 2 * k3 + k4) / 6.0;
    return;
  }
  // The same over scratch arrays: f = (A x + B u) + Lq xi, k = dt f, each element the
  // operations of the Eigen expressions above in their order (tests/cpp/test_plant_rk4.cpp).
  rk4_scratch_.resize(9 * n);
  double *xi = rk4_scratch_.data(), *w = xi + n, *bu = w + n;
  detail::multiply_columns(B_, u.data(), bu);  // the same in every stage
  detail::paper_code_rk4(A_, x_.data(), bu + n, [&](int, const double* ax, double* k) {
    process_rng_.fill_normal(xi, n);  // a fresh draw in every stage, in stage order
    detail::multiply_columns(Lq_, xi, w);
    for (long i = 0; i < n; ++i) k[i] = dt_ * ((ax[i] + bu[i]) + w[i]);
  });
}

void Plant::step_zoh(const Vec& u) {
  const long n = x_.size();
  if (!detail::column_order_product(Ad_) || !detail::column_order_product(Bd_) ||
      !detail::column_order_product(Lq_)) {  // Eigen's own order there: keep its expression
    x_ = Ad_ * x_ + Bd_ * u + Lq_ * process_rng_.normal_vector(n);
    return;
  }
  // The same over scratch arrays: Eigen evaluates the sum of products as
  // ((Ad x) + (Bd u)) + (Lq xi), each product in its column order (tests/cpp/test_plant_steps.cpp).
  rk4_scratch_.resize(4 * n);
  double *xi = rk4_scratch_.data(), *ax = xi + n, *bu = ax + n, *w = bu + n;
  process_rng_.fill_normal(xi, n);
  detail::multiply_columns(Ad_, x_.data(), ax);
  detail::multiply_columns(Bd_, u.data(), bu);
  detail::multiply_columns(Lq_, xi, w);
  for (long i = 0; i < n; ++i) x_[i] = (ax[i] + bu[i]) + w[i];
}

Vec Plant::measure() {
  const auto at = std::lower_bound(outlier_factors_.begin(), outlier_factors_.end(), std::make_pair(k_, -HUGE_VAL));
  const double f = at != outlier_factors_.end() && at->first == k_ ? at->second : 1.0;
  const long p = C_.rows();
  // One output: Eigen takes dot products (f on Lr's entries, sums in its own order); from
  // 128 columns on it sums in column blocks. There, keep its expression.
  if (!detail::column_order_product(C_) || !detail::column_order_product(Lr_))
    return C_ * x_ + f * (Lr_ * sensor_rng_.normal_vector(p));
  // (C x) + ((Lr xi) f): Eigen's matrix-vector product takes f as its alpha, applied to
  // each finished sum, and adds that to the first product (tests/cpp/test_plant_steps.cpp).
  measure_scratch_.resize(3 * p);
  double *xi = measure_scratch_.data(), *cx = xi + p, *w = cx + p;
  sensor_rng_.fill_normal(xi, p);
  detail::multiply_columns(C_, x_.data(), cx);
  detail::multiply_columns(Lr_, xi, w);
  Vec z(p);
  for (long i = 0; i < p; ++i) z[i] = cx[i] + w[i] * f;
  return z;
}

Plant::State Plant::save() const {
  State s{x_, k_, process_rng_.state(), sensor_rng_.state(), {}};
  if (orbit_) s.orbit = orbit_->state();
  return s;
}

void Plant::save(ByteWriter& w) const {
  w.put(x_);
  w.put(k_);
  w.put(process_rng_.state());
  w.put(sensor_rng_.state());
  if (orbit_) w.raw(orbit_->state());
}

void Plant::load(ByteReader& r) {
  State s;
  r.get_like(s.x, x_, "plant x");
  r.get(s.k);
  if (s.k < 0 || s.k > (1L << 53))  // beyond 2^53 steps time is no longer exact (and ++k could overflow)
    throw InvalidArgument("state", "plant step index " + std::to_string(s.k) + " outside [0, 2^53]");
  r.get_rng(s.process_rng, "plant process noise");
  r.get_rng(s.sensor_rng, "plant sensor noise");
  if (orbit_) {
    r.raw(s.orbit);
    for (double v : s.orbit)
      if (!std::isfinite(v)) throw InvalidArgument("state", "plant orbit state is not finite");
  }
  restore(s);
}

void Plant::restore(const State& s) {
  x_ = s.x;
  k_ = s.k;
  process_rng_.set_state(s.process_rng);
  sensor_rng_.set_state(s.sensor_rng);
  if (orbit_) orbit_->set_state(s.orbit);
}

}  // namespace snnctrl

#include "snnctrl/closed_loop.hpp"

#include <chrono>
#include <cmath>

#include "snnctrl/loop_rules.hpp"

namespace snnctrl {

void check_divergence(const Scenario& s, const std::string& method, long k, const Vec& x, const Vec& xhat,
                      const Vec& u) {
  const double bound = divergence_bound(s);
  for (long i = 0; i < x.size(); ++i) {
    if (const char* why = state_divergence(x(i), bound)) throw SimulationDiverged(method, k, static_cast<int>(i), why);
    if (!std::isfinite(xhat(i))) throw SimulationDiverged(method, k, static_cast<int>(i), "estimate is not finite");
  }
  for (long i = 0; i < u.size(); ++i)
    if (!std::isfinite(u(i))) throw SimulationDiverged(method, k, static_cast<int>(i), "control is not finite");
}

namespace {

// Keeps the first `rows` recorded steps of a run that stopped early.
void truncate(SimulationResult& r, long rows) {
  r.t.conservativeResize(rows);
  for (Mat* m : {&r.x, &r.x_hat, &r.u, &r.z, &r.P_diag}) m->conservativeResize(rows, Eigen::NoChange);
  if (r.N > 0) {
    r.active_fraction.conservativeResize(rows);
    r.active_count.conservativeResize(rows);
    r.silenced_count.conservativeResize(rows);
  }
}

// The loop of simulate, recording into r; `recorded` counts the complete rows, so that
// a SimulationDiverged thrown from it leaves r usable up to there.
void run_loop(const Scenario& s, const std::string& method, std::uint64_t seed, const Progress& progress,
              long progress_every, SimulationResult& r, long& recorded) {
  s.validate();
  check_run_memory(s);  // before anything large is allocated
  auto ctrl = make_controller(s, method, seed);
  Plant plant(s, seed);
  const long K = s.steps, nx = s.model.nx(), nu = s.model.nu(), nz = s.model.nz();
  r.method = method;
  r.seed = seed;
  r.lqr_gain = ctrl->lqr_gain();
  r.state_scale = ctrl->state_scale();
  r.t = Vec::LinSpaced(K + 1, 0.0, K * s.dt);
  r.x.resize(K + 1, nx);
  r.x_hat.resize(K + 1, nx);
  r.u.resize(K + 1, nu);
  r.z.resize(K + 1, nz);
  r.P_diag.resize(K + 1, nx);
  const SpikeCodingNetwork* net = ctrl->network();
  if (net) {
    r.N = net->size();
    r.active_fraction = Vec::Zero(K + 1);
    r.active_count = Eigen::VectorXi::Zero(K + 1);
    r.silenced_count = Eigen::VectorXi::Zero(K + 1);
  }
  Vec z = plant.measure();
  Vec xhat, p_diag;  // kept over the steps
  for (long k = 0;; ++k) {
    bool saturated = false;
    const Vec u = ctrl->command(plant.x(), &saturated);
    if (saturated && k < K) ++r.saturated_steps;
    ctrl->estimate_into(xhat);
    ctrl->covariance_diagonal_into(p_diag);
    check_divergence(s, method, k, plant.x(), xhat, u);
    long where = 0;
    if (const char* why = estimator_divergence(*ctrl, z, xhat, p_diag, &where))
      throw SimulationDiverged(method, k, static_cast<int>(where), why);
    r.x.row(k) = plant.x().transpose();
    r.x_hat.row(k) = xhat.transpose();
    r.u.row(k) = u.transpose();
    r.z.row(k) = z.transpose();
    r.P_diag.row(k) = p_diag.transpose();
    recorded = k + 1;
    if (net && k > 0) {
      const auto& sp = net->last_spikes();
      r.active_count(k) = distinct_neurons(sp);
      r.active_fraction(k) = active_fraction(r.active_count(k), r.N);
      r.silenced_count(k) = r.N - net->n_active();
      for (int i : sp) {
        r.spike_steps.push_back(k);
        r.spike_neurons.push_back(i);
      }
    }
    if (k == K) break;
    if (progress && progress_every > 0 && k % progress_every == 0 && !progress(k, K))
      throw std::runtime_error("cancelled");
    plant.step(u);
    z = plant.measure();
    try {
      ctrl->update(z, u, s.reference(k), k + 1);
    } catch (const SimulationDiverged& e) {
      throw SimulationDiverged(method, e.step(), e.state(), e.why());  // name the method
    }
  }
}

}  // namespace

SimulationResult simulate(const Scenario& s, const std::string& method, std::uint64_t seed,
                          const Progress& progress, long progress_every, bool keep_diverged) {
  const auto t0 = std::chrono::steady_clock::now();
  SimulationResult r;
  long recorded = 0;
  try {
    run_loop(s, method, seed, progress, progress_every, r, recorded);
  } catch (const SimulationDiverged& e) {
    if (!keep_diverged) throw;
    truncate(r, recorded);
    r.diverged = true;
    r.diverged_step = e.step();
    r.diverged_state = e.state();
    r.diverged_message = e.what();
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace snnctrl

#include "snnctrl/stepping.hpp"

#include <cmath>

#include "snnctrl/loop_rules.hpp"
#include "snnctrl/scenario_io.hpp"

namespace snnctrl {

namespace {

void require_vector(const Vec& v, long n, const char* name) {
  if (v.size() != n)
    throw InvalidArgument(name, "expected " + std::to_string(n) + " entries, got " + std::to_string(v.size()));
  if (!v.allFinite()) throw InvalidArgument(name, "contains NaN or Inf");
}

const Scenario& validated(const Scenario& s) {
  s.validate();
  return s;
}

// What a saved state belongs to: restoring it elsewhere would mix shapes and streams.
// Built only when a state is taken or restored (the text holds the whole reference).
std::string identity(const Scenario& s, const std::string& role, std::uint64_t seed) {
  return "snnctrl step-wise state 2\n" + role + "\n" + std::to_string(seed) + "\n" + scenario_to_text(s);
}

std::string with_identity(const std::string& id, const std::string& bytes) {
  ByteWriter w;
  w.put(static_cast<long>(id.size()));
  return w.bytes() + id + bytes;
}

// The state bytes after the identity header, or an error naming `state`.
std::string strip_identity(const std::string& id, const std::string& blob) {
  ByteReader r(blob.data(), blob.size());
  long n = -1;
  r.get(n);
  const size_t head = sizeof(long);
  if (n != static_cast<long>(id.size()) || blob.size() < head + id.size() || blob.compare(head, id.size(), id) != 0)
    throw InvalidArgument("state", "was saved from a different scenario, method or seed");
  return blob.substr(head + id.size());
}

long step_counter(ByteReader& r, const char* what) {
  long k = 0;
  r.get(k);
  if (k < 0 || k > kMaxStepIndex)
    throw InvalidArgument("state", std::string(what) + " " + std::to_string(k) + " outside [0, 2^53]");
  return k;
}

// A state's bytes end with its last field: anything after it refuses the state.
void require_end(const ByteReader& r) {
  if (!r.done()) throw InvalidArgument("state", "trailing bytes");
}

}  // namespace

std::string Stepper::get_state() const {
  ByteWriter w;
  save(w);
  return with_identity(identity(*s_, role(), seed_), w.bytes());
}

void Stepper::set_state(const std::string& bytes) {
  const std::string body = strip_identity(identity(*s_, role(), seed_), bytes);
  ByteReader r(body.data(), body.size());
  load(r);
}

// --- plant ---------------------------------------------------------------------------

SteppingPlant::SteppingPlant(std::shared_ptr<const Scenario> s, std::uint64_t seed)
    : Stepper(std::move(s), seed), plant_(validated(*s_), seed), bound_(divergence_bound(*s_)) {
  z_ = plant_.measure();
  check();  // step 0: x0 beyond a divergence_limit below 1, a non-finite z[0]
}

void SteppingPlant::check() {
  const auto diverge = [&](long i, const char* why) {
    diverged_.emplace("plant", plant_.step_index(), static_cast<int>(i), why);
    throw *diverged_;
  };
  const Vec& x = plant_.x();
  for (long i = 0; i < x.size(); ++i)
    if (const char* why = state_divergence(x(i), bound_)) diverge(i, why);
  for (long i = 0; i < z_.size(); ++i)
    if (!std::isfinite(z_(i))) diverge(i, "measurement z is not finite");
}

const Vec& SteppingPlant::step(const Vec& u) {
  if (diverged_) throw *diverged_;
  require_vector(u, s_->model.nu(), "u");
  plant_.step(u);
  z_ = plant_.measure();
  check();
  return z_;
}

void SteppingPlant::save(ByteWriter& w) const {
  plant_.save(w);
  w.put(z_);
}

void SteppingPlant::load(ByteReader& r) {
  const Plant::State before = plant_.save();
  plant_.load(r);  // the plant's fields, each checked against it before any is written
  try {
    Vec z;
    r.get_like(z, z_, "plant z");
    require_end(r);
    for (long i = 0; i < plant_.x().size(); ++i)
      if (const char* why = state_divergence(plant_.x()(i), bound_))
        throw InvalidArgument("state", std::string("plant x: ") + why);
    z_ = std::move(z);
  } catch (...) {
    plant_.restore(before);  // a refused state leaves this instance as it was
    throw;
  }
  diverged_.reset();
}

// --- controller ----------------------------------------------------------------------

SteppingController::SteppingController(std::shared_ptr<const Scenario> s, const std::string& method,
                                       std::uint64_t seed)
    : Stepper(std::move(s), seed),
      bound_(divergence_bound(validated(*s_))),
      uses_x_true_(!method_info(method).spiking() && s_->feedback == Feedback::TrueState) {
  if (method_info(method).spiking())  // before the network's matrices are allocated
    check_memory(memory_estimate(*s_).network, "network.N", "the network", *s_, "lower network.N");
  ctrl_ = make_controller(*s_, method, seed);
  long where = 0;
  if (const char* why = estimator_fault(*ctrl_, Vec(), x_hat_, p_diag_, &where)) diverge(0, where, why);
}

void SteppingController::refuse_if_diverged() const {
  if (diverged_) throw *diverged_;
}

void SteppingController::diverge(long step, long state, const std::string& why) {
  diverged_.emplace(ctrl_->method(), step, static_cast<int>(state), why);
  throw *diverged_;
}

const char* SteppingController::estimator_fault(const Controller& c, const Vec& z, Vec& xhat, Vec& p_diag,
                                                long* where) const {
  c.estimate_into(xhat);
  c.covariance_diagonal_into(p_diag);
  if (const char* why = estimator_divergence(c, z, xhat, p_diag, where)) return why;
  for (long i = 0; i < xhat.size(); ++i)
    if (std::abs(xhat(i)) > bound_) {
      *where = i;
      return "|x_hat| exceeds divergence_limit";
    }
  return nullptr;
}

Vec SteppingController::control(const Vec* x_true, bool* saturated) {
  refuse_if_diverged();
  const long nx = s_->model.nx();
  if (uses_x_true_ && !x_true)
    throw InvalidArgument("x_true", "required with controller.feedback = 'true-state'");
  if (x_true) require_vector(*x_true, nx, "x_true");
  Vec u = x_true ? ctrl_->command(*x_true, saturated) : ctrl_->command(Vec::Zero(nx), saturated);
  for (long i = 0; i < u.size(); ++i)
    if (!std::isfinite(u(i))) diverge(k_, i, "control is not finite");
  return u;
}

void SteppingController::update(const Vec& z, const Vec& u, const Vec* x_ref) {
  refuse_if_diverged();
  require_vector(z, s_->model.nz(), "z");
  require_vector(u, s_->model.nu(), "u");
  if (x_ref) require_vector(*x_ref, s_->model.nx(), "x_ref");
  if (k_ >= kMaxStepIndex) throw InvalidArgument("k", "the step counter is at its limit 2^53");
  try {
    ctrl_->update(z, u, x_ref ? *x_ref : s_->reference(k_), k_ + 1);
  } catch (const SimulationDiverged& e) {
    ++k_;  // the step it diverged at, which the instance keeps
    diverge(e.step(), e.state(), e.why());  // name the method
  } catch (const InvalidArgument& e) {
    // The inputs passed the checks above: the controller's own numbers failed (a finite
    // but huge covariance whose flow overflows, found by the state fuzzer).
    ++k_;
    diverge(k_, -1, std::string("the estimator's numbers failed (") + e.what() + ")");
  }
  ++k_;
  long where = 0;
  if (const char* why = estimator_fault(*ctrl_, z, x_hat_, p_diag_, &where)) diverge(k_, where, why);
}

void SteppingController::save(ByteWriter& w) const {
  w.put(k_);
  ByteWriter cw;
  ctrl_->save(cw);
  w.put(std::vector<char>(cw.bytes().begin(), cw.bytes().end()));
}

void SteppingController::load(ByteReader& r) {
  const long k = step_counter(r, "controller step index");
  std::vector<char> blob;
  r.get(blob);
  require_end(r);
  std::unique_ptr<Controller> next = ctrl_->clone();  // a refused state leaves this instance as it was
  ByteReader cr(blob.data(), blob.size());
  next->load(cr);
  require_end(cr);
  // The restored estimator must pass the rules an update would apply, and give a finite
  // control where the control depends on it alone.
  Vec xhat, p_diag;
  long where = 0;
  if (const char* why = estimator_fault(*next, Vec(), xhat, p_diag, &where))
    throw InvalidArgument("state", std::string(why) + " (index " + std::to_string(where) + ")");
  if (!uses_x_true_ && !next->command(Vec::Zero(s_->model.nx())).allFinite())
    throw InvalidArgument("state", "gives a control that is not finite");
  ctrl_ = std::move(next);
  k_ = k;
  x_hat_ = std::move(xhat);
  p_diag_ = std::move(p_diag);
  diverged_.reset();
}

}  // namespace snnctrl

"""The spike code of the Kalman-gain networks (docs/theory.md section 10), checked against
an independent computation with scipy from the equations of that section, and its
behaviour: the spike-free limit is lqg, the automatic scale follows the units, the
chosen scale is reported, nothing falls back silently."""

import pathlib

import numpy as np
import pytest
import scipy.linalg as sla

import snnctrl

PLANTS = pathlib.Path(__file__).resolve().parents[2] / "examples" / "plants"
SHARE, ERROR_PER_JUMP = 0.04, 0.5  # docs/theory.md section 10


def plant(name, **overrides):
    return snnctrl.load_scenario(str(PLANTS / f"{name}.toml")).with_overrides(overrides)


def _square(v):
    v = np.asarray(v, float)
    return np.diag(v) if v.ndim == 1 else v


def _zoh(A, B, dt):
    n, m = B.shape
    E = sla.expm(np.block([[A, B], [np.zeros((m, n + m))]]) * dt)
    return E[:n, :n], E[:n, n:]


def _van_loan(A, Q, dt):
    n = A.shape[0]
    F = sla.expm(np.block([[-A, Q], [np.zeros((n, n)), A.T]]) * dt)
    return F[n:, n:].T @ F[:n, n:]


def scipy_jump(sc):
    """The tolerated jump per state, from the section's equations with scipy only."""
    cfg = sc.config
    A, B, C = (np.atleast_2d(np.asarray(m, float)) for m in (sc.A, sc.B, sc.C))
    n = A.shape[0]
    Q, R = _square(cfg["noise"]["Q"]), _square(cfg["noise"]["R"])
    Qc, Rc = _square(cfg["controller"]["Qc"]), _square(cfg["controller"]["Rc"])
    dt = sc.dt
    K = np.linalg.solve(Rc, B.T @ sla.solve_continuous_are(A, B, Qc, Rc))
    Ad, Bd = _zoh(A, B, dt)
    Qd = _van_loan(A, Q, dt)
    Pp = sla.solve_discrete_are(Ad.T, C.T, Qd, R)  # steady prior covariance
    L = Pp @ C.T @ np.linalg.inv(C @ Pp @ C.T + R)
    I, Z = np.eye(n), np.zeros((n, n))
    Px, Pu, Pz = (I - L @ C) @ Ad, (I - L @ C) @ Bd, L
    M = np.block([[Ad, -Bd @ K, Z], [Pz @ C @ Ad, Px - Pu @ K - Pz @ C @ Bd @ K, I], [Z, Z, Z]])
    Gw = np.vstack([I, Pz @ C, Z])
    Gn = np.vstack([np.zeros((n, C.shape[0])), Pz, np.zeros((n, C.shape[0]))])
    var = np.diag(sla.solve_discrete_lyapunov(M, Gw @ Qd @ Gw.T + Gn @ R @ Gn.T))[:n]
    # range: the noise-free LQR loop from x0, and |xhat0|
    x0 = np.asarray(cfg["simulation"]["x0"], float)
    xhat0 = np.asarray(cfg["simulation"]["xhat0"] or x0, float)
    Phi = sla.expm((A - B @ K) * dt)
    rng, x = np.maximum.reduce([abs(x0), abs(xhat0), abs(x0 - xhat0)]), x0.copy()
    for _ in range(sc.steps):
        x = Phi @ x
        rng = np.maximum(rng, abs(x))
    jump = np.empty(n)
    for j in range(n):
        g = np.zeros(3 * n)
        g[n + j], g[2 * n + j] = -1.0, 1.0
        per_unit = np.diag(sla.solve_discrete_lyapunov(M, np.outer(g, g)))[:n]
        worst = np.min(var / per_unit)
        jump[j] = min(np.sqrt(SHARE / (n * ERROR_PER_JUMP**2) * worst), max(rng[j], np.sqrt(var[j])))
    return jump


@pytest.mark.parametrize("name", ["cartpole", "two_mass_spring", "dc_motor"])
def test_auto_scale_equals_an_independent_scipy_computation(name):
    sc = plant(name)  # state_scale = "auto", D_scale 0.25
    # the scale is the jump over the RMS decoder entry, rounded down to a power of two
    assert np.array_equal(sc.state_scale, 2.0 ** np.floor(np.log2(scipy_jump(sc) / 0.25)))


def test_an_unset_scale_is_auto_for_snn_lqg_and_one_for_the_paper_methods():
    sc = plant("cartpole", **{"network.state_scale": None})
    auto = plant("cartpole").state_scale
    assert np.allclose(snnctrl.simulate(sc, "snn-lqg", seed=0).state_scale, auto, rtol=1e-12)
    # (the MSIF cannot stabilise the cart-pole: the run stops, its scale is still reported)
    assert np.array_equal(snnctrl.simulate(sc, "snn-lqr-msif", seed=0, keep_diverged=True).state_scale, np.ones(4))
    assert snnctrl.simulate(sc, "lqg", seed=0).state_scale.size == 0
    summary = snnctrl.simulate(sc, "snn-lqg", seed=0).summary()
    assert np.allclose(summary["state_scale"], auto) and summary["worst_step_spikes"] >= 1


def test_the_spike_free_limit_of_snn_lqg_is_lqg():
    # The slow weights carry lqg's sampled one-step map exactly: as the spikes shrink, the
    # decoded estimate converges to lqg's.
    base = plant("dc_motor", **{"simulation.t_final": 2.0, "simulation.t_avg": 1.0})
    lqg = snnctrl.simulate(base, "lqg", seed=3).x_hat
    errs = []
    for shrink in (1.0, 0.1, 0.01):
        sc = base.with_overrides({"network.state_scale": list(base.state_scale * shrink), "network.N": 400})
        r = snnctrl.simulate(sc, "snn-lqg", seed=3)
        errs.append(np.max(np.abs(r.x_hat - lqg) / np.max(np.abs(lqg), axis=0)))
    assert errs[1] < 0.3 * errs[0] and errs[2] < 0.3 * errs[1], errs


def test_auto_never_falls_back_silently():
    with pytest.raises(snnctrl.ScenarioError, match="network.state_scale"):
        plant("two_mass_spring", **{"noise.Q": [0.0, 0.0, 0.0, 0.0]})  # marginal modes, no process noise
    with pytest.raises(snnctrl.ScenarioError, match="simulation.dt"):
        plant("dc_motor", **{"simulation.dt": 0.5, "controller.Qc": [1e6, 1e4]})  # unstable when sampled


def test_the_decoder_spread_reaches_a_large_initial_error_without_the_spike_cap():
    # 10^4 sensor-noise levels away: the spread code crosses it in a few spikes a step,
    # the unspread one needs thousands at once (and stops at the cap).
    far = plant("cartpole", **{"simulation.x0": [50.0, 0.0, 0.05, 0.0], "simulation.t_final": 2.0, "simulation.t_avg": 1.0, "simulation.t_avg": 1.0,
                               "network.N": 300})
    r = snnctrl.simulate(far, "snn-lqg", seed=0)
    assert r.diverged is None and r.worst_step_spikes < 300
    flat = far.with_overrides({"network.decoder_spread": "none"})
    assert snnctrl.simulate(flat, "snn-lqg", seed=0, keep_diverged=True).worst_step_spikes > r.worst_step_spikes


def test_a_run_stopped_at_its_first_step_has_defined_summaries():
    sc = plant("cartpole", **{"network.max_spikes_per_step": 1, "network.decoder_spread": "none",
                              "simulation.x0": [5.0, 0.0, 0.05, 0.0]})
    r = snnctrl.simulate(sc, "snn-lqg", seed=0, keep_diverged=True)
    assert r.diverged is not None and r.diverged["step"] == 1
    assert np.isnan(r.spike_fraction) and np.isnan(r.spikes_per_step) and np.isnan(r.saturated_share)
    assert r.summary()["diverged"]["step"] == 1


ZOO = PLANTS.parent / "zoo"


@pytest.mark.parametrize("path", sorted(ZOO.glob("*.toml")), ids=lambda p: p.stem)
def test_snn_lqg_meets_the_goal_on_the_zoo(path):
    # The goal, on 3 seeds here (docs/custom-plant.md has the 10-seed table): within
    # 1.10 x lqg on every state (mean of paired per-seed ratios) at <= 1 % of possible
    # spikes, N = 400, every network key at its default, never at the spike cap.
    sc = snnctrl.load_scenario(str(path))  # every zoo plant is solved in its SI units
    ratios, shares = [], []
    for seed in range(3):
        base = snnctrl.simulate(sc, "lqg", seed=seed).avg_abs_state
        r = snnctrl.simulate(sc, "snn-lqg", seed=seed)
        ratios.append(r.avg_abs_state / base)
        shares.append(r.spike_fraction)
        assert r.worst_step_spikes < 4 * sc.N + 100
    assert np.all(np.mean(ratios, axis=0) <= 1.10), np.mean(ratios, axis=0)
    assert np.mean(shares) <= 0.01


def test_the_rendezvous_from_10_km_follows_lqg_after_its_transient():
    sc = snnctrl.load_scenario("rendezvous")
    x0 = [v * 10000.0 / 70.0 for v in sc.config["simulation"]["x0"]]  # 10 km out, 10^5 sensor-noise levels
    far = sc.with_overrides({"simulation.x0": x0, "simulation.xhat0": x0, "network.N": 400})
    for seed in (0, 1):
        ratio = snnctrl.simulate(far, "snn-lqg", seed=seed).avg_abs_state / snnctrl.simulate(far, "lqg", seed=seed).avg_abs_state
        assert np.all(ratio <= 1.10), ratio


@pytest.mark.parametrize("name", ["cartpole", "two_mass_spring", "dc_motor", "quadrotor_axis"])
def test_auto_gives_the_same_spikes_in_other_units(name):
    # x' = T x with T powers of two (from 2^-20 to 2^20): the automatic scale moves by T
    # exactly and the network's coordinates are the same. The spikes are then the same over
    # the whole run, except where the plant's own rounding in the new units (its ZOH, the
    # LQR's sign iteration) grows: the unstable cart-pole keeps them equal for the first
    # half of its run and then follows the same statistics.
    sc = plant(name)
    rng = np.random.default_rng(5)
    ref = snnctrl.simulate(sc, "snn-lqg", seed=4)
    for _ in range(2):
        t = 2.0 ** rng.integers(-20, 21, size=sc.nx).astype(float)
        moved = snnctrl.change_state_units(sc, t)
        assert np.array_equal(moved.state_scale, t * sc.state_scale)
        r = snnctrl.simulate(moved, "snn-lqg", seed=4)
        upto = sc.steps // 2 if name == "cartpole" else sc.steps + 1
        mine, theirs = r.spike_steps < upto, ref.spike_steps < upto
        assert np.array_equal(r.spike_steps[mine], ref.spike_steps[theirs])
        assert np.array_equal(r.spike_neurons[mine], ref.spike_neurons[theirs])
        np.testing.assert_allclose(r.avg_abs_state / t, ref.avg_abs_state, rtol=0.05 if name == "cartpole" else 1e-9)

"""Extreme but valid numbers (docs/reliability.md, issue 30, items 8 and 9).

* Any initial covariance P0 from 1e-12 to 1e50: the covariances stay symmetric positive
  semidefinite and the run is as good as with a moderate P0, or the scenario is refused
  with a message naming simulation.P0 (the published code's RK4 Riccati step).
* A stiff stable plant (A = diag(-1e6, -1)) at a coarse dt = 0.1: the exact discretisation
  of the truth and of its process noise, every method finite, the noise reproducible.
"""

import numpy as np
import pytest
from scipy.linalg import expm

import snnctrl
from snnctrl import ScenarioError, SimulationDiverged, _core

P0_RANGE = (1e-12, 1e-6, 1.0, 1e8, 1e20, 1e35, 1e50)
CORRECTED = ("workbench", "rendezvous", "workbench-scaled", "workbench-low-noise")
NON_SPIKING = ("lqg", "lqr-msif", "lqr-sif")


def with_p0(preset, p0, **over):
    sc = snnctrl.load_scenario(preset)
    return sc.with_overrides({"simulation.P0": (np.eye(sc.nx) * p0).tolist(), **over})


@pytest.mark.parametrize("preset", CORRECTED)
@pytest.mark.parametrize("p0", P0_RANGE)
def test_any_p0_keeps_the_covariance_psd_and_the_run_accurate(preset, p0):
    nominal = snnctrl.simulate(preset, "lqg", seed=0).avg_abs_state
    r = snnctrl.simulate(with_p0(preset, p0), "lqg", seed=0)
    assert np.isfinite(r.P_diag).all()
    assert (r.P_diag >= 0).all(), f"P_diag negative on {int((r.P_diag < 0).any(axis=1).sum())} steps"
    # The averaged error (after t_avg) forgets P0: within 25 % of the preset's own P0.
    np.testing.assert_allclose(r.avg_abs_state, nominal, rtol=0.25)


@pytest.mark.parametrize("method", NON_SPIKING + ("snn-lqr-msif",))
def test_huge_p0_every_method_stays_psd(method):
    r = snnctrl.simulate(with_p0("workbench", 1e50), method, seed=0)
    assert np.isfinite(r.P_diag).all() and (r.P_diag >= 0).all()


def test_huge_p0_workbench_lqg_matches_the_issue_numbers():
    # Issue 30: P_diag negative on 999 of 1000 steps and an averaged error of 109 / 13.7.
    r = snnctrl.simulate(with_p0("workbench", 1e50), "lqg", seed=0)
    assert (r.P_diag < 0).any(axis=1).sum() == 0
    assert r.avg_abs_state[1] < 0.03 and r.avg_abs_state[0] < 0.06


@pytest.mark.parametrize("preset", ("workbench-paper-code", "rendezvous-paper-code"))
def test_paper_code_rk4_refuses_a_p0_its_step_cannot_take(preset):
    with pytest.raises(ScenarioError, match=r"simulation\.P0: too large for estimator\.integrator = "
                                            r"\"paper-code-rk4\": dt \|C\^T Rc\^-1 C\| \|P0\| = .* > 1"):
        with_p0(preset, 1e50)
    for p0 in (1e-12, 1e-4):  # what the step takes still runs, PSD
        r = snnctrl.simulate(with_p0(preset, p0), "lqg", seed=0)
        assert (r.P_diag >= 0).all() and np.isfinite(r.P_diag).all()
    # The published code's own P0 is far inside the limit: the preset itself loads.
    snnctrl.load_scenario(preset)


def test_a_p0_exactly_at_the_limit_of_the_rk4_step_is_accepted():
    sc = snnctrl.load_scenario("workbench-paper-code")
    R = np.atleast_2d(sc.config["noise"]["R"])
    C = np.asarray(sc._core.C)
    S = C.T @ np.linalg.inv(R) @ C
    p0 = 1.0 / (sc.dt * np.linalg.norm(S, 2))  # dt |S| |P0| = 1
    r = snnctrl.simulate(with_p0("workbench-paper-code", p0 * (1 - 1e-9)), "lqg", seed=0)
    assert (r.P_diag >= 0).all()
    with pytest.raises(ScenarioError, match="simulation.P0"):
        with_p0("workbench-paper-code", p0 * 1.01)


# --------------------------------------------------------------------- stiff plants
STIFF_A = [[-1e6, 0.0], [0.0, -1.0]]
STIFF_RUNS = ("lqg", "lqr-msif", "lqr-sif", "snn-msif+lqr", "snn-lqg", "snn-kf+lqr")  # finite (the other: below)


def stiff(q=(0.0, 0.0), dt=0.1, **over):
    sc = snnctrl.load_scenario("workbench")
    cfg = {"model.kind": "custom", "model.A": STIFF_A, "model.B": [[1.0], [1.0]], "model.C": [[1.0, 1.0]],
           "simulation.dt": dt, "simulation.t_final": 10.0, "simulation.t_avg": 6.0,
           "noise.Q": np.diag(q).tolist()}
    cfg.update(over)
    return sc.with_overrides(cfg)


def test_the_process_noise_covariance_of_a_stiff_plant_is_exact():
    q1, q2, dt = 2.0, 0.5, 0.1
    Qd = _core.process_noise_covariance(np.array(STIFF_A), np.diag([q1, q2]), dt)
    want = np.diag([q1 * (1 - np.exp(-2e6 * dt)) / 2e6, q2 * (1 - np.exp(-2 * dt)) / 2])
    np.testing.assert_allclose(Qd, want, rtol=1e-10, atol=0)  # 18 doublings: a few hundred eps
    # Coupled too: against the closed form of a diagonalisable A = V L V^-1,
    # Qd = V [W_ij (e^{(l_i + l_j) dt} - 1) / (l_i + l_j)] V^T with W = V^-1 Q V^-T.
    A = np.array([[-1e3, 10.0], [0.0, -0.5]])
    Q = np.array([[1.0, 0.2], [0.2, 0.3]])
    lam, V = np.linalg.eig(A)
    Vi = np.linalg.inv(V)
    W = Vi @ Q @ Vi.T
    lsum = lam[:, None] + lam[None, :]
    ref = V @ (W * np.expm1(lsum * 1.0) / lsum) @ V.T
    np.testing.assert_allclose(_core.process_noise_covariance(A, Q, 1.0), ref, rtol=1e-10, atol=1e-16)


@pytest.mark.parametrize("q", [(0.0, 0.0), (1e-2, 1e-4)])
@pytest.mark.parametrize("method", snnctrl.methods())
def test_a_stiff_stable_plant_runs_at_dt_0_1_with_every_method(method, q):
    # The truth runs for every method, and so do the estimators that integrate exactly and
    # the spiking Kalman filters (lqg's sampled map, spikes spread over the range); the
    # paper's Fig. 3 network (its dynamics hold A with one decoder scale: the spike cap at
    # step 1) may stop with its own named divergence, never the truth's.
    try:
        r = snnctrl.simulate(stiff(q), method, seed=3)
    except SimulationDiverged as exc:
        assert method not in STIFF_RUNS and "true state" not in str(exc), exc
        return
    assert np.isfinite(r.x).all() and np.isfinite(r.x_hat).all()
    assert np.abs(r.x[-1]).max() < 0.1  # regulated


def test_the_stiff_truth_is_the_exact_zoh():
    r = snnctrl.simulate(stiff(), "lqr-msif", seed=0)  # Q = 0: the truth is deterministic
    A, B, dt = np.array(STIFF_A), np.array([[1.0], [1.0]]), 0.1
    M = np.zeros((3, 3))
    M[:2, :2], M[:2, 2:] = A * dt, B * dt
    E = expm(M)
    Ad, Bd = E[:2, :2], E[:2, 2:]
    pred = (Ad @ r.x[:-1].T + Bd @ r.u[:-1].T).T if r.u.shape[0] == r.x.shape[0] else (Ad @ r.x[:-1].T + Bd @ r.u.T).T
    np.testing.assert_allclose(r.x[1:], pred, rtol=1e-10, atol=1e-12)


def test_the_stiff_process_noise_is_reproducible():
    a = snnctrl.simulate(stiff((1e-2, 1e-4)), "lqg", seed=5)
    b = snnctrl.simulate(stiff((1e-2, 1e-4)), "lqg", seed=5)
    c = snnctrl.simulate(stiff((1e-2, 1e-4)), "lqg", seed=6)
    assert np.array_equal(a.x, b.x) and not np.array_equal(a.x, c.x)

"""The Riccati solvers do not depend on the state units: random diagonal unit changes
x' = T x on stiff plants in SI, checked against scipy and python-control, and the closed
loops of change_state_units; the presets' solutions keep their bits."""

import functools
import json
import pathlib

import control
import numpy as np
import pytest
import scipy.linalg as sl

import snnctrl
from riccati_cases import REFERENCE, solve_all
from stiff_plants import PLANTS, matrices

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples" / "plants"
UNIT_CHANGES = 4  # random T per plant


def example(name):
    """An example plant's scenario as a dict (its TOML, through the public loader)."""
    return snnctrl.load_scenario(str(EXAMPLES / f"{name}.toml")).config


ALL_PLANTS = {**{k: f() for k, f in PLANTS.items()},
              **{k: example(k) for k in ("dc_motor", "two_mass_spring", "cartpole")}}


def random_units(rng, n):
    """Diagonal of T, log-uniform in 1e-6 .. 1e6."""
    return 10.0 ** rng.uniform(-6, 6, size=n)


def filter_problem(cfg):
    """(A^T, C^T, Q, R dt): the Kalman-Bucy steady-state Riccati equation as an LQR."""
    A, _, C, Q, R, _, _ = matrices(cfg)
    return A.T, C.T, Q, R * cfg["simulation"]["dt"]


def lqr_problem(cfg):
    A, B, _, _, _, Qc, Rc = matrices(cfg)
    return A, B, Qc, Rc


def in_units(cfg, t):
    """The plant's matrices in the units x' = T x (numpy, independent of change_state_units)."""
    A, B, C, Q, R, Qc, Rc = matrices(cfg)
    Ti = 1 / t
    sym = lambda M: (M + M.T) / 2  # noqa: E731
    out = {k: v for k, v in cfg.items()}
    out["model"] = {"kind": "custom", "A": (t[:, None] * A * Ti).tolist(), "B": (t[:, None] * B).tolist(),
                    "C": (C * Ti).tolist()}
    out["noise"] = {**cfg["noise"], "Q": sym(t[:, None] * Q * t).tolist()}
    out["controller"] = {**cfg["controller"], "Qc": sym(Ti[:, None] * Qc * Ti).tolist()}
    return out


def assert_columns_close(actual, expected, rtol, what):
    """Column by column relative to the column's norm (a column carries one state's units)."""
    actual, expected = np.atleast_2d(actual), np.atleast_2d(expected)
    for j in range(expected.shape[1]):
        err = np.linalg.norm(actual[:, j] - expected[:, j])
        assert err <= rtol * np.linalg.norm(expected[:, j]), f"{what}: state {j}: relative error {err / np.linalg.norm(expected[:, j]):.2e}"


def zoh(A, B, dt):
    """Exact zero-order-hold discretisation (scipy's expm of the augmented matrix)."""
    n, m = B.shape
    E = sl.expm(np.block([[A, B], [np.zeros((m, n + m))]]) * dt)
    return E[:n, :n], E[:n, n:]


def unit_free_residual(A, B, Q, R, S):
    """max |res_ij| / max(mag_ij, sqrt(mag_ii mag_jj)), mag the sum of the terms' magnitudes (the core's test)."""
    G = B @ np.linalg.solve(R, B.T)
    res = A.T @ S + S @ A - S @ G @ S + Q
    mag = abs(A.T) @ abs(S) + abs(S) @ abs(A) + abs(S) @ abs(G) @ abs(S) + abs(Q)
    d = np.sqrt(np.diag(mag))
    return (abs(res) / np.maximum(mag, np.outer(d, d))).max()


def kalman_gain(problem):
    A, B, Q, R = problem
    return snnctrl.lqr(A, B, Q, R)[0].T  # L = P C^T Rc^-1 = K^T of the dual LQR


def scipy_gain(problem):
    A, B, Q, R = problem
    return np.linalg.solve(R, B.T @ sl.solve_continuous_are(A, B, Q, R))


@functools.lru_cache(maxsize=1)
def solved_now():
    return solve_all()


@pytest.mark.parametrize("label", sorted(json.loads(REFERENCE.read_text())))
def test_presets_riccati_solutions_keep_their_bits(label):
    """K, S of each preset's LQR and filter Riccati equation and the auto state scale, bit for bit
    as recorded from the solver before the unit-free path (tests/python/riccati_cases.py)."""
    assert solved_now()[label] == json.loads(REFERENCE.read_text())[label]


@pytest.mark.parametrize("name", sorted(ALL_PLANTS))
def test_gains_transform_with_the_units_and_equal_scipy(name):
    cfg = ALL_PLANTS[name]
    rng = np.random.default_rng(sorted(ALL_PLANTS).index(name))
    K = snnctrl.lqr(*lqr_problem(cfg))[0]
    L = kalman_gain(filter_problem(cfg))
    # scipy's own unit-free residual reaches 1e-7 here (the SI DC motor's filter; ours: 4e-16)
    assert_columns_close(K, scipy_gain(lqr_problem(cfg)), 1e-6, "K vs scipy")
    assert_columns_close(L.T, scipy_gain(filter_problem(cfg)), 1e-6, "L vs scipy")
    for _ in range(UNIT_CHANGES):
        t = random_units(rng, K.shape[1])
        moved = in_units(cfg, t)
        Kt = snnctrl.lqr(*lqr_problem(moved))[0]
        Lt = kalman_gain(filter_problem(moved))
        assert_columns_close(Kt * t, K, 1e-9, f"K' T = K, T = {t}")            # K' = K T^-1
        assert_columns_close((Lt / t[:, None]).T, L.T, 1e-9, f"L' = T L, T = {t}")
        # scipy in these units loses up to 4e-5 (the spacecraft's filter) or fails; ours is
        # held to the core's acceptance bound (1e-11), checked here in numpy
        for problem in (lqr_problem(moved), filter_problem(moved)):
            assert unit_free_residual(*problem, snnctrl.lqr(*problem)[1]) < 1e-11


@pytest.mark.parametrize("name", ["pneumatic", "spacecraft", "dc_motor", "two_mass_spring"])
def test_dlqr_matches_scipy_and_python_control_in_any_units(name):
    cfg = ALL_PLANTS[name]
    A, B, _, _, _, Qc, Rc = matrices(cfg)
    dt = cfg["simulation"]["dt"]
    Ad, Bd = zoh(A, B, dt)
    rng = np.random.default_rng(7)
    K, S, E = snnctrl.dlqr(Ad, Bd, Qc * dt, Rc * dt)
    K2, S2, E2 = control.dlqr(Ad, Bd, Qc * dt, Rc * dt)
    assert_columns_close(K, K2, 1e-8, "K vs control.dlqr")
    np.testing.assert_allclose(S, sl.solve_discrete_are(Ad, Bd, Qc * dt, Rc * dt), rtol=1e-7,
                               atol=1e-9 * np.abs(S).max())
    assert np.all(np.abs(E) < 1)
    np.testing.assert_allclose(np.sort_complex(E), np.sort_complex(np.asarray(E2)), rtol=1e-7, atol=1e-9)
    for _ in range(UNIT_CHANGES):
        t = random_units(rng, A.shape[0])
        Kt = snnctrl.dlqr(t[:, None] * Ad / t, t[:, None] * Bd, (Qc * dt) / t[:, None] / t, Rc * dt)[0]
        assert_columns_close(Kt * t, K, 1e-9, f"discrete K' T = K, T = {t}")


def test_refusals_name_the_cause_in_any_units():
    oscillator = {"model": {"kind": "custom", "A": [[0.0, 1.0], [-1.0, 0.0]], "B": [0.0, 1.0], "C": [1.0, 0.0]},
                  "simulation": {"dt": 0.01, "t_final": 0.1, "x0": [1.0, 0.0], "P0": [0.1, 0.1]},
                  "noise": {"Q": [1e-4, 1e-4], "R": [1e-4]}, "controller": {"Qc": [0.0, 0.0], "Rc": [1.0]}}
    sc = snnctrl.Scenario(oscillator)
    for moved in (sc, snnctrl.change_state_units(sc, [1e6, 1e-6])):
        with pytest.raises(ValueError, match=r"controller.Qc: the mode lambda = .* lies on the imaginary axis and Q "
                                             r"does not weight it: no stabilising Riccati solution"):
            snnctrl.simulate(moved, "lqg", seed=0)
    with pytest.raises(ValueError, match=r"Q: the mode lambda = .* lies on the unit circle"):
        snnctrl.dlqr([[0.0, -1.0], [1.0, 0.0]], [0.0, 1.0], np.zeros((2, 2)), [[1.0]])
    with pytest.raises(ValueError, match=r"A, B: the pair \(A, B\) is not stabilisable"):
        snnctrl.dlqr([[2.0, 0.0], [0.0, 0.5]], [0.0, 1.0], np.eye(2), [[1.0]])
    with pytest.raises(ValueError, match="R: must be positive definite"):
        snnctrl.dlqr(np.eye(2) * 0.5, [0.0, 1.0], np.eye(2), [[0.0]])


def test_dlqr_solves_a_strongly_unstable_badly_scaled_problem():
    """The doubling alone left this one unsolved (A^(2^k) grows before it shrinks); scipy solves it."""
    case = json.loads((REFERENCE.parent / "dare_strongly_unstable.json").read_text())
    A, B, Q, R = (np.array([[float.fromhex(v) for v in row] for row in case[k]]) for k in "ABQR")
    K, S, E = snnctrl.dlqr(A, B, Q, R)
    assert np.all(np.abs(E) < 1)
    K2 = control.dlqr(A, B, Q, R)[0]
    assert_columns_close(K, K2, 1e-6, "K vs control.dlqr")

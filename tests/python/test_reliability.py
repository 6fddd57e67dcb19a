"""Hostile and careless input (docs/reliability.md): wrongly typed values, values that
overflow, deep nesting, text injection through strings, non-finite estimators. Each is
one clear error naming the key (or a SimulationDiverged naming the step), never a
traceback of another kind or a silently wrong run."""

import datetime

import numpy as np
import pytest

import snnctrl
from snnctrl import ScenarioError, SimulationDiverged


def wb(preset="workbench", **over):
    return snnctrl.load_scenario(preset).with_overrides(over)


@pytest.mark.parametrize("value", ["false", "no", "0", "off", 0, 1, 0.0, [False], {"x": 1},
                                   datetime.datetime(2020, 1, 1), None])
def test_flags_take_only_booleans(value):
    with pytest.raises(ScenarioError, match="estimator.noisy_prediction: (expected true or false|cannot read)"):
        wb(**{"estimator.noisy_prediction": value})


@pytest.mark.parametrize("key, value, needle", [
    ("simulation.dt", True, "simulation.dt: expected a number, got bool"),
    ("simulation.dt", "0.01", "simulation.dt: expected a number, got string"),
    ("network.lambda", "1e3", "network.lambda: expected a number, got string '1e3'"),
    ("network.N", 2**31, "network.N: integer 2147483648 out of range"),
    ("network.N", -(2**63) - 1, "network.N"),
    ("network.N", 1e19, "network.N"),
    ("network.lambda", 10**400, "network.lambda"),
    ("network.lambda", -10**400, "network.lambda"),
    ("network.mu", float("nan"), "network.mu"),
    ("simulation.t_final", 1e308, "simulation.t_final"),
    ("simulation.dt", 5e-324, "simulation.t_final"),
    ("simulation.dt", 1e308, "simulation"),
    ("simulation.t_final", float("inf"), "simulation.t_final"),
    ("simulation.x0", [10**400, 0], "simulation.x0"),
    ("faults.outliers", [{"t": 0.5, "factor": 10**400}], "faults.outliers"),
    ("faults.silencing", [{"t": 0.5, "neurons": [2**40]}], "faults.silencing\\[0\\].neurons"),
])
def test_out_of_range_values_are_one_error_naming_the_key(key, value, needle):
    with pytest.raises(ScenarioError, match=needle):
        wb(**{key: value})


def test_deeply_nested_values_are_an_error_not_a_crash():
    deep = 0.0
    for _ in range(100000):
        deep = [deep]
    with pytest.raises(ScenarioError, match="simulation.x0: nested deeper than"):
        wb(**{"simulation.x0": deep})
    toml = "name = 'x'\n[simulation]\nx0 = " + "[" * 5000 + "]" * 5000 + "\n"
    with pytest.raises(ScenarioError, match="not valid TOML|nested"):
        snnctrl.Scenario.from_toml(toml)


def test_a_run_that_cannot_fit_in_memory_is_refused_with_the_estimate():
    sc = wb(**{"simulation.dt": 1e-9, "simulation.t_final": 900.0})  # 9e11 steps
    with pytest.raises(ValueError, match=r"simulation: the run needs at least [0-9.e+]+ GB of memory"):
        snnctrl.simulate(sc, "lqg", seed=0)


def test_names_are_kept_whole_and_cannot_inject_lines():
    sc = snnctrl.Scenario({**wb().config, "name": 'demo "two" words'})
    text = sc.to_text()
    assert 'name "demo \\x22two\\x22 words"\n' in text
    assert snnctrl._core.Scenario.from_text(text).to_text() == text
    with pytest.raises(ScenarioError, match="name: contains a control character"):
        snnctrl.Scenario({**wb().config, "name": "demo\nsilencing 0.5 0.9 0"})
    with pytest.raises(ScenarioError, match="description: contains a control character"):
        snnctrl.Scenario({**wb().config, "description": "a\x00b"})


def test_the_text_form_refuses_what_it_did_not_write():
    text = wb().to_text()
    bad = [text.replace("\nnetwork.N ", "\nnetwork.N 1e3 #"), text + "silencing 0.5 0.9 0\n",
           text.replace("# snnctrl scenario v2", "# snnctrl scenario v1"), text + "network.N 5\n",
           # an empty vector in another shape than the writer's "0 1" (found by the fuzzer)
           text.replace("\nnetwork.state_scale 0 1\n", "\nnetwork.state_scale 0 2147483648\n"),
           text.replace("\noutliers 2 0\n", "\noutliers 2147483648 0\n")]
    assert "\noutliers 2 0\n" in text
    assert "\nnetwork.state_scale 0 1\n" in text
    for t in bad:
        with pytest.raises(ValueError):
            snnctrl._core.Scenario.from_text(t)


@pytest.mark.parametrize("method", snnctrl.methods())
def test_non_finite_estimator_is_divergence_for_every_method(method):
    # the first issue's case: the paper-code workbench with the density "R*dt" blew up P (three
    # of the five methods "succeeded" with NaN/Inf covariances and a silent network). Its RK4
    # Riccati step cannot take that P0 (dt |S| |P0| = 20): refused before any run now.
    with pytest.raises(ScenarioError, match=r"simulation\.P0: too large for estimator\.integrator"):
        wb("workbench-paper-code", **{"estimator.measurement_density": "R*dt"})
    # A covariance that overflows in the run (a process noise density of 1e200) still diverges.
    sc = wb("workbench-paper-code", **{"noise.Q": [[1e200, 0], [0, 1e200]], "simulation.divergence_limit": 1e300,
                                       "simulation.t_final": 2.0, "simulation.t_avg": 0.0})
    with pytest.raises(SimulationDiverged, match=r"step \d+, state \d+: estimator covariance P is not finite") as info:
        snnctrl.simulate(sc, method, seed=0)
    assert 0 < info.value.step < 10


def test_a_lost_covariance_of_a_stiff_kalman_bucy_flow_is_divergence():
    # A stiff plant's Kalman-Bucy flow (the spiking Kalman filter's rate gain) loses P at
    # step 1 (a negative variance, or an overflow): named, never recorded as a finite run.
    sc = wb(**{"model.kind": "custom", "model.A": [[-1.3e5, 0.0], [0.0, -0.01]], "model.B": [[1.0], [1.0]],
               "model.C": [[1.0, 1.0]], "simulation.P0": [[3.24e-3, -6.2e-6], [-6.2e-6, 1.81e-2]]})
    with pytest.raises(SimulationDiverged, match="step 1, .*estimator covariance P (has a negative variance|is not finite)"):
        snnctrl.simulate(sc, "snn-kf+lqr", seed=11)


def test_infinite_measurement_is_divergence():
    sc = wb(**{"faults.outliers": [{"t": 0.1, "factor": 1e300}, {"t": 0.1, "factor": 1e300}]})
    for method in ("lqg", "snn-lqr-msif"):
        try:
            snnctrl.simulate(sc, method, seed=0)
        except SimulationDiverged as exc:
            assert "not finite" in str(exc) or "exceeds" in str(exc) or "spike" in str(exc)
        else:  # the two outliers at one step multiply: z = inf must not pass silently
            pytest.fail(f"{method}: a run with z = inf succeeded")

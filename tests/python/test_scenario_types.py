"""The core's field table: wrong types are errors naming the key; steps, the reference
trajectory and the silencing counts follow the one rule of the core."""

import numpy as np
import pytest

import snnctrl
from snnctrl import ScenarioError, _core


def wb(**over):
    return snnctrl.load_scenario("workbench").with_overrides(over)


@pytest.mark.parametrize("over, needle", [
    ({"estimator.noisy_prediction": "false"}, "estimator.noisy_prediction: expected true or false"),
    ({"estimator.sat_first_channel_only": 1}, "estimator.sat_first_channel_only"),
    ({"network.normalize_columns": 0.0}, "network.normalize_columns"),
    ({"simulation.dt": True}, "simulation.dt: expected a number"),
    ({"simulation.t_final": "10"}, "simulation.t_final: expected a number"),
    ({"network.lambda": "1e3"}, "network.lambda: expected a number, got string '1e3'"),
    ({"network.N": 2**31}, "network.N: integer 2147483648 out of range"),
    ({"network.N": 2**70}, "network.N"),
    ({"network.N": 2.5}, "network.N: expected an integer"),
    ({"network.N": True}, "network.N"),
    ({"network.max_spikes_per_step": 1e300}, "network.max_spikes_per_step"),
    ({"network.spike_mode": 3}, "network.spike_mode"),
    ({"simulation.x0": ["1", 2]}, "simulation.x0"),
    ({"simulation.P0": [[1.0, 0.0], [0.0]]}, "simulation.P0"),
    ({"faults.outliers": [{"t": 1.0, "factor": 2.0, "sigma": 1}]}, "faults.outliers\\[0\\].sigma: unknown key"),
    ({"faults.outliers": [3.0]}, "faults.outliers\\[0\\]: expected a table"),
    ({"faults.silencing": [{"t": 1.0, "neurons": [1.5]}]}, "faults.silencing\\[0\\].neurons"),
    ({"reference.times": [0.0, 1.0]}, "reference"),
    ({"reference.times": [0.0, 0.0], "reference.values": [[0, 0], [0, 0]]}, "reference.times"),
    ({"reference.times": [0.0, 1.0], "reference.values": [0, 0]}, "reference.values"),
    ({"model.kind": "custom"}, "model: kind 'custom' needs A, B and C"),
])
def test_wrong_types_name_the_key(over, needle):
    with pytest.raises(ScenarioError, match=needle):
        wb(**over)


def test_unknown_keys_suggest_and_list_the_known_ones():
    with pytest.raises(ScenarioError,
                       match=r"network\.lamda: did you mean 'lambda'\? unknown key \(known in \[network\]: N, lambda"):
        snnctrl.Scenario({**wb().config, "network": {"lamda": 1}})
    with pytest.raises(ScenarioError, match=r"bogus: unknown top-level key or section \(known: name, description, model"):
        snnctrl.Scenario({**wb().config, "bogus": {}})
    with pytest.raises(ScenarioError, match="override 'network.lamda': did you mean 'network.lambda'\\? unknown key"):
        wb(**{"network.lamda": 1})


def test_numpy_values_are_read():
    sc = wb(**{"simulation.x0": np.array([1.0, 2.0]), "network.N": np.int64(30), "simulation.P0": np.eye(2)})
    assert sc.N == 30


def test_steps_round_half_to_even_like_python():
    for dt, t_final in [(0.5, 1.25), (0.5, 1.75), (0.1, 0.35), (0.01, 0.125), (1 / 3, 2.5), (0.01, 10.0)]:
        sc = wb(**{"simulation.dt": dt, "simulation.t_final": t_final, "simulation.t_avg": 0.0})
        assert sc.steps == int(round(t_final / dt))


def _x_ref(sc):
    line = next(li for li in sc.to_text().splitlines() if li.startswith("x_ref "))
    _, r, c, *vals = line.split()
    return np.array([float(v) for v in vals]).reshape(int(c), int(r)).T


def test_reference_is_numpy_interp_bit_for_bit():
    rng = np.random.default_rng(3)
    times = np.sort(rng.uniform(-1.0, 12.0, 7))
    values = rng.normal(size=(7, 2)) * [1.0, 1e5]
    sc = wb(**{"reference.times": times.tolist(), "reference.values": values.tolist()})
    t = np.arange(sc.steps + 1) * sc.dt
    expected = np.vstack([np.interp(t, times, values[:, i]) for i in range(2)])
    assert np.array_equal(_x_ref(sc), expected)
    const = wb(**{"reference.x": [1.0, -2.0]})
    assert np.array_equal(_x_ref(const), np.repeat([[1.0], [-2.0]], const.steps + 1, axis=1))


def test_step_of_and_silenced_counts_follow_lround():
    sc = wb(**{"faults.silencing": [{"t": 0.005, "fraction": 0.25}, {"t": 3.0, "neurons": [0, 5]}]})
    assert sc.N == 250 and sc.silenced_counts() == [63, 2]  # 62.5 rounds away from zero
    assert sc.step_of(0.005) == 1 and sc.step_of(0.015) == 2 and sc.step_of(3.0) == 300


def test_result_records_active_and_silenced_counts():
    sc = wb(**{"simulation.t_final": 1.0, "simulation.t_avg": 0.5, "network.N": 40,
               "faults.silencing": [{"t": 0.5, "fraction": 0.25}]})
    r = snnctrl.simulate(sc, "snn-lqr-msif")
    assert np.array_equal(r.active_fraction, r.active_count / r.N)
    k = sc.step_of(0.5)
    assert np.all(r.silenced_count[:k] == 0) and np.all(r.silenced_count[k:] == sc.silenced_counts()[0])
    assert not r.x.flags.writeable and not r.spike_steps.flags.writeable
    lqg = snnctrl.simulate(sc, "lqg")
    assert lqg.active_count.size == 0 and lqg.silenced_count.size == 0


def test_field_table_covers_the_config():
    fields = {f.dotted for f in _core.scenario_fields()}
    config = wb().config
    assert fields == {f"{s}.{k}" for s, keys in config.items() if isinstance(keys, dict) for k in keys} | {
        "name", "description"}
    for f in _core.scenario_fields():
        assert f.doc and f.type in ("float", "int", "bool", "string", "enum", "vector", "matrix", "list of tables",
                                    "list of strings")
        assert not (f.required and f.default is not None)


def test_one_rule_for_flat_B_and_C():
    K1, _, _ = snnctrl.lqr([[0, 1], [0, 0]], [0, 1], np.eye(2), 1.0)
    K2, _, _ = snnctrl.lqr([[0, 1], [0, 0]], [[0], [1]], np.eye(2), 1.0)
    assert np.array_equal(K1, K2)
    sys = snnctrl.LinearSystem([[0, 1], [0, 0]], [0, 1], [1, 0])
    assert sys.B.shape == (2, 1) and sys.C.shape == (1, 2)
    assert np.asarray(_core.input_matrix([1.0, 2.0], "B", 1)).shape == (1, 2)
    with pytest.raises(ValueError, match="B"):
        snnctrl.lqr([[0, 1], [0, 0]], [0, 1, 2, 3], np.eye(2), np.eye(2))

"""The C++ engine against an independent plain-numpy implementation (benchmarks/).

The numpy reference (benchmarks/numpy_reference.py) is written from docs/theory.md; it
takes the decoders from the core (snnctrl.decoders) and, since the core's random
streams cannot be reproduced in numpy, the plant and sensor noise realised in the C++
run (recovered from its records). With the voltage noise off, both then compute the
same closed loop and must agree to round-off, spike for spike.
"""

import pathlib
import sys

import numpy as np
import pytest

import snnctrl

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "benchmarks"))
import numpy_reference as ref  # noqa: E402

NOISE_FREE = {"noise.Q": [0.0] * 6, "noise.R": [1e-12] * 3, "network.voltage_noise": 0.0}


def _pair(overrides, weights="lowrank", seed=0, preset="rendezvous"):
    sc = snnctrl.load_scenario(preset).with_overrides(dict(overrides, **{"simulation.t_avg": 0.0}))
    cpp = snnctrl.simulate(sc, "snn-lqr-msif", seed)
    w, v = ref.noise_from_result(sc, cpp)
    npy = ref.simulate(sc, seed, weights=weights, process_noise=w, sensor_noise=v)
    return sc, cpp, npy


def _assert_agree(sc, cpp, npy):
    scale = max(1.0, float(np.max(np.abs(cpp.x[0]))))
    assert cpp.spike_count > 0
    np.testing.assert_array_equal(cpp.spike_steps, npy["spike_steps"])
    np.testing.assert_array_equal(cpp.spike_neurons, npy["spike_neurons"])
    assert np.max(np.abs(cpp.x - npy["x"])) < 1e-8 * scale
    assert np.max(np.abs(cpp.x_hat - npy["x_hat"])) < 1e-8 * scale
    assert np.max(np.abs(cpp.u - npy["u"])) < 1e-8 * max(1.0, float(np.max(np.abs(cpp.u))))
    np.testing.assert_allclose(cpp.z, npy["z"], rtol=0, atol=1e-8 * scale)


def test_noise_free_run_agrees_with_numpy():
    # Q = 0, R tiny (the MSIF gain is then not saturated and changes every step).
    sc, cpp, npy = _pair(dict(NOISE_FREE, **{"simulation.t_final": 30.0}))
    _assert_agree(sc, cpp, npy)


def test_preset_noise_run_agrees_with_numpy_over_full_horizon():
    # The preset's plant and sensor noise, taken from the C++ run; voltage noise off.
    sc, cpp, npy = _pair({"network.voltage_noise": 0.0})
    assert sc.steps == 3600
    _assert_agree(sc, cpp, npy)
    assert np.max(np.abs(cpp.x[-1])) < 0.2 * np.max(np.abs(cpp.x[0]))  # it does rendezvous


@pytest.mark.parametrize("preset", ["rendezvous-scaled", "workbench", "workbench-scaled"])
def test_other_corrected_presets_agree_with_numpy(preset):
    # Network coordinates (state_scale) and the leak-compensated voltage of theory.md
    # section 8, and the workbench's double integrator.
    if preset not in snnctrl.preset_names():
        pytest.skip(f"no preset {preset}")
    sc, cpp, npy = _pair({"network.voltage_noise": 0.0}, seed=1, preset=preset)
    _assert_agree(sc, cpp, npy)


def test_dense_weights_baseline_agrees():
    sc, cpp, npy = _pair({"network.voltage_noise": 0.0, "simulation.t_final": 30.0}, weights="dense")
    _assert_agree(sc, cpp, npy)


def test_noise_is_recovered_from_a_run():
    sc = snnctrl.load_scenario("rendezvous").with_overrides({"simulation.t_final": 5.0, "simulation.t_avg": 0.0})
    cpp = snnctrl.simulate(sc, "snn-lqr-msif", 3)
    w, v = ref.noise_from_result(sc, cpp)
    assert w.shape == (sc.steps, 6) and v.shape == (sc.steps + 1, 3)
    assert 0.5e-1 < np.std(v) / 0.1 < 2.0  # R = 1e-2 I: std 0.1


def test_own_noise_and_unsupported_conventions():
    sc = snnctrl.load_scenario("rendezvous").with_overrides({"simulation.t_final": 5.0, "simulation.t_avg": 0.0})
    out = ref.simulate(sc, 0)  # numpy's own noise, voltage noise on
    assert out["x"].shape == (sc.steps + 1, 6) and np.all(np.isfinite(out["x"]))
    with pytest.raises(NotImplementedError, match="paper-code"):
        ref.simulate("rendezvous-paper-code", 0)
    with pytest.raises(ValueError, match="weights"):
        ref.simulate(sc, 0, weights="sparse")
    with pytest.raises(ValueError, match="slow_weights"):
        ref.simulate(sc, 0, slow_weights="euler")


def test_comparison_tells_the_slow_weight_conventions_apart():
    # The paper's continuous-time filter matrices in the slow weights (instead of the
    # exactly discretised filter the core uses) change the run visibly: the agreement
    # above is not a tolerance that anything would pass.
    sc = snnctrl.load_scenario("rendezvous").with_overrides(
        {"network.voltage_noise": 0.0, "simulation.t_final": 30.0, "simulation.t_avg": 0.0})
    cpp = snnctrl.simulate(sc, "snn-lqr-msif", 0)
    w, v = ref.noise_from_result(sc, cpp)
    npy = ref.simulate(sc, 0, process_noise=w, sensor_noise=v, slow_weights="continuous")
    assert np.max(np.abs(cpp.x - npy["x"])) > 1e-4

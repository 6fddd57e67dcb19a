"""The impulse-mode hot loop: instruction-set levels and the float32 mode (docs/performance.md)."""

import math
import os
import platform
import subprocess
import sys

import numpy as np
import pytest

import snnctrl
from snnctrl import _core

ARRAYS = ("x", "x_hat", "u", "z", "P_diag", "spike_steps", "spike_neurons", "active_count")
CASES = {
    "preset": {},
    "compensated-silenced": {"network.leak": "compensated", "faults.silencing": [{"t": 20.0, "fraction": 0.3}]},
    "float32": {"network.precision": "float32"},
}


def _run(overrides, seed=0, preset="rendezvous"):
    sc = snnctrl.load_scenario(preset)
    if overrides:
        sc = sc.with_overrides(overrides)
    return snnctrl.simulate(sc, "snn-lqr-msif", seed)


def _same_bits(a, b):
    return all(np.array_equal(getattr(a, n), getattr(b, n)) for n in ARRAYS)


@pytest.fixture
def restore_level():
    level = _core.isa_level()
    yield
    _core.set_isa_level(level)


def test_levels_match_the_cpu():
    levels = _core.isa_levels()
    if platform.machine().lower() in ("x86_64", "amd64"):
        assert levels[0] == "sse2"
        if os.path.exists("/proc/cpuinfo"):
            with open("/proc/cpuinfo") as f:
                flags = set(f.read().split())
            assert ("avx2" in levels) == ("avx2" in flags)
    assert _core.isa_level() == (os.environ.get("SNNCTRL_ISA") or levels[-1])


@pytest.mark.parametrize("case", sorted(CASES))
def test_every_isa_level_gives_the_same_bits(case, restore_level):
    runs = {}
    for level in _core.isa_levels():
        _core.set_isa_level(level)
        assert _core.isa_level() == level
        runs[level] = _run(CASES[case], seed=3)
    base = runs[_core.isa_levels()[0]]
    assert base.spike_count > 0
    for level, r in runs.items():
        assert _same_bits(r, base), level


def test_unknown_level_is_refused_naming_it(restore_level):
    before = _core.isa_level()
    with pytest.raises(ValueError, match="level.*avx9"):
        _core.set_isa_level("avx9")
    assert _core.isa_level() == before


def test_snnctrl_isa_forces_a_level_in_a_fresh_process():
    code = "import snnctrl; print(snnctrl._core.isa_level())"
    for level in _core.isa_levels():
        p = subprocess.run([sys.executable, "-c", code], env=dict(os.environ, SNNCTRL_ISA=level),
                           capture_output=True, text=True, check=True)
        assert p.stdout.strip() == level
    bad = subprocess.run([sys.executable, "-c", "import snnctrl; snnctrl.simulate('workbench', 'snn-lqr-msif')"],
                         env=dict(os.environ, SNNCTRL_ISA="avx9"), capture_output=True, text=True)
    assert bad.returncode != 0
    assert "SNNCTRL_ISA" in bad.stderr and "avx9" in bad.stderr


def test_float32_is_deterministic():
    a, b = _run({"network.precision": "float32"}, seed=1), _run({"network.precision": "float32"}, seed=1)
    assert a.spike_count > 0
    assert _same_bits(a, b)


def test_float32_stays_statistically_close_to_float64():
    # Paired per-seed ratios (docs/notes/performance.md has the 20-seed measurement): the
    # spike count and estimation error agree to well under a percent on average, the
    # state error (sensitive to every changed spike) within its seed-to-seed spread.
    spikes, est, state, differ = [], [], [], 0
    for seed in range(8):
        a, b = _run({}, seed), _run({"network.precision": "float32"}, seed)
        differ += not np.array_equal(a.spike_neurons, b.spike_neurons)
        spikes.append(math.log(b.spike_count / a.spike_count))
        est.append(math.log(np.mean(b.avg_abs_est_error) / np.mean(a.avg_abs_est_error)))
        state.append(math.log(np.mean(b.avg_abs_state) / np.mean(a.avg_abs_state)))
        assert abs(spikes[-1]) < 0.05 and abs(est[-1]) < 0.05, seed
    assert abs(np.mean(spikes)) < 0.01
    assert abs(np.mean(est)) < 0.01
    assert abs(np.mean(state)) < 0.15
    assert differ >= 2  # the mode is really used (a rounding-close greedy choice flips now and then)


@pytest.mark.parametrize("overrides, match", [
    ({"network.precision": "float16"}, "network.precision"),
    ({"network.precision": "float32", "network.spike_mode": "paper-code"}, "network.precision"),
])
def test_bad_precision_is_refused_naming_the_key(overrides, match):
    with pytest.raises(ValueError, match=match):
        snnctrl.simulate(snnctrl.load_scenario("workbench").with_overrides(overrides), "snn-lqr-msif")


def test_precision_survives_the_scenario_text():
    text = snnctrl.load_scenario("workbench").with_overrides({"network.precision": "float32"}).to_text()
    lines = [line for line in text.splitlines() if "precision" in line]
    assert len(lines) == 1 and "float32" in lines[0]
    assert _core.Scenario.from_text(text).to_text() == text
    assert snnctrl.load_scenario("workbench").to_text() != text

"""Arithmetic of the floor kernels (benchmarks/bench_floor.cpp) and of the peers' network spec.

The floors are only meaningful if the kernels compute what they claim: the passes
against naive loops, the ziggurat against the normal distribution's moments. The peers
(benchmarks/peers/) build the engine's network from network_spec.NetworkSpec; its numpy
replay of an engine run must emit the engine's spikes. Speed is not tested here.
"""

import json
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest

BENCH = pathlib.Path(__file__).resolve().parents[2] / "benchmarks"
sys.path.insert(0, str(BENCH / "peers"))
import network_spec as ns  # noqa: E402


@pytest.fixture(scope="module")
def floor_exe(tmp_path_factory):
    cxx = shutil.which("g++") or shutil.which("c++")
    assert cxx, "a C++ compiler is needed to build the floor kernels (the extension needs one too)"
    exe = tmp_path_factory.mktemp("floor") / "bench_floor"
    subprocess.run([cxx, "-O2", "-std=c++17", "-o", str(exe), str(BENCH / "bench_floor.cpp")], check=True)
    return exe


@pytest.fixture(scope="module")
def floor_check(floor_exe):
    out = subprocess.run([str(floor_exe), "check"], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def test_floor_passes_match_naive_loops(floor_check):
    assert floor_check["argmax_failures"] == 0
    assert floor_check["max_abs_error"] < 1e-12


def test_floor_normals_have_normal_moments(floor_check):
    # 2e6 draws: standard errors 7e-4 (mean), 1e-3 (variance), 5e-3 (4th moment), 4e-5 (tail)
    assert abs(floor_check["normal_mean"]) < 4e-3
    assert abs(floor_check["normal_var"] - 1.0) < 6e-3
    assert abs(floor_check["normal_fourth_moment"] - 3.0) < 3e-2
    assert abs(floor_check["normal_tail_3sigma"] - 0.0026998) < 3e-4


def test_floor_kernel_rejects_bad_usage(floor_exe):
    p = subprocess.run([str(floor_exe), "compute", "350"], capture_output=True, text=True)
    assert p.returncode == 2 and "usage" in p.stderr


@pytest.fixture(scope="module")
def noise_free_pair():
    sc = ns.load(steps=600, voltage_noise=0.0)
    return ns.NetworkSpec(sc), ns.engine_run(sc)


def test_peer_spec_replays_the_engine_spike_for_spike(noise_free_pair):
    spec, eng = noise_free_pair
    rates, counts = ns.replay_numpy(spec, spec.measurement_drive(eng.z))
    assert np.array_equal(np.repeat(np.arange(1, spec.steps + 1), counts), eng.spike_steps)
    xhat, u = spec.decode(rates)
    assert np.max(np.abs(xhat - eng.x_hat)) < 1e-9
    assert np.max(np.abs(u - eng.u)) < 1e-12


def test_peer_spec_replay_is_sensitive(noise_free_pair):
    # a slow-weight read-out off by 1e-3 must show: the check above can fail
    spec, eng = noise_free_pair
    ref_rates, ref_counts = ns.replay_numpy(spec, spec.measurement_drive(eng.z))
    saved = spec.Lq
    try:
        spec.Lq = saved * (1 + 1e-3)
        rates, counts = ns.replay_numpy(spec, spec.measurement_drive(eng.z))
    finally:
        spec.Lq = saved
    assert not np.array_equal(counts, ref_counts) or np.max(np.abs(rates - ref_rates)) > 1e-6


def test_native_rule_fires_many_more_spikes_than_greedy():
    sc = ns.load(steps=200, voltage_noise=0.0)
    spec = ns.NetworkSpec(sc)
    eng = ns.engine_run(sc)
    _, native = ns.replay_numpy(spec, spec.measurement_drive(eng.z), rule="native")
    assert native.mean() > 20 * eng.spike_count / sc.steps

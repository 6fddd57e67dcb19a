"""Plants of one's own: automatic network coordinates, the spiking LQG, python-control
systems in, bad plants out, and no results lost when a method diverges."""

import json
import pathlib

import control
import numpy as np
import pytest

import snnctrl
from snnctrl.cli import main

PLANTS = pathlib.Path(__file__).resolve().parents[2] / "examples" / "plants"


def plant(name, **overrides):
    return snnctrl.load_scenario(str(PLANTS / f"{name}.toml")).with_overrides(overrides)


def test_auto_scale_is_kept_and_dbar_coded_as_finely():
    sc = plant("cartpole")
    assert sc.config["network"]["Dbar_scale"] != 0.25 and sc._core.to_text().count("network.Dbar_scale 0.25") == 1
    fixed = sc.with_overrides({"network.state_scale": list(sc.state_scale), "network.Dbar_scale": 0.25})
    assert np.array_equal(snnctrl.simulate(sc, "snn-lqg", seed=1).x, snnctrl.simulate(fixed, "snn-lqg", seed=1).x)
    with pytest.raises(snnctrl.ScenarioError, match="network.state_scale"):
        sc.with_overrides({"network.state_scale": "automatic"})


@pytest.mark.parametrize("name", sorted(p.stem for p in PLANTS.glob("*.toml")))
def test_snn_lqg_with_auto_scale_tracks_lqg_on_the_test_plants(name):
    # Cheap statistical check (2 seeds); docs/custom-plant.md has the 10-seed table.
    sc = plant(name)
    ratios, shares = [], []
    for seed in (0, 1):
        lqg = snnctrl.simulate(sc, "lqg", seed=seed).avg_abs_state
        snn = snnctrl.simulate(sc, "snn-lqg", seed=seed)
        ratios.append(snn.avg_abs_state / lqg)
        shares.append(snn.spike_fraction)
    assert np.all(np.mean(ratios, axis=0) < 1.25), np.mean(ratios, axis=0)
    assert np.mean(shares) < 0.015


def test_snn_kf_lqr_runs_on_a_partially_measured_unstable_plant():
    r = snnctrl.simulate(plant("cartpole"), "snn-kf+lqr", seed=0)
    assert r.diverged is None and np.all(r.avg_abs_state < 0.05) and r.spike_count > 0


def test_from_system_equals_the_toml_scenario():
    sc = plant("dc_motor")
    sys = control.ss(sc.A, sc.B, sc.C, 0)
    made = snnctrl.Scenario.from_system(
        sys, dt=0.01, t_final=10.0, t_avg=4.0, x0=[1.0, 0.0], P0=[1e-3, 1e-3], Q=[1e-6, 1e-3], R=[1e-4],
        Qc=[10.0, 0.1], Rc=[0.1], name="dc-motor", overrides={"network.N": 400, "network.state_scale": "auto"})
    for m in ("lqg", "snn-lqg"):
        assert np.array_equal(snnctrl.simulate(made, m, seed=4).x, snnctrl.simulate(sc, m, seed=4).x)


def test_from_system_rejects_discrete_time_and_feedthrough():
    sysd = control.ss([[1.0]], [[1.0]], [[1.0]], 0, 0.1)
    with pytest.raises(snnctrl.ScenarioError, match="discrete-time"):
        snnctrl.Scenario.from_system(sysd, dt=0.1, t_final=1, x0=[1], Q=1, R=1, Qc=1, Rc=1)
    sysD = control.ss([[-1.0]], [[1.0]], [[1.0]], [[2.0]])
    with pytest.raises(snnctrl.ScenarioError, match="D"):
        snnctrl.Scenario.from_system(sysD, dt=0.1, t_final=1, x0=[1], Q=1, R=1, Qc=1, Rc=1)


def custom(A, B, C):
    return {"model": {"kind": "custom", "A": A, "B": B, "C": C},
            "simulation": {"dt": 0.01, "t_final": 1.0, "x0": [1.0, 0.0], "P0": [0.1, 0.1]},
            "noise": {"Q": [1e-4, 1e-4], "R": [[1e-4]]}, "controller": {"Qc": [1.0, 1.0], "Rc": [1.0]}}


def test_an_undetectable_plant_is_rejected():
    # The unstable second state (+0.5 /s) is not measured and does not reach the first.
    with pytest.raises(snnctrl.ScenarioError, match="model.C: the pair .A, C. is not detectable"):
        snnctrl.Scenario(custom([[-1.0, 0.0], [0.0, 0.5]], [1.0, 1.0], [1.0, 0.0]))
    snnctrl.Scenario(custom([[-1.0, 0.0], [0.0, -0.5]], [1.0, 1.0], [1.0, 0.0]))  # a stable hidden mode is fine
    with pytest.raises(snnctrl.ScenarioError, match="model.B: the pair .A, B. is not stabilisable"):
        snnctrl.Scenario(custom([[-1.0, 0.0], [0.0, 0.5]], [1.0, 0.0], [1.0, 1.0]))


def test_b_is_never_transposed_silently():
    ok = snnctrl.Scenario(custom([[0.0, 1.0], [0.0, 0.0]], [0.0, 1.0], [1.0, 0.0]))  # flat: one column
    assert ok.B.shape == (2, 1)
    with pytest.raises(snnctrl.ScenarioError, match=r"model.B: expected 2 rows .*transposed"):
        snnctrl.Scenario(custom([[0.0, 1.0], [0.0, 0.0]], [[0.0, 1.0]], [1.0, 0.0]))
    with pytest.raises(ValueError, match="B: expected 2 rows"):
        snnctrl.lqr([[0, 1], [0, 0]], np.array([[0.0, 1.0]]), np.eye(2), 1.0)


def test_a_diverging_method_is_reported_and_the_others_kept(tmp_path, capsys):
    path = PLANTS / "cartpole.toml"
    code = main(["run", str(path), "--methods", "lqr-msif,lqg,snn-lqg", "--out", str(tmp_path), "--quiet"])
    assert code == 3
    out = capsys.readouterr()
    assert "diverged" in out.out and "lqr-msif" in out.err
    summary = json.loads((tmp_path / "summary.json").read_text())["methods"]
    assert summary["lqr-msif"]["diverged"]["step"] > 0
    assert len(summary["lqg"]["avg_abs_state"]) == 4 and len(summary["snn-lqg"]["avg_abs_state"]) == 4
    ts = np.load(tmp_path / "timeseries.npz")
    assert ts["lqr-msif/x"].shape[0] == summary["lqr-msif"]["steps_recorded"] < ts["lqg/x"].shape[0]
    assert (tmp_path / "states.png").exists() and (tmp_path / "spikes_snn-lqg.png").exists()
    with pytest.raises(snnctrl.SimulationDiverged):
        snnctrl.simulate(str(path), "lqr-msif")

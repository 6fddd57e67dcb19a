"""The step-wise Plant / Controller loop equals snnctrl.simulate bit for bit."""

import pickle

import numpy as np
import pytest

import snnctrl


def run_stepwise(sc, method, seed):
    """The loop of the issue, recorded as simulate records it."""
    plant = snnctrl.Plant(sc, seed=seed)
    ctrl = snnctrl.Controller(sc, method, seed=seed)
    true_state = sc.config["controller"]["feedback"] == "true-state"
    rec = {k: [] for k in ("x", "x_hat", "u", "z", "P_diag", "active_fraction")}
    steps, neurons = [], []
    z = plant.z

    def record(u, z):
        for key, v in (("x", plant.x), ("x_hat", ctrl.x_hat), ("u", u), ("z", z), ("P_diag", ctrl.P_diag)):
            rec[key].append(np.array(v))
        rec["active_fraction"].append(ctrl.active_fraction if ctrl.k > 0 else 0.0)
        for i in ctrl.spikes if ctrl.k > 0 else []:
            steps.append(ctrl.k)
            neurons.append(i)

    for _ in range(sc.steps):
        u = ctrl.control(plant.x) if true_state else ctrl.control()
        record(u, z)
        z = plant.step(u)
        ctrl.update(z, u)
    record(ctrl.control(plant.x) if true_state else ctrl.control(), z)
    out = {k: np.array(v) for k, v in rec.items()}
    out["spike_steps"], out["spike_neurons"] = np.array(steps), np.array(neurons)
    return out


CASES = [("workbench", {}), ("workbench-paper-code", {}), ("rendezvous-scaled", {"reference.x": [1, 0, 0, 0, 0, 0]})]


@pytest.mark.parametrize("method", snnctrl.methods())
@pytest.mark.parametrize("preset, extra", CASES, ids=[c[0] for c in CASES])
def test_stepwise_loop_equals_simulate(preset, extra, method):
    sc = snnctrl.load_scenario(preset)
    sc = sc.with_overrides({"simulation.t_final": 40 * sc.dt, "simulation.t_avg": 0.0, **extra})
    ref = snnctrl.simulate(sc, method, seed=3)
    got = run_stepwise(sc, method, seed=3)
    for key in ("x", "x_hat", "u", "z", "P_diag", "spike_steps", "spike_neurons"):
        assert np.array_equal(getattr(ref, key), got[key].reshape(getattr(ref, key).shape)), key
    if ref.is_spiking:
        assert np.array_equal(ref.active_fraction, got["active_fraction"])
        assert ref.spike_count > 0  # the comparison covered spikes


@pytest.mark.parametrize("method", ["lqg", "snn-lqg", "snn-lqr-msif"])
def test_get_set_state_and_pickle_resume_bit_for_bit(method):
    sc = snnctrl.load_scenario("workbench").with_overrides({"simulation.t_final": 1.0, "simulation.t_avg": 0.0})
    plant, ctrl = snnctrl.Plant(sc, seed=2), snnctrl.Controller(sc, method, seed=2)

    def advance(p, c, n):
        out = []
        for _ in range(n):
            u = c.control()
            z = p.step(u)
            c.update(z, u)
            out.append(np.concatenate([p.x, c.x_hat, u, np.asarray(c.spikes, float)]))
        return out

    advance(plant, ctrl, 30)
    snap_p, snap_c = plant.get_state(), ctrl.get_state()
    pickled = pickle.dumps((plant, ctrl))
    first = advance(plant, ctrl, 30)
    plant.set_state(snap_p)
    ctrl.set_state(snap_c)
    assert plant.k == 30 and ctrl.k == 30
    again = advance(plant, ctrl, 30)
    p2, c2 = pickle.loads(pickled)
    thawed = advance(p2, c2, 30)
    for a, b, c in zip(first, again, thawed):
        assert np.array_equal(a, b) and np.array_equal(a, c)


@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_large_network_defers_spikes_yet_steps_and_resumes_bit_for_bit(precision):
    """N >= 65536: spikes wait for the next pass (docs/notes/performance.md, "Deferred spikes at
    large N"); the step-wise loop, a state taken with spikes pending and a pickle still
    give simulate's bits."""
    sc = snnctrl.load_scenario("rendezvous").with_overrides(
        {"network.N": 66000, "network.precision": precision, "simulation.t_final": 40 * 0.1, "simulation.t_avg": 0.0})
    ref = snnctrl.simulate(sc, "snn-lqr-msif", seed=1)
    got = run_stepwise(sc, "snn-lqr-msif", seed=1)
    for key in ("x", "x_hat", "u", "spike_steps", "spike_neurons"):
        assert np.array_equal(getattr(ref, key), got[key].reshape(getattr(ref, key).shape)), key
    assert ref.spike_count > 40  # several spikes a step: some were pending at every state below
    plant, ctrl = snnctrl.Plant(sc, seed=1), snnctrl.Controller(sc, "snn-lqr-msif", seed=1)
    for _ in range(20):
        u = ctrl.control()
        ctrl.update(plant.step(u), u)
    assert len(ctrl.spikes) > 0
    resumed = pickle.loads(pickle.dumps((plant, ctrl)))
    for p, c in ((plant, ctrl), resumed):
        for _ in range(20):
            u = c.control()
            c.update(p.step(u), u)
    assert np.array_equal(plant.x, resumed[0].x) and np.array_equal(ctrl.x_hat, resumed[1].x_hat)
    assert np.array_equal(plant.x, ref.x[40])


def test_state_of_another_run_and_bad_inputs_are_rejected():
    sc = snnctrl.load_scenario("workbench")
    ctrl = snnctrl.Controller(sc, "snn-lqr-msif", seed=1)
    with pytest.raises(ValueError, match="state"):
        ctrl.set_state(snnctrl.Controller(sc, "snn-lqr-msif", seed=2).get_state())
    with pytest.raises(ValueError, match="state"):
        ctrl.set_state(snnctrl.Controller(sc, "lqg", seed=1).get_state())
    with pytest.raises(ValueError, match="state"):
        ctrl.set_state(b"\x00" * 3)
    with pytest.raises(ValueError, match="u"):
        ctrl.update([0.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="z"):
        ctrl.update([np.nan], [1.0])
    with pytest.raises(ValueError, match="u"):
        snnctrl.Plant(sc).step([np.inf])
    with pytest.raises(ValueError, match="x_true"):
        snnctrl.Controller("workbench-paper-code", "lqg").control()
    with pytest.raises(ValueError, match="method"):
        snnctrl.Controller(sc, "nope")
    with pytest.raises(ValueError, match="seed"):
        snnctrl.Plant(sc, seed=-1)


def test_plant_reports_divergence():
    sc = snnctrl.load_scenario("workbench").with_overrides({"simulation.divergence_limit": 1.0})
    plant = snnctrl.Plant(sc)
    with pytest.raises(snnctrl.SimulationDiverged) as err:
        for _ in range(1000):
            plant.step([1e3])
    assert err.value.step > 0

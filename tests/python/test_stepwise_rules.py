"""The step-wise Plant / Controller apply every loop rule (issue 30, the step-wise parts).

States are crafted through their documented layout: an 8-byte length and the identity
text, then (controller) the step counter and the controller's bytes as a length-prefixed
blob, or (plant) the plant's bytes and z.
"""

import pickle
import struct

import numpy as np
import pytest

import snnctrl
from snnctrl import SimulationDiverged

REF = {"reference.x": [1.0, 0.0]}


def wb(**over):
    return snnctrl.load_scenario("workbench").with_overrides({"simulation.t_final": 1.0, "simulation.t_avg": 0.0,
                                                             **over})


def advance(plant, ctrl, n):
    for _ in range(n):
        u = ctrl.control()
        ctrl.update(plant.step(u), u)


def body_offset(state):
    """Offset of the first byte after the identity header."""
    return 8 + struct.unpack_from("<q", state, 0)[0]


def with_k(state, k):
    o = body_offset(state)
    return state[:o] + struct.pack("<q", k) + state[o + 8:]


def controller_bytes_offset(state):
    """Offset of the controller's own bytes (after k and the blob length)."""
    return body_offset(state) + 16


@pytest.mark.parametrize("k", [-10**9, -1, 2**63 - 1, 2**53 + 1])
@pytest.mark.parametrize("method", ["lqg", "snn-lqr-msif"])
def test_set_state_refuses_a_step_counter_out_of_range(method, k):
    # before: k = -1e9 segfaulted in Scenario::reference, -1 read before the reference's
    # first column, 2^63 - 1 wrapped at the next update
    ctrl = snnctrl.Controller(wb(**REF), method, seed=1)
    state = ctrl.get_state()
    with pytest.raises(ValueError, match=r"state: controller step index -?\d+ outside \[0, 2\^53\]"):
        ctrl.set_state(with_k(state, k))
    assert ctrl.get_state() == state
    u = ctrl.control()
    ctrl.update([0.0], u)  # still steps
    assert ctrl.k == 1


def test_set_state_accepts_a_counter_past_t_final_and_holds_the_reference():
    ctrl = snnctrl.Controller(wb(**REF), "lqg", seed=1)
    ctrl.set_state(with_k(ctrl.get_state(), 10**6))  # a loop may run past t_final
    ctrl.update([0.0], ctrl.control())
    assert ctrl.k == 10**6 + 1


@pytest.mark.parametrize("method", ["lqg", "lqr-msif", "snn-lqr-msif", "snn-msif+lqr"])
@pytest.mark.parametrize("damage", ["last-generator-zero", "trailing-byte", "inner-trailing-byte"])
def test_a_refused_state_changes_nothing(method, damage):
    # before: the fields were written one by one and the trailing-bytes check came after
    # the load, so a refused state left the instance half restored
    plant, ctrl = snnctrl.Plant(wb(), seed=2), snnctrl.Controller(wb(), method, seed=2)
    advance(plant, ctrl, 5)
    early = ctrl.get_state()
    advance(plant, ctrl, 5)
    now = ctrl.get_state()
    if damage == "last-generator-zero":  # the controller's bytes end with a generator state
        bad = early[:-32] + bytes(32)
    elif damage == "trailing-byte":
        bad = early + b"\x00"
    else:  # a byte inside the controller's blob beyond its fields
        o = controller_bytes_offset(early) - 8
        n = struct.unpack_from("<q", early, o)[0]
        bad = early[:o] + struct.pack("<q", n + 1) + early[o + 8:] + b"\x00"
    with pytest.raises(ValueError, match="state"):
        ctrl.set_state(bad)
    assert ctrl.get_state() == now and ctrl.k == 10


def test_a_refused_plant_state_changes_nothing_and_z_is_checked():
    # before: z was read after the plant's fields without a shape or finiteness check
    plant = snnctrl.Plant(wb(), seed=2)
    plant.step([0.0])
    state = plant.get_state()
    plant.step([0.0])
    now = plant.get_state()
    nan_z = state[:-8] + struct.pack("<d", float("nan"))
    with pytest.raises(ValueError, match="state: plant z is not finite"):
        plant.set_state(nan_z)
    assert plant.get_state() == now and plant.k == 2


@pytest.mark.parametrize("method", ["lqg", "lqr-msif"])
def test_a_state_whose_control_is_not_finite_is_refused(method):
    # x_ref = 1e308 in both reference fields: finite, but u = -Kc (x_hat - x_ref) overflows
    ctrl = snnctrl.Controller(wb(), method, seed=1)
    state = ctrl.get_state()
    o = controller_bytes_offset(state)
    huge = struct.pack("<2d", 1e308, 1e308)
    bad = state[:o + 16] + huge + state[o + 32:o + 48] + huge + state[o + 64:]
    with pytest.raises(ValueError, match="state: gives a control that is not finite"):
        ctrl.set_state(bad)
    assert ctrl.get_state() == state
    est = state[:o + 80] + struct.pack("<2d", 1e300, 0.0) + state[o + 96:]  # the estimate, beyond the bound
    with pytest.raises(ValueError, match=r"state: \|x_hat\| exceeds divergence_limit"):
        ctrl.set_state(est)


@pytest.mark.parametrize("bad", [["1.0"], [True], [1 + 0j], [None], "1.0"])
def test_controls_and_measurements_are_numbers_only(bad):
    # before: np.asarray(["1.0"], dtype=float) parsed the string, True became 1.0
    plant, ctrl = snnctrl.Plant(wb()), snnctrl.Controller(wb(), "lqg")
    with pytest.raises(ValueError, match="u: expected numbers"):
        plant.step(bad)
    with pytest.raises(ValueError, match="z: expected numbers"):
        ctrl.update(bad, [0.0])
    with pytest.raises(ValueError, match="u: expected numbers"):
        ctrl.update([0.0], bad)
    assert plant.k == 0 and ctrl.k == 0


@pytest.mark.parametrize("method", snnctrl.methods())
def test_a_huge_measurement_diverges_and_the_instance_stays_diverged(method):
    # before: update([1e308], u) was accepted with x_hat 4.8e307, and a spiking controller
    # kept stepping with k unchanged after a SimulationDiverged
    ctrl = snnctrl.Controller(wb(), method, seed=1)
    with pytest.raises(SimulationDiverged) as first:
        ctrl.update([1e308], [0.0])
    for again in (lambda: ctrl.update([0.0], [0.0]), ctrl.control):
        with pytest.raises(SimulationDiverged) as later:
            again()
        assert str(later.value) == str(first.value) and later.value.step == first.value.step
    assert ctrl.k == first.value.step


def test_a_diverged_plant_refuses_further_steps():
    plant = snnctrl.Plant(wb())
    with pytest.raises(SimulationDiverged) as first:
        plant.step([1e15])
    with pytest.raises(SimulationDiverged) as later:
        plant.step([0.0])
    assert str(later.value) == str(first.value) == "simulation diverged: plant, step 1, state 0: |x| exceeds divergence_limit"


def test_restoring_a_good_state_clears_divergence():
    ctrl = snnctrl.Controller(wb(), "lqg", seed=1)
    good = ctrl.get_state()
    with pytest.raises(SimulationDiverged):
        ctrl.update([1e308], [0.0])
    ctrl.set_state(good)
    ctrl.update([0.0], ctrl.control())
    assert ctrl.k == 1


def test_pickles_are_checked_as_states():
    ctrl = snnctrl.Controller(wb(**REF), "snn-lqr-msif", seed=1)
    d = ctrl.__getstate__()
    d["state"] = with_k(d["state"], -1)
    thawed = snnctrl.Controller.__new__(snnctrl.Controller)
    with pytest.raises(ValueError, match="step index -1"):
        thawed.__setstate__(d)
    assert pickle.loads(pickle.dumps(ctrl)).get_state() == ctrl.get_state()


def test_stepwise_loop_needs_no_memory_per_step_it_does_not_record():
    # before: Plant(t_final=1e7) allocated 7.8 GB (an outlier factor per step) and
    # t_final=1e9 raised a bare MemoryError
    plant = snnctrl.Plant(wb(**{"simulation.t_final": 1e9, "faults.outliers": [{"t": 0.02, "factor": 3.0}]}))
    z = [plant.step([0.0]) for _ in range(3)]
    assert all(np.isfinite(v).all() for v in z)


def test_memory_is_refused_with_the_estimate_before_allocating():
    with pytest.raises(snnctrl.ScenarioError, match=r"reference.x: the reference needs at least [0-9.e+]+ GB"):
        wb(**{"simulation.t_final": 1e9, **REF})
    with pytest.raises(snnctrl.ScenarioError, match=r"reference.values: the reference needs at least [0-9.e+]+ GB"):
        wb(**{"simulation.t_final": 1e9, "reference.times": [0.0, 1.0], "reference.values": [[0.0, 0.0], [1.0, 0.0]]})
    big = wb(**{"network.N": 300_000_000})
    with pytest.raises(ValueError, match=r"network.N: the network needs at least [0-9.e+]+ GB of memory"):
        snnctrl.Controller(big, "snn-lqr-msif")
    with pytest.raises(ValueError, match=r"simulation: the run needs at least [0-9.e+]+ GB of memory"):
        snnctrl.simulate(big, "snn-lqr-msif")
    snnctrl.Controller(big, "lqg")  # N is unused without a network


@pytest.mark.parametrize("method", ["lqg", "snn-lqg", "snn-kf+lqr"])
def test_a_finite_but_huge_covariance_diverges_instead_of_a_bare_value_error(method):
    # found by the state fuzzer: P[0, 0] = 1e308 restored, then the Kalman-Bucy flow's
    # expm raised "expm argument: contains NaN or Inf" as a ValueError from update()
    ctrl = snnctrl.Controller(wb(**{"estimator.kalman_update": "held"}), method, seed=1)
    state = ctrl.get_state()
    o = controller_bytes_offset(state) + 3 * 32 + 16  # x_ref, x_ref_prev, x_hat; P's header
    ctrl.set_state(state[:o] + struct.pack("<d", 1e308) + state[o + 8:])
    with pytest.raises(SimulationDiverged, match=r"step 1, state -1: the estimator's numbers failed \(expm"):
        ctrl.update([0.0], ctrl.control())

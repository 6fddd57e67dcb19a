"""One stepping home: simulate, the step-wise Python API and the FMUs refuse the same bad
cases with the same message (cpp/include/snnctrl/stepping.hpp; issue 31, item 1).

Scenario cases run in all three: simulate, the loop of ``snnctrl.Plant`` /
``snnctrl.Controller``, and a controller FMU with a plant FMU through fmpy. Each must
stop at the same step and state for the same reason. The message's subject is the
method, except where the plant alone saw it: the step-wise plant and the plant FMU know
no method and say "plant" (simulate names the method it ran). Input and state cases run
in the step-wise API and the FMU, which take inputs and states.
"""

import re

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

import snnctrl
from fmu_cosim import Fmu
from fmu_helpers import short_scenario

# name -> (scenario overrides, desired state fed to the loops or None)
CASES = {
    "true state beyond the bound": ({"simulation.divergence_limit": 1.2, "reference.x": [60.0, 0.0]}, [60.0, 0.0]),
    "estimate beyond the bound at step 0": ({"simulation.xhat0": [1e10, 0.0]}, None),
    "initial state beyond a bound below 1": ({"simulation.divergence_limit": 0.5}, None),
    "a huge sensor outlier": ({"faults.outliers": [{"t": 0.2, "factor": 1e300}]}, None),
}
METHODS = ("lqg", "lqr-msif", "snn-lqr-msif")
TAIL = re.compile(r"step (\d+), state (-?\d+): (.*)$")


def tail(message):
    """(step, state, why) of a divergence message."""
    m = TAIL.search(message)
    assert m, message
    return int(m.group(1)), int(m.group(2)), m.group(3)


def stepwise(sc, method, x_ref):
    """The step-wise loop of the Plant / Controller docstring; the message that stops it."""
    with pytest.raises(snnctrl.SimulationDiverged) as err:
        plant = snnctrl.Plant(sc, seed=1)
        ctrl = snnctrl.Controller(sc, method, seed=1)
        for _ in range(sc.steps):
            u = ctrl.control()
            z = plant.step(u)
            ctrl.update(z, u, x_ref)
        ctrl.control()
    return str(err.value)


def fmu_loop(export, preset, overrides, method, x_ref, steps):
    """The FMU pair stepped as fmu_cosim.cosimulate steps it; the logged divergence."""
    ctrl = Fmu(export(preset, method, overrides=overrides, seed=1), "controller")
    plant = Fmu(export(preset, plant=True, overrides=overrides, seed=1), "plant")
    ref = np.zeros(ctrl.size("x_hat")) if x_ref is None else np.asarray(x_ref, float)
    dt = float(ctrl.md.defaultExperiment.stepSize)
    try:
        with pytest.raises(FMICallException):
            plant.start(seed=1)
            ctrl.start(seed=1, inputs={"x_ref": ref})
            for k in range(steps):
                plant.set("u", ctrl.get("u"))
                plant.do_step(k * dt, dt)
                ctrl.set("z", plant.get("z"))
                ctrl.set("x_ref", ref)
                ctrl.do_step(k * dt, dt)
        errors = [m for m in plant.errors() + ctrl.errors() if "simulation diverged" in m]
        assert len(errors) == 1, plant.errors() + ctrl.errors()
        return errors[0]
    finally:
        ctrl.close()
        plant.close()


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("case", list(CASES))
def test_every_entry_point_stops_a_bad_scenario_with_the_same_message(export, case, method):
    overrides, x_ref = CASES[case]
    sc = short_scenario("workbench", overrides)
    with pytest.raises(snnctrl.SimulationDiverged) as err:
        snnctrl.simulate(sc, method, seed=1)
    engine = str(err.value)
    got = {"simulate": engine, "step-wise": stepwise(sc, method, x_ref),
           "FMU": fmu_loop(export, "workbench", overrides, method, x_ref, sc.steps)}
    assert len({tail(m) for m in got.values()}) == 1, got
    subject = "plant" if "|x|" in engine or "measurement" in engine else f"method '{method}'"
    for where, message in got.items():
        who = f"method '{method}'" if where == "simulate" else subject
        assert message.endswith(engine[engine.index(", step "):]) and f"simulation diverged: {who}, step" in message, \
            (where, message)


def test_the_step_wise_api_and_the_fmu_refuse_a_huge_measurement_alike(export):
    sc = short_scenario("workbench")
    ctrl = snnctrl.Controller(sc, "lqg", seed=0)
    with pytest.raises(snnctrl.SimulationDiverged) as err:
        ctrl.update([1e308], ctrl.control())
    fmu = Fmu(export("workbench", "lqg"), "controller")
    try:
        fmu.start(seed=0)
        fmu.set("z", [1e308])
        with pytest.raises(FMICallException):
            fmu.do_step(0.0, sc.dt)
        assert f"fmi2DoStep: {err.value}" in fmu.errors(), fmu.errors()
        assert "|x_hat| exceeds divergence_limit" in str(err.value)
    finally:
        fmu.close()


def test_the_step_wise_api_and_the_fmu_refuse_a_bad_step_counter_alike(export):
    import struct

    from state_fuzz import layout, patched

    sc = short_scenario("workbench")
    ctrl = snnctrl.Controller(sc, "lqg", seed=0)
    state = ctrl.get_state()
    o = 8 + struct.unpack_from("<q", state, 0)[0]
    with pytest.raises(ValueError) as err:
        ctrl.set_state(state[:o] + struct.pack("<q", -1) + state[o + 8:])
    fmu = Fmu(export("workbench", "lqg"), "controller")
    try:
        fmu.start(seed=0)
        blob = fmu.slave.serializeFMUstate(fmu.slave.getFMUstate())
        k = layout(blob, fmu, spiking=False)["controller.k"][0]
        with pytest.raises(FMICallException):
            fmu.slave.setFMUstate(fmu.slave.deSerializeFMUstate(patched(blob, k, struct.pack("<q", -1))))
        assert any(m.endswith(f": {err.value}") for m in fmu.errors()), (str(err.value), fmu.errors())
    finally:
        fmu.close()


def test_the_fmus_refuse_what_cannot_fit_with_the_estimate_and_allocate_nothing_per_step(export):
    # before: a controller FMU of N = 3e8 grew to gigabytes before bad_alloc; a desired
    # state other than the scenario's was replicated over every step unchecked
    huge_n = Fmu(export("workbench", "snn-lqr-msif", overrides={"network.N": 300_000_000}), "controller")
    long_run = {"simulation.t_final": 1e9}
    moved = Fmu(export("workbench", "lqg", overrides=long_run), "controller")
    plant = Fmu(export("workbench", plant=True, overrides=long_run), "plant")
    try:
        with pytest.raises(FMICallException):
            huge_n.start()
        assert any(re.search(r"network.N: the network needs at least [0-9.e+]+ GB of memory", m)
                   for m in huge_n.errors()), huge_n.errors()
        with pytest.raises(FMICallException):
            moved.start(inputs={"x_ref": [1.0, 0.0]})
        assert any(re.search(r"x_ref: the reference needs at least [0-9.e+]+ GB of memory", m)
                   for m in moved.errors()), moved.errors()
        plant.start()  # 10^11 steps: the plant keeps nothing per step
        plant.do_step(0.0, 0.01)
        assert np.isfinite(plant.get("z")).all()
    finally:
        for f in (huge_n, moved, plant):
            f.close()

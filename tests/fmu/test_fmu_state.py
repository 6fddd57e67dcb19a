"""FMU state (get, set, serialise), several instances in one process, reset."""

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from fmu_helpers import METHODS, short_scenario
from fmu_cosim import Fmu, cosimulate


class Loop:
    """A controller and a plant instance stepped together (the order of fmu_cosim.cosimulate)."""

    def __init__(self, export, preset, method, seed, tag=""):
        self.sc = short_scenario(preset)
        self.ctrl = Fmu(export(preset, method), f"controller{tag}")
        self.plant = Fmu(export(preset, plant=True), f"plant{tag}")
        self.plant.start(seed=seed)
        self.ctrl.start(seed=seed)
        self.k = 0

    def step(self):
        dt = self.sc.dt
        u = self.ctrl.get("u")
        self.plant.set("u", u)
        self.plant.do_step(self.k * dt, dt)
        self.ctrl.set("z", self.plant.get("z"))
        self.ctrl.set("x_ref", np.zeros(self.sc.nx))
        self.ctrl.do_step(self.k * dt, dt)
        self.k += 1
        return np.concatenate([self.plant.get("x"), self.plant.get("z"), self.ctrl.get("x_hat"), self.ctrl.get("u")])

    def run(self, n):
        return np.array([self.step() for _ in range(n)])

    def close(self):
        self.ctrl.close()
        self.plant.close()


@pytest.mark.parametrize("method", METHODS)
def test_get_set_and_serialise_state_resume_bit_for_bit(export, method):
    loop = Loop(export, "workbench", method, seed=3)
    try:
        loop.run(20)
        k = loop.k
        sc_, sp_ = loop.ctrl.slave.getFMUstate(), loop.plant.slave.getFMUstate()
        first = loop.run(20)
        loop.ctrl.slave.setFMUstate(sc_)
        loop.plant.slave.setFMUstate(sp_)
        loop.k = k
        again = loop.run(20)
        np.testing.assert_array_equal(first, again)
        # Serialised, into fresh instances that were never initialised.
        bc, bp = loop.ctrl.slave.serializeFMUstate(sc_), loop.plant.slave.serializeFMUstate(sp_)
        loop.ctrl.slave.freeFMUstate(sc_)
        loop.plant.slave.freeFMUstate(sp_)
        other = Loop.__new__(Loop)
        other.sc, other.k = loop.sc, k
        other.ctrl = Fmu(export("workbench", method), "controller-b")
        other.plant = Fmu(export("workbench", plant=True), "plant-b")
        try:
            for fmu, blob in ((other.ctrl, bc), (other.plant, bp)):
                fmu.instantiate()
                state = fmu.slave.deSerializeFMUstate(blob)
                fmu.slave.setFMUstate(state)
                fmu.slave.freeFMUstate(state)
            np.testing.assert_array_equal(other.run(20), first)
        finally:
            other.close()
    finally:
        loop.close()


def test_state_of_another_fmu_is_refused(export):
    loop = Loop(export, "workbench", "lqg", seed=0)
    try:
        plant_state = loop.plant.slave.getFMUstate()
        blob = loop.plant.slave.serializeFMUstate(plant_state)
        loop.plant.slave.freeFMUstate(plant_state)
        with pytest.raises(FMICallException):
            loop.ctrl.slave.deSerializeFMUstate(blob)
        assert any("belongs to another FMU" in m for m in loop.ctrl.errors())
        with pytest.raises(FMICallException):
            loop.ctrl.slave.deSerializeFMUstate(b"garbage" * 3)
    finally:
        loop.close()


def test_instances_in_one_process_are_independent(export):
    sc = short_scenario("workbench")
    alone = {seed: cosimulate(export("workbench", "snn-lqr-msif"), export("workbench", plant=True), 30, seed=seed)
             for seed in (1, 2)}
    loops = {seed: Loop(export, "workbench", "snn-lqr-msif", seed=seed, tag=str(seed)) for seed in (1, 2)}
    try:
        rows = {1: [], 2: []}
        for _ in range(30):
            for seed in (1, 2):  # interleaved
                rows[seed].append(loops[seed].step())
        for seed in (1, 2):
            got = np.array(rows[seed])
            np.testing.assert_array_equal(got[:, :2], alone[seed]["x"][1:31])
            np.testing.assert_array_equal(got[:, 3:5], alone[seed]["x_hat"][1:31])
        assert not np.array_equal(np.array(rows[1]), np.array(rows[2]))
    finally:
        for loop in loops.values():
            loop.close()
    assert sc.steps >= 30


def test_reset_starts_over(export):
    loop = Loop(export, "workbench", "snn-msif+lqr", seed=6)
    try:
        first = loop.run(10)
        for fmu in (loop.ctrl, loop.plant):
            fmu.slave.reset()
            fmu.slave.setupExperiment(startTime=0.0)
            fmu.slave.enterInitializationMode()
            fmu.set_seed(6)
            fmu.slave.exitInitializationMode()
        loop.k = 0
        np.testing.assert_array_equal(loop.run(10), first)
    finally:
        loop.close()

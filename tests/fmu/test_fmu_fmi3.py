"""The FMI 3.0 variant: array variables, the scenario's matrices as array parameters."""

import math
import re
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

import snnctrl
from fmu_cosim import Fmu, cosimulate
from fmu_helpers import METHODS, assert_matches, short_scenario


@pytest.mark.parametrize("method", METHODS + ("plant",))
@pytest.mark.parametrize("preset", ["workbench", "rendezvous-paper-code"])
def test_fmpy_validate_fmi3(export, preset, method):
    path = export(preset, method, fmi=3) if method != "plant" else export(preset, plant=True, fmi=3)
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.fmiVersion == "3.0"
    with zipfile.ZipFile(path) as zf:
        ident = md.coSimulation.modelIdentifier
        assert f"binaries/x86_64-linux/{ident}.so" in zf.namelist()


def test_arrays_and_matrices(export):
    md = read_model_description(str(export("rendezvous", "snn-lqr-msif", fmi=3)))
    by = {v.name: v for v in md.modelVariables}
    dims = {n: [int(d.start) for d in by[n].dimensions] for n in ("z", "x_ref", "u", "x_hat", "A", "B", "C", "Kc")}
    assert dims == {"z": [3], "x_ref": [6], "u": [3], "x_hat": [6], "A": [6, 6], "B": [6, 3], "C": [3, 6],
                    "Kc": [3, 6]}
    sc = short_scenario("rendezvous")
    a = np.array([float(v) for v in by["A"].start.split()]).reshape(6, 6)  # row-major
    np.testing.assert_array_equal(a, sc.A)
    assert by["Kc"].causality == "calculatedParameter" and by["seed"].type == "UInt64"


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("preset", ["workbench", "rendezvous"])
def test_fmi3_closed_loop_matches_in_process_run(export, preset, method):
    sc = short_scenario(preset)
    out = cosimulate(export(preset, method, fmi=3), export(preset, plant=True, fmi=3), sc.steps, seed=4)
    assert_matches(out, snnctrl.simulate(sc, method, seed=4))


def test_true_state_input_fmi3(export):
    sc = short_scenario("workbench-paper-code")
    out = cosimulate(export("workbench-paper-code", "lqr-msif", fmi=3),
                     export("workbench-paper-code", plant=True, fmi=3), sc.steps, seed=1)
    assert_matches(out, snnctrl.simulate(sc, "lqr-msif", seed=1))


def test_matrix_parameters_override_the_scenario(export):
    # Controller: LQR weights and the initial estimate; plant: the initial state.
    Qc, Rc, xhat0, x0 = np.diag([4.0, 0.5]), np.array([[2.0]]), np.array([9.0, 0.5]), np.array([8.0, -1.0])
    sc = short_scenario("workbench", {"controller.Qc": Qc.tolist(), "controller.Rc": Rc.tolist(),
                                      "simulation.xhat0": xhat0.tolist(), "simulation.x0": x0.tolist()})
    for method in ("lqg", "snn-lqr-msif"):
        ctrl = Fmu(export("workbench", method, fmi=3), "controller")
        plant = Fmu(export("workbench", plant=True, fmi=3), "plant")
        try:
            plant.start(seed=2, parameters={"x0": x0})
            ctrl.start(seed=2, parameters={"Qc": Qc.ravel(), "Rc": Rc.ravel(), "xhat0": xhat0})
            np.testing.assert_allclose(ctrl.get("Kc"), snnctrl.lqr(sc.A, sc.B, Qc, Rc)[0].ravel(), rtol=1e-12)
            ref = snnctrl.simulate(sc, method, seed=2)
            for k in range(sc.steps):
                np.testing.assert_allclose(plant.get("x"), ref.x[k], rtol=0, atol=1e-9)
                np.testing.assert_allclose(ctrl.get("x_hat"), ref.x_hat[k], rtol=0, atol=1e-9)
                plant.set("u", ctrl.get("u"))
                plant.do_step(k * sc.dt, sc.dt)
                ctrl.set("z", plant.get("z"))
                ctrl.set("x_ref", [0.0, 0.0])
                ctrl.do_step(k * sc.dt, sc.dt)
        finally:
            ctrl.close()
            plant.close()


def test_fmi3_state_round_trip(export):
    sc = short_scenario("workbench")
    ctrl, plant = Fmu(export("workbench", "snn-msif+lqr", fmi=3), "c"), Fmu(export("workbench", plant=True, fmi=3), "p")

    def step(k):
        plant.set("u", ctrl.get("u"))
        plant.do_step(k * sc.dt, sc.dt)
        ctrl.set("z", plant.get("z"))
        ctrl.do_step(k * sc.dt, sc.dt)
        return np.concatenate([plant.get("x"), ctrl.get("x_hat")])

    try:
        plant.start(seed=1)
        ctrl.start(seed=1)
        for k in range(10):
            step(k)
        cs, ps = ctrl.slave.getFMUState(), plant.slave.getFMUState()
        blob = ctrl.slave.serializeFMUState(cs)
        first = [step(k) for k in range(10, 20)]
        ctrl.slave.setFMUState(ctrl.slave.deserializeFMUState(blob))
        plant.slave.setFMUState(ps)
        np.testing.assert_array_equal([step(k) for k in range(10, 20)], first)
        ctrl.slave.freeFMUState(cs)
        plant.slave.freeFMUState(ps)
    finally:
        ctrl.close()
        plant.close()


def test_fmi3_errors(export):
    ctrl = Fmu(export("workbench", "lqg", fmi=3), "c")
    try:
        ctrl.start()
        with pytest.raises(FMICallException):
            ctrl.slave.getFloat64([ctrl.vars["x_hat"].valueReference], nValues=1)  # x_hat has 2 elements
        assert any("nValues = 1" in m for m in ctrl.errors())
        ctrl.slave.reset()
        ctrl.slave.enterInitializationMode(startTime=0.0)
        ctrl.slave.exitInitializationMode()
        with pytest.raises(FMICallException):
            ctrl.slave.setFloat64([ctrl.vars["z"].valueReference], [math.inf])
        assert any("z[1]: not a finite number" in m for m in ctrl.errors())
        ctrl.slave.reset()
        with pytest.raises(FMICallException):
            ctrl.slave.setFloat64([ctrl.vars["A"].valueReference], [0.0, 1.0, 0.0, math.nan])
        assert any("A[2,2]: not a finite number" in m for m in ctrl.errors())
        ctrl.slave.reset()
        with pytest.raises(FMICallException):
            ctrl.slave.enterEventMode()
        assert any("event mode is not supported" in m for m in ctrl.errors())
        # A type the FMU does not have, with a null value-reference array: an error, no crash.
        import ctypes

        raw = ctrl.slave.dll.fmi3GetInt8
        raw.restype = ctypes.c_int
        status = raw(ctypes.c_void_p(ctrl.slave.component), None, ctypes.c_size_t(1), None, ctypes.c_size_t(0))
        assert status == 3  # fmi3Error
        assert any("null value reference" in m for m in ctrl.errors())
    finally:
        ctrl.close()


@pytest.mark.skipif(shutil.which("nm") is None or shutil.which("readelf") is None, reason="needs binutils")
def test_fmi3_binary_exports_fmi3_only(export, tmp_path):
    with zipfile.ZipFile(export("workbench", "lqg", fmi=3)) as zf:
        zf.extract("binaries/x86_64-linux/snnctrl_controller.so", tmp_path)
    so = tmp_path / "binaries" / "x86_64-linux" / "snnctrl_controller.so"
    out = subprocess.run(["nm", "-D", "--defined-only", str(so)], check=True, capture_output=True, text=True).stdout
    exported = {line.split()[-1] for line in out.splitlines() if line.strip()}
    assert len(exported) == 75 and all(re.match(r"^fmi3[A-Za-z0-9]+$", s) for s in exported)

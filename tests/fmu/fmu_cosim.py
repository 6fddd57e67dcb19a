"""A Gauss-Seidel co-simulation master for the snnctrl FMUs, written against fmpy only.

Order per communication step (docs/theory.md section 3): read the controller's u (after
giving it the plant's true state if it has an ``x_true`` input), step the plant with u,
hand the plant's new z to the controller with the desired state, step the controller.
"""

import shutil
from ctypes import byref

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE)
from fmpy.fmi3 import FMU3Slave
from fmpy.logging import addLoggerProxy

STATUS = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")


class Fmu:
    """An instantiated co-simulation FMU with name-based access to its variables."""

    def __init__(self, path, instance_name, guid=None):
        self.md = read_model_description(str(path))
        self.fmi3 = self.md.fmiVersion.startswith("3")
        self.dir = extract(str(path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        cls = FMU3Slave if self.fmi3 else FMU2Slave
        token = guid or (self.md.instantiationToken if self.fmi3 else self.md.guid)
        kwargs = dict(unzipDirectory=self.dir, modelIdentifier=self.md.coSimulation.modelIdentifier,
                      instanceName=instance_name)
        kwargs["guid"] = token  # fmpy names the FMI 3 instantiationToken guid too
        self.slave = cls(**kwargs)
        self.messages = []  # (status, category, message) of every logger call
        self._instantiated = False

    def instantiate(self, logging_on=False):
        """Instantiate with a logger that records every message in ``self.messages``."""
        if self.fmi3:
            def log3(env, status, category, message):
                self.messages.append((STATUS[status], category.decode(), message.decode()))

            self.slave.instantiate(loggingOn=logging_on, logMessage=log3)
        else:
            def log2(env, name, status, category, message):
                self.messages.append((STATUS[status], category.decode(), message.decode()))

            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(log2)
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            addLoggerProxy(byref(cb))  # formats the printf-style message
            self._callbacks = cb
            self.slave.instantiate(callbacks=cb, loggingOn=logging_on)
        self._instantiated = True

    def errors(self):
        """The logged error messages."""
        return [m for s, _, m in self.messages if s == "Error"]

    # ----------------------------------------------------------------- variables
    def has(self, name):
        return name in self.vars or f"{name}[1]" in self.vars

    def size(self, name):
        if self.fmi3:
            v = self.vars[name]
            return int(np.prod([int(d.start) for d in v.dimensions])) if v.dimensions else 1
        n = 0
        while f"{name}[{n + 1}]" in self.vars:
            n += 1
        return n or 1

    def refs(self, name):
        if self.fmi3 or name in self.vars:
            return [self.vars[name].valueReference]
        return [self.vars[f"{name}[{i + 1}]"].valueReference for i in range(self.size(name))]

    def get(self, name):
        refs = self.refs(name)
        if self.fmi3:
            return np.asarray(self.slave.getFloat64(refs, nValues=self.size(name)))
        return np.asarray(self.slave.getReal(refs))

    def set(self, name, values):
        values = [float(v) for v in np.ravel(values)]
        if self.fmi3:
            self.slave.setFloat64(self.refs(name), values)
        else:
            self.slave.setReal(self.refs(name), values)

    def set_parameter(self, name, value):
        v = self.vars[name]
        if v.type in ("Integer", "Int32"):
            (self.slave.setInt32 if self.fmi3 else self.slave.setInteger)([v.valueReference], [int(value)])
        elif v.type == "UInt64":
            self.slave.setUInt64([v.valueReference], [int(value)])
        else:
            self.set(name, value)

    def get_int(self, name):
        v = self.vars[name]
        return (self.slave.getInt32 if self.fmi3 else self.slave.getInteger)([v.valueReference])[0]

    def set_seed(self, seed):
        if self.fmi3:
            self.slave.setUInt64(self.refs("seed"), [int(seed)])
        else:
            self.slave.setInteger(self.refs("seed"), [int(seed)])

    # --------------------------------------------------------------- life cycle
    def start(self, seed=None, parameters=None, inputs=None):
        """Instantiate, set parameters and inputs in initialisation mode, initialise."""
        self.instantiate()
        if self.fmi3:
            self.slave.enterInitializationMode(startTime=0.0)
        else:
            self.slave.setupExperiment(startTime=0.0)
            self.slave.enterInitializationMode()
        if seed is not None:
            self.set_seed(seed)
        for name, value in (parameters or {}).items():
            self.set_parameter(name, value)
        for name, value in (inputs or {}).items():
            self.set(name, value)
        self.slave.exitInitializationMode()

    def do_step(self, t, h):
        self.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def close(self):
        if self._instantiated:
            try:
                self.slave.terminate()
            except Exception:  # noqa: BLE001 - already in an error state
                pass
            self.slave.freeInstance()
            self._instantiated = False
        shutil.rmtree(self.dir, ignore_errors=True)


def cosimulate(controller_fmu, plant_fmu, steps, seed=0, x_ref=None, dt=None, substeps=1, parameters=None):
    """Run the closed loop of a controller FMU and a plant FMU.

    Parameters
    ----------
    controller_fmu, plant_fmu : str or pathlib.Path
    steps : int
        Number of communication steps.
    seed : int
        Seed of both FMUs.
    x_ref : numpy.ndarray, optional
        Desired state per communication step, shape (steps + 1, nx); default zero.
    dt : float, optional
        The scenario's dt (default: the controller's DefaultExperiment stepSize).
    substeps : int
        Communication step in units of dt.
    parameters : dict, optional
        Controller parameters to set before initialisation (name -> value).

    Returns
    -------
    dict with arrays t, x, x_hat, u, z (rows: communication points) and, for the
    spiking controllers, spikes and active_fraction.
    """
    ctrl = Fmu(controller_fmu, "controller")
    plant = Fmu(plant_fmu, "plant")
    try:
        dt = dt or ctrl.md.defaultExperiment.stepSize
        dt = float(dt)
        h = substeps * dt
        nx = ctrl.size("x_hat")
        ref = np.zeros((steps + 1, nx)) if x_ref is None else np.asarray(x_ref, dtype=float)
        plant.start(seed=seed)
        ctrl.start(seed=seed, parameters=parameters, inputs={"x_ref": ref[0]})
        true_state = ctrl.has("x_true")
        spiking = ctrl.has("spikes")
        rec = {k: [] for k in ("x", "x_hat", "u", "z", "spikes", "active_fraction")}

        def record():
            rec["x"].append(plant.get("x"))
            rec["x_hat"].append(ctrl.get("x_hat"))
            rec["u"].append(u)
            rec["z"].append(plant.get("z"))
            if spiking:
                rec["spikes"].append(ctrl.get_int("spikes"))
                rec["active_fraction"].append(ctrl.get("active_fraction")[0])

        for k in range(steps + 1):
            if true_state:
                ctrl.set("x_true", plant.get("x"))
            u = ctrl.get("u")
            record()
            if k == steps:
                break
            t = k * h
            plant.set("u", u)
            plant.do_step(t, h)
            ctrl.set("z", plant.get("z"))
            ctrl.set("x_ref", ref[k])
            ctrl.do_step(t, h)
        out = {k: np.array(v) for k, v in rec.items() if v}
        out["t"] = np.arange(steps + 1) * h
        return out
    finally:
        ctrl.close()
        plant.close()

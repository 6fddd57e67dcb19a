"""Corrupted and crafted FMU states (format 4: the bytes, then an FNV-1a checksum of them).

``StateTarget`` holds one initialised FMU instance, a serialised state of it and the
outputs that follow that state; ``try_state`` feeds it a byte string and classifies the
outcome, ``intact`` checks that the instance still continues from its own state bit for
bit. Used by tests/fmu (fixed cases) and tests/fuzz (many cases).
"""

import math
import struct

import numpy as np
from fmpy.fmi1 import FMICallException

from fmu_cosim import Fmu

FNV_OFFSET, FNV_PRIME = 0xCBF29CE484222325, 0x100000001B3


def checksum(body):
    """The state's trailing checksum of ``body`` (FNV-1a, 64 bits, little endian)."""
    h = FNV_OFFSET
    for b in body:
        h = ((h ^ b) * FNV_PRIME) & 0xFFFFFFFFFFFFFFFF
    return struct.pack("<Q", h)


def resealed(blob):
    """``blob`` with its checksum recomputed: a crafted state the checksum cannot catch."""
    return bytes(blob[:-8]) + checksum(blob[:-8])


#: Values that break readers: lengths beyond the data, sizes that overflow when
#: multiplied, negative counters, NaN/Inf, ranges' edges (8, 4 and 1 bytes).
INTERESTING = (
    [struct.pack("<q", v) for v in (-1, 0, 1, 2, 3, 2**31, 2**61, 2**62 + 1, 10**9, 2**63 - 1)]
    + [struct.pack("<d", v) for v in (math.nan, math.inf, -math.inf, 1e308, -0.0, 5e-324)]
    + [struct.pack("<i", v) for v in (-1, 0, 10**9, 2**31 - 1, 10**7 + 1)]
    + [bytes([v]) for v in (0, 1, 2, 0x7F, 0x80, 0xFF)]
)


class StateTarget:
    """An FMU instance stepped ``warmup`` steps, its state, and what follows it.

    Parameters
    ----------
    path : pathlib.Path
        The ``.fmu`` file.
    dt : float
        The scenario's step.
    seed : int
    warmup, follow : int
        Steps before the state is taken, and steps compared after it.
    """

    def __init__(self, path, dt, seed=1, warmup=5, follow=3):
        self.fmu = Fmu(path, "fuzz")
        self.fmu.start(seed=seed)
        self.dt, self.follow = dt, follow
        self.outputs = [v.valueReference for v in self.fmu.md.modelVariables
                        if v.causality == "output" and v.type == "Real"]
        for k in range(warmup):
            self.fmu.do_step(k * dt, dt)
        s = self.fmu.slave.getFMUstate()
        self.blob = bytes(self.fmu.slave.serializeFMUstate(s))
        self.fmu.slave.freeFMUstate(s)
        self.t0 = warmup * dt
        self.expected = self._follow(self.t0)

    def _follow(self, t):
        rows = []
        for j in range(self.follow):
            self.fmu.do_step(t + j * self.dt, self.dt)
            rows.append(self.fmu.slave.getReal(self.outputs))
        return np.array(rows)

    def _set(self, blob):
        state = self.fmu.slave.deSerializeFMUstate(blob)
        try:
            self.fmu.slave.setFMUstate(state)
        finally:
            self.fmu.slave.freeFMUstate(state)

    def try_state(self, blob):
        """Outcome of restoring ``blob``.

        Returns
        -------
        str
            ``"refused"`` (a logged fmi2Error at deserialisation or restore),
            ``"accepted"`` (restored; the steps after it gave finite outputs or a logged
            error) or ``"silent-non-finite"`` (restored and stepped without an error into
            non-finite outputs: a silent wrong result).
        """
        try:
            self._set(blob)
        except FMICallException:
            return "refused"
        try:
            t = self.fmu.slave.getRealStatus(2)  # fmi2LastSuccessfulTime
            for j in range(self.follow):
                self.fmu.do_step(t + j * self.dt, self.dt)
                if not np.all(np.isfinite(self.fmu.slave.getReal(self.outputs))):
                    return "silent-non-finite"
        except FMICallException:
            pass
        return "accepted"

    def intact(self):
        """The instance restores its own state and continues bit for bit as before."""
        self._set(self.blob)
        return np.array_equal(self._follow(self.t0), self.expected)

    def close(self):
        self.fmu.close()


def _i64(blob, o):
    return struct.unpack_from("<q", blob, o)[0]


class Fields:
    """Named fields of a state's bytes from ``offset`` on: ``fields = {name: (offset, length)}``.

    The core parts (:meth:`plant`, :meth:`controller`) follow the stepping plant and
    controller's save functions (stepping.cpp, plant.cpp, controllers.cpp, network.cpp),
    which the FMU states and the step-wise states share.
    """

    def __init__(self, blob, offset=0):
        self.blob, self.o, self.fields = blob, offset, {}

    def take(self, name, n):
        self.fields[name] = (self.o, n)
        self.o += n

    def sized(self, name, unit=1):
        self.take(name, 8 + unit * _i64(self.blob, self.o))

    def mat(self, name):
        self.take(name, 16 + 8 * _i64(self.blob, self.o) * _i64(self.blob, self.o + 8))

    def plant(self):
        self.mat("plant.x"), self.take("plant.k", 8), self.take("plant.process_rng", 32)
        self.take("plant.sensor_rng", 32), self.mat("plant.z")

    def controller(self, spiking):
        self.take("controller.k", 8), self.take("controller.length", 8)
        self.mat("controller.x_ref"), self.mat("controller.x_ref_prev")
        self.mat("estimator.x"), self.mat("estimator.P"), self.mat("estimator.K")
        if spiking:
            self.mat("controller.u"), self.mat("network.V"), self.mat("network.r"), self.mat("network.y")
            self.sized("network.spikes", 4), self.sized("network.active", 1)
            self.take("network.rng", 160)
        else:
            self.take("prediction_rng", 32)

    def end(self, size):
        """The fields, once they cover ``size`` bytes exactly."""
        if self.o != size:
            raise ValueError(f"state layout: {self.o} bytes parsed of {size}")
        return self.fields


def layout(blob, fmu, spiking):
    """Named fields of a state: ``{name: (offset, length)}`` (offsets into ``blob``).

    Follows fmu/src/glue_state.cpp (header), scenario_model.cpp (parameters, signals) and
    the core's save functions (:class:`Fields`).

    Parameters
    ----------
    blob : bytes
    fmu : fmu_cosim.Fmu
        The FMU the state belongs to (its input and output counts).
    spiking : bool
        Whether a controller state holds a spiking network.
    """
    md = fmu.md.modelVariables
    n_in = 8 * sum(v.causality == "input" for v in md)
    n_out = sum(8 if v.type == "Real" else 4 for v in md if v.causality == "output")
    f = Fields(blob)
    f.take("magic", 8), f.take("format", 4), f.sized("guid"), f.take("phase", 1), f.take("start_time", 8)
    f.take("model_length", 8), f.sized("parameters"), f.take("inputs", n_in), f.take("built", 1)
    f.sized("built_parameters"), f.take("outputs", n_out), f.take("core_length", 8)
    if fmu.md.coSimulation.modelIdentifier.endswith("plant"):
        f.plant()
    else:
        f.mat("controller.built_x_ref")
        f.controller(spiking)
    fields = f.end(len(blob) - 8)
    fields["checksum"] = (len(blob) - 8, 8)
    return fields


def stepwise_layout(blob, plant, spiking):
    """Named fields of a step-wise ``Plant`` / ``Controller`` state (``get_state()``):
    the identity header (its length and text), then the core part (:class:`Fields`)."""
    f = Fields(blob)
    f.sized("identity")
    f.plant() if plant else f.controller(spiking)
    return f.end(len(blob))


def patched(blob, offset, data, reseal=True):
    """``blob`` with ``data`` written at ``offset`` (and the checksum recomputed)."""
    out = bytearray(blob)
    out[offset:offset + len(data)] = data
    return resealed(out) if reseal else bytes(out)

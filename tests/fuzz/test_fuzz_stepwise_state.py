"""Fuzz: corrupted and crafted step-wise states and pickles, for the plant and every
method's controller, with and without a reference.

A state from ``get_state()`` (or the state inside a pickle) is changed: bytes flipped,
set, dropped, added or swapped anywhere (corrupted), or a value from
``state_fuzz.INTERESTING`` written into a field and then anywhere (crafted; the step-wise
states have no checksum, so every change reaches the field checks). Each must be refused
with a ``ValueError`` naming the state, leaving the instance exactly as it was, or
restore into a run that steps on with finite outputs or a ``SimulationDiverged``; after
an accepted case the instance must still restore its own state and continue bit for
bit. Any other exception fails the test; a crash ends the process.
"""

import pickle
import random
import time

import numpy as np
import pytest

import snnctrl
from conftest import SEED
from fmu_helpers import short_scenario
from state_fuzz import INTERESTING, stepwise_layout
from test_fuzz_fmu_state import corrupted, crafted_offsets

KINDS = [None] + list(snnctrl.methods())  # None: the plant
REFERENCES = {"no-reference": {}, "reference": {"reference.x": [1.0, 0.0]}}
SHARE = len(KINDS) * len(REFERENCES)  # the file's budget, shared
FOLLOW = 3  # steps compared after a restored state


class Target:
    """A step-wise plant or controller stepped a few steps, its state and what follows it."""

    def __init__(self, scenario, method):
        self.method = method
        self.obj = snnctrl.Plant(scenario, seed=SEED) if method is None else \
            snnctrl.Controller(scenario, method, seed=SEED)
        rng = np.random.default_rng(SEED)
        self.inputs = rng.normal(size=(5 + FOLLOW, 1))  # u (plant) or z (controller), fixed
        for k in range(5):
            self._step(k)
        self.blob = self.obj.get_state()
        self.pickled = self.obj.__getstate__()
        self.expected = self._follow()

    def _step(self, k):
        if self.method is None:
            return self.obj.step(self.inputs[k])
        u = self.obj.control()
        self.obj.update(self.inputs[k], u)
        return np.concatenate([u, self.obj.x_hat, np.asarray(self.obj.spikes, float)])

    def _follow(self):
        return [np.array(self._step(5 + j)) for j in range(FOLLOW)]

    def restore(self, blob, via_pickle):
        """Restore ``blob`` by set_state or through a pickle of it (a fresh object then)."""
        if not via_pickle:
            self.obj.set_state(blob)
            return self.obj
        fresh = type(self.obj).__new__(type(self.obj))
        fresh.__setstate__(pickle.loads(pickle.dumps({**self.pickled, "state": blob})))
        return fresh

    def try_state(self, blob, via_pickle):
        """``"refused"``, ``"accepted"`` or ``"accepted diverged"``; fails on anything else."""
        before = self.obj.get_state()
        try:
            target = self.restore(blob, via_pickle)
        except ValueError as e:
            assert str(e).startswith("state: "), f"refused without naming the state: {e}"
            assert self.obj.get_state() == before, "a refused state changed the instance"
            return "refused"
        keep, self.obj = self.obj, target
        try:
            for out in self._follow():
                assert np.isfinite(out).all(), "stepped into non-finite outputs silently"
            return "accepted"
        except snnctrl.SimulationDiverged:
            return "accepted diverged"
        except ValueError as e:  # an accepted counter at its limit may refuse the next step
            assert "2^53" in str(e), e
            return "accepted diverged"
        finally:
            self.obj = keep

    def intact(self):
        self.obj.set_state(self.blob)
        return all(np.array_equal(a, b) for a, b in zip(self._follow(), self.expected))


@pytest.mark.parametrize("reference", list(REFERENCES))
@pytest.mark.parametrize("method", KINDS, ids=lambda m: m or "plant")
def test_fuzz_stepwise_states(budget, method, reference):
    rng = random.Random(f"{SEED}-{method}-{reference}")
    t = Target(short_scenario("workbench", REFERENCES[reference]), method)
    spiking = bool(method) and snnctrl.method_info(method).spiking
    fields = stepwise_layout(t.blob, method is None, spiking)
    end_corrupt = budget.restart() - budget.seconds * 0.5  # half corrupted, half crafted
    i = 0
    while time.monotonic() < end_corrupt:
        via_pickle = i % 4 == 3  # a quarter through pickles
        outcome = t.try_state(corrupted(rng, t.blob), via_pickle)
        budget.count(f"corrupted{' pickle' if via_pickle else ''} {outcome}")
        i += 1
    assert t.intact()
    covered = set()
    for i, off in enumerate(crafted_offsets(rng, fields, len(t.blob))):
        if not budget.left():
            break
        data = rng.choice(INTERESTING)[: len(t.blob) - off]
        blob = bytearray(t.blob)
        blob[off:off + len(data)] = data
        via_pickle = i % 4 == 3
        outcome = t.try_state(bytes(blob), via_pickle)
        budget.count(f"crafted{' pickle' if via_pickle else ''} {outcome}")
        covered.update(n for n, (o, k) in fields.items() if o <= off < o + k)
        if outcome != "refused" or i % 10 == 0:
            assert t.intact(), f"offset {off}: the instance no longer restores its own state"
    missing = set(fields) - covered
    assert not missing, f"fields without a crafted case (raise SNNCTRL_FUZZ_SECONDS): {sorted(missing)}"

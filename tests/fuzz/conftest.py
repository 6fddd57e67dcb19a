"""The fuzz stage (scripts/fuzz.sh): fixed seed, time budget, every outcome counted.

``SNNCTRL_FUZZ_SEED`` (default 11) seeds every generator; ``SNNCTRL_FUZZ_SECONDS``
(default 20) is each test file's budget, shared by its parametrised cases. A test stops drawing cases when its budget is spent
and reports how many it tried (``-s`` shows the tallies); any crash ends the process, any
hang trips the watchdog (faulthandler) and any silent acceptance fails the test.
"""

import faulthandler
import os
import pathlib
import sys
import time

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "fmu"))  # fmu_cosim, state_fuzz
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))  # write_failures

from fmu_helpers import short_scenario  # noqa: E402
from snnctrl.fmu_export import export_fmu  # noqa: E402

SEED = int(os.environ.get("SNNCTRL_FUZZ_SEED", "11"))
SECONDS = float(os.environ.get("SNNCTRL_FUZZ_SECONDS", "20"))


class Budget:
    """``while budget.left(): ...`` until the time is spent; ``tally`` counts outcomes."""

    def __init__(self, seconds):
        self.seconds = seconds
        self.end = time.monotonic() + seconds
        self.tally = {}

    def restart(self):
        """Start the budget now (after a test's setup), and return its end."""
        self.end = time.monotonic() + self.seconds
        return self.end

    def left(self):
        return time.monotonic() < self.end

    def count(self, outcome):
        self.tally[outcome] = self.tally.get(outcome, 0) + 1


@pytest.fixture
def budget(request):
    """A :class:`Budget` of ``SECONDS`` divided by the test's ``share`` (its parametrised cases)."""
    share = getattr(request.module, "SHARE", 1)
    b = Budget(SECONDS / share)
    faulthandler.dump_traceback_later(SECONDS / share * 4 + 120, exit=True)  # a hang ends the run loudly
    yield b
    faulthandler.cancel_dump_traceback_later()
    print(f"\n[fuzz] {request.node.name}: seed {SEED}, {sum(b.tally.values())} cases: {b.tally}")


@pytest.fixture(scope="session")
def export(tmp_path_factory):
    """``export(preset, method=None, plant=False)`` -> path of an FMU exported once."""
    folder = tmp_path_factory.mktemp("fmus")
    cache = {}

    def get(preset, method="snn-lqr-msif", plant=False):
        key = (preset, None if plant else method, plant)
        if key not in cache:
            name = f"{preset}-{'plant' if plant else method.replace('+', '_')}.fmu"
            cache[key] = export_fmu(short_scenario(preset), folder / name, method=method, plant=plant, seed=0)
        return cache[key]

    return get

"""Fixtures of the FMU tests: FMUs exported once per session into a temporary folder.

The tests use the exported ``.fmu`` files through fmpy only; ``snnctrl.simulate`` gives
the in-process reference. Horizons are shortened to keep the suite fast.
"""

import pytest

from fmu_helpers import short_scenario
from snnctrl.fmu_export import export_fmu


@pytest.fixture(scope="session")
def export(tmp_path_factory):
    """``export(preset, method=None, plant=False, fmi=2, overrides=None, seed=0)`` -> path of a cached FMU."""
    folder = tmp_path_factory.mktemp("fmus")
    cache = {}

    def get(preset, method="snn-lqr-msif", plant=False, fmi=2, overrides=None, seed=0):
        key = repr((preset, None if plant else method, plant, fmi, sorted((overrides or {}).items()), seed))
        if key not in cache:
            name = f"fmu{len(cache)}-{preset}-{'plant' if plant else method.replace('+', '_')}-fmi{fmi}.fmu"
            cache[key] = export_fmu(short_scenario(preset, overrides), folder / name, method=method, plant=plant,
                                    fmi_version=fmi, seed=seed)
        return cache[key]

    return get

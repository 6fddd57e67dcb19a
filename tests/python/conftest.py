import pytest

import snnctrl


@pytest.fixture
def short_workbench():
    """The corrected workbench preset cut to 3 s."""
    return snnctrl.load_scenario("workbench").with_overrides({"simulation.t_final": 3.0, "simulation.t_avg": 2.0})


@pytest.fixture
def short_rendezvous():
    """The corrected rendezvous preset cut to 60 s."""
    return snnctrl.load_scenario("rendezvous").with_overrides({"simulation.t_final": 60.0, "simulation.t_avg": 50.0})

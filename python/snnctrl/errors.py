"""Exceptions raised by snnctrl."""

from ._core import SimulationDiverged

SimulationDiverged.__doc__ = """A run left the finite, bounded region (or its network ran away).

Attributes
----------
step : int
    Step index at which it was detected.
state : int
    Index of the offending state (-1 for the network spike cap).
"""


class ScenarioError(ValueError):
    """A scenario file or dictionary is unreadable or invalid; the message names the key."""


__all__ = ["ScenarioError", "SimulationDiverged"]

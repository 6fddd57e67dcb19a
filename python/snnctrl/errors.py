"""Exceptions raised by snnctrl."""

from ._core import SimulationDiverged


class ScenarioError(ValueError):
    """A scenario file or dictionary is unreadable or invalid; the message names the key."""


__all__ = ["ScenarioError", "SimulationDiverged"]

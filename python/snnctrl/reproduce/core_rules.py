"""Rules of the core that the reproduction needs before the core exposes them.

Each rule lives here once, written as the core computes it, so that replacing it by
the core's own function is one edit.
"""

import math


def core_round(x):
    """Round half away from zero, as C++ ``std::lround`` (Python's ``round`` rounds halves to even).

    Parameters
    ----------
    x : float
    """
    a = abs(float(x))
    n = math.floor(a)
    if a - n >= 0.5:  # exact for doubles below 2**52
        n += 1
    return int(math.copysign(n, x))


# TODO(core): replace by the core's Scenario.step_of(t).
def step_of(scenario, t):
    """The step of time ``t`` (s), ``lround(t / dt)``, as the core converts outlier and silencing times.

    Parameters
    ----------
    scenario : Scenario
    t : float
    """
    return core_round(float(t) / scenario.dt)


# TODO(core): replace by the core's silenced count per silencing event.
def silenced_count(fraction, N):
    """Neurons the core switches off for a silenced share of ``N``: ``lround(fraction * N)``.

    Parameters
    ----------
    fraction : float
    N : int
    """
    return core_round(float(fraction) * N)

"""Readable state names of a scenario's model (shared by tables and figures)."""

_BY_KIND = {
    "clohessy-wiltshire": ["x (m)", "y (m)", "z (m)", "vx (m/s)", "vy (m/s)", "vz (m/s)"],
    "double-integrator": ["x1", "x2"],
}


def state_labels(scenario):
    """Readable state names for the presets' models.

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    list of str
    """
    names = _BY_KIND.get(scenario.config["model"]["kind"])
    return list(names) if names else [f"x{i + 1}" for i in range(scenario.nx)]

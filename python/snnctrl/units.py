"""Changes of state units: the same custom scenario written in other units.

A diagonal change ``x' = T x`` (metres to millimetres, pascals to kilopascals, ...)
changes the numbers of a scenario but not the physics: the LQR gain becomes
``K T^-1``, the Kalman gain ``T L``, every trajectory ``T x``. The Riccati solvers
accept a problem whatever its units (docs/theory.md section 5), so a scenario and
:func:`change_state_units` of it run the same closed loop.
"""

import copy

import numpy as np

from .errors import ScenarioError
from .scenario import Scenario


def change_state_units(scenario, T):
    """Return the scenario with its states in new units, ``x' = T x`` (``T`` diagonal).

    Parameters
    ----------
    scenario : Scenario
        A scenario with ``model.kind = "custom"``.
    T : array_like, shape (nx,)
        The diagonal of ``T``, positive and finite: ``T[i]`` new units per old unit of
        state ``i`` (1000 for metres to millimetres).

    Returns
    -------
    Scenario
        A new scenario with ``A' = T A T^-1``, ``B' = T B``, ``C' = C T^-1``,
        ``Q' = T Q T``, ``P0' = T P0 T``, ``x0' = T x0``, ``xhat0' = T xhat0``,
        ``Qc' = T^-1 Qc T^-1``, the reference ``T x_ref`` and an explicit
        ``network.state_scale`` times ``T``; ``R``, ``Rc``, ``u_max``, the decoders
        (network coordinates) and everything else unchanged. ``divergence_limit`` is
        multiplied by ``max(T) max(1, |x0|) / max(1, |x0'|)``, so the new run is not
        stopped where the old one is not (the limit bounds ``|x_i|`` in one unit for
        every state).

    Raises
    ------
    ScenarioError
        If the model is not custom (the presets' models build their own matrices), or
        ``T`` has the wrong length or an entry that is not positive and finite.
    """
    cfg = copy.deepcopy(scenario.config)
    kind = cfg["model"]["kind"]
    if kind != "custom":
        raise ScenarioError(f"model.kind: change_state_units needs a custom model (A, B, C given), not {kind!r}")
    t = _diagonal(T, scenario.nx)
    m = _dense(scenario)
    Ti = 1.0 / t
    cfg["model"].update(A=_rows(t[:, None] * m["A"] * Ti), B=_rows(t[:, None] * m["B"]), C=_rows(m["C"] * Ti))
    sim = cfg["simulation"]
    sim.update(x0=_rows(t * m["x0"]), xhat0=_rows(t * m["xhat0"]), P0=_rows(_sym(t[:, None] * m["P0"] * t)))
    sim["divergence_limit"] = sim["divergence_limit"] * t.max() * _bound(m["x0"]) / _bound(t * m["x0"])
    cfg["noise"]["Q"] = _rows(_sym(t[:, None] * m["Q"] * t))
    cfg["controller"]["Qc"] = _rows(_sym(Ti[:, None] * m["Qc"] * Ti))
    _scale_reference(cfg.get("reference", {}), t)
    scale = cfg["network"].get("state_scale")
    if isinstance(scale, (list, tuple, np.ndarray)):
        cfg["network"]["state_scale"] = _rows(t * np.asarray(scale, dtype=float))
    return Scenario(cfg, source=f"{scenario.source} (state units changed)")


def _diagonal(T, nx):
    """T as a positive finite vector of length nx."""
    t = np.asarray(T, dtype=float)
    if t.shape != (nx,):
        raise ScenarioError(f"T: expected the {nx} diagonal entries of the unit change, got shape {t.shape}")
    if not np.all(np.isfinite(t) & (t > 0)):
        raise ScenarioError("T: every entry must be positive and finite (a change of units)")
    return t


def _dense(scenario):
    """A, B, C and the state-sized vectors and matrices, dense, from the core's text form (exact)."""
    out = {"A": scenario.A, "B": scenario.B, "C": scenario.C}
    wanted = {"x0", "xhat0", "P0", "Q", "Qc"}
    for line in scenario.to_text().splitlines():
        parts = line.split()
        if parts and parts[0] in wanted:
            rows, cols = int(parts[1]), int(parts[2])
            value = np.array([float(v) for v in parts[3:]]).reshape(rows, cols)
            out[parts[0]] = value.ravel() if parts[0] in ("x0", "xhat0") else value
    return out


def _scale_reference(ref, t):
    """The desired state's entries in the new units (constant x, or the rows of values)."""
    if ref.get("x") is not None:
        ref["x"] = _rows(t * np.asarray(ref["x"], dtype=float))
    if ref.get("values") is not None:
        ref["values"] = _rows(np.asarray(ref["values"], dtype=float).reshape(-1, t.size) * t)


def _sym(M):
    """The symmetric part (t_i m_ij t_j and t_j m_ji t_i may round apart)."""
    return 0.5 * (M + M.T)


def _bound(x0):
    return max(1.0, float(np.max(np.abs(x0))))


def _rows(a):
    return np.asarray(a, dtype=float).tolist()

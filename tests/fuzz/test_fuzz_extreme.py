"""Fuzz: extreme but valid numbers (issue 30, items 8 and 9).

P0 from 1e-12 to 1e50 of any shape (diagonal or correlated) on every preset, and stiff
stable custom plants (a mode up to -1e7 /s) at steps up to 1 s. Each scenario is either
refused naming simulation.P0 (the published code's RK4 Riccati step cannot take it), or
runs briefly to finite records with a covariance diagonal >= 0 everywhere, or stops with
a SimulationDiverged of the method (never of the truth).
"""

import copy
import random

import numpy as np

import snnctrl
from conftest import SEED
from snnctrl import ScenarioError
from test_fuzz_scenarios import drawn_scenarios, run_briefly


def extreme_config(rng, base):
    """A valid scenario with an extreme P0 (1e-12 to 1e50, any correlation) and maybe a stiff plant."""
    cfg = copy.deepcopy(base)
    n = len(cfg["simulation"]["x0"])
    scale = 10 ** rng.uniform(-12, 50)
    L = np.tril(np.array([[rng.gauss(0, 1) for _ in range(n)] for _ in range(n)]))
    P0 = scale * (L @ L.T / max(np.abs(L @ L.T).max(), 1e-300)) if rng.random() < 0.5 else np.diag(
        [10 ** rng.uniform(-12, 50) for _ in range(n)])
    cfg["simulation"]["P0"] = (0.5 * (P0 + P0.T)).tolist()
    if rng.random() < 0.4:  # a stiff stable custom plant (two states) at a coarse step
        fast, slow = 10 ** rng.uniform(2, 7), 10 ** rng.uniform(-2, 0.5)
        cfg["model"] = {"kind": "custom", "A": [[-fast, 0.0], [0.0, -slow]], "B": [[1.0], [1.0]], "C": [[1.0, 1.0]]}
        dt = 10 ** rng.uniform(-3, 0)
        cfg["simulation"].update(dt=dt, t_final=200 * dt, t_avg=100 * dt, x0=[1.0, -1.0], xhat0=[0.0, 0.0],
                                 P0=cfg["simulation"]["P0"] if n == 2 else [[scale, 0.0], [0.0, scale]])
        cfg["noise"].update(Q=[[rng.choice([0.0, 1e-2]), 0.0], [0.0, rng.choice([0.0, 1e-4])]], R=[[0.01]])
        cfg["controller"].update(Qc=[[1.0, 0.0], [0.0, 1.0]], Rc=[[1.0]], u_max=None)
        cfg["reference"] = {}
        cfg["network"] = {k: v for k, v in cfg["network"].items() if k not in ("D", "Dbar", "state_scale")}
        cfg["faults"] = {"model_scale": 1.0, "outliers": [], "silencing": []}
        cfg["model"]["truth"] = "linear"
    return cfg


def test_fuzz_extreme_p0_and_stiff_plants(budget):
    rng = random.Random(f"{SEED}-extreme")
    for preset, cfg, sc in drawn_scenarios(budget, rng, extreme_config):
        if isinstance(sc, ScenarioError):
            assert str(sc).startswith("<dict>: simulation.P0: too large for estimator.integrator"), sc
            budget.count("refused: P0 beyond the paper-code RK4 step")
            continue
        method = rng.choice(snnctrl.methods())
        r = run_briefly(budget, sc, method)
        if r is None:
            continue
        assert np.all(r.P_diag >= 0), f"{preset} {method}: P_diag negative on {(r.P_diag < 0).any(axis=1).sum()} steps"
        budget.count("ran: finite, P_diag >= 0" + (" (stiff)" if cfg["model"]["kind"] == "custom" else ""))

"""The plant-zoo table: methods against lqg on every plant of examples/zoo/, paired by seed.

    python examples/zoo_table.py --seeds 10                       # Markdown table on stdout
    python examples/zoo_table.py --subset fast --seeds 2          # the fast subset (< 60 s)
    python examples/zoo_table.py --methods snn-lqg,snn-kf+lqr --rescaled --json zoo.json
    python examples/zoo_table.py --plants examples/plants         # another folder (or files)

Per plant and method, over seeds 0..S-1 (each seed: the same plant and sensor noise for
every method):

* ratio per state: the mean over the seeds both runs finished of the paired ratio
  (averaged |x_i| of the method) / (that of lqg with the same seed); worst: the largest;
* spike share: spikes / (N x steps); spikes per step: spikes / steps; worst step: the
  largest number of neurons that spiked in one step (all means over the finished seeds);
* failures: seeds that did not finish, with the reason (``refused``: the scenario was
  rejected when read, or its design when run, e.g. a Riccati equation the core does
  not solve; ``divergence``: the state left the divergence bound; ``spike cap``: the
  network ran away; ``error``: any other exception): reported as rows, never raised;
* ms/step: the core's wall time of the run / steps (mean over seeds).

``--rescaled`` re-runs each plant in rescaled units x' = T x (T diagonal, entries
spanning 1e-3 .. 1e3, :func:`rescale_scenario`) and reports whether lqg's behaviour is
unchanged (its averaged |x'| equal to T times the original's) and every method's ratio
in the new units. A last table says which of the two Riccati equations (the filter's,
behind ``state_scale = "auto"``, and the LQR's) the core refuses per plant
(:func:`riccati_checks`). ``--nonlinear`` adds the nonlinear cart-pole of
examples/zoo_nonlinear.py. ``--json FILE`` writes the raw numbers.
"""

import argparse
import copy
import importlib.util
import json
import math
import pathlib
import re
import sys
import time

import numpy as np

import snnctrl

HERE = pathlib.Path(__file__).resolve().parent
ZOO = HERE / "zoo"

#: Plant files (stems in examples/zoo/) of ``--subset fast``: cheap runs covering
#: well-behaved, MIMO non-minimum-phase, stiff and hidden-unstable plants.
FAST = ("dc_motor_load", "aircraft_pitch", "thermal_two_zone", "quadruple_tank_nmp", "stiff_valve_tank",
        "hidden_unstable")

#: Tolerance of the rescaling check: lqg's averaged |x'| / (T averaged |x|) - 1.
RESCALE_TOL = 1e-6


def plant_files(plants=None, subset="all"):
    """The scenario files of the table.

    Parameters
    ----------
    plants : list of str or pathlib.Path, optional
        Files or folders (every ``*.toml`` in it); default examples/zoo/.
    subset : {"all", "fast"}
        ``fast``: only the stems of :data:`FAST` (with the default folder).

    Returns
    -------
    list of pathlib.Path

    Raises
    ------
    ValueError
        On an unknown subset, a missing path or an empty selection.
    """
    if subset not in ("all", "fast"):
        raise ValueError(f"subset: must be 'all' or 'fast', got {subset!r}")
    files = []
    for p in (plants or [ZOO]):
        p = pathlib.Path(p)
        if p.is_dir():
            files += sorted(p.glob("*.toml"))
        elif p.is_file():
            files.append(p)
        else:
            raise ValueError(f"plants: {p} is neither a scenario file nor a folder")
    if subset == "fast":
        files = [f for f in files if f.stem in FAST]
    if not files:
        raise ValueError("plants: no scenario file selected")
    return files


def _matrix(value, n, m=None):
    """A scenario matrix as an array.

    Parameters
    ----------
    value : float, list or list of lists
        A number (times the identity), a flat list (the diagonal) or rows.
    n, m : int
        Rows and columns (``m`` defaults to ``n``) for a number.

    Returns
    -------
    numpy.ndarray
    """
    a = np.asarray(value, dtype=float)
    m = n if m is None else m
    if a.ndim == 0:
        return a * np.eye(n, m)
    if a.ndim == 1:
        return np.diag(a)
    return a


def scaling(nx):
    """The fixed diagonal of the rescaling check: nx entries from 1e3 down to 1e-3.

    Parameters
    ----------
    nx : int
        Number of states.

    Returns
    -------
    numpy.ndarray, shape (nx,)
        ``logspace(3, -3, nx)`` (``[1e3]`` for one state): large factors on the first
        states (usually positions, already small in SI units), small on the last.
    """
    return np.logspace(3, -3, nx) if nx > 1 else np.array([1e3])


def _model_matrices(model):
    """A, B, C of a custom model table, with the scenario rules for flat lists.

    Parameters
    ----------
    model : dict
        The ``[model]`` table (raw TOML or the core's normal form).

    Returns
    -------
    A, B, C : numpy.ndarray
        ``nx x nx``, ``nx x nu`` (a flat B is one column, one row when nx = 1) and
        ``nz x nx`` (a flat C is one row).
    """
    A = np.atleast_2d(np.asarray(model["A"], dtype=float))
    B = np.asarray(model["B"], dtype=float)
    if B.ndim < 2:
        B = B.reshape(1, -1) if A.shape[0] == 1 else B.reshape(-1, 1)
    C = np.asarray(model["C"], dtype=float)
    C = C.reshape(1, -1) if C.ndim < 2 else C
    return A, B, C


def rescale_config(config, T):
    """A scenario table in the state units x' = T x, T diagonal.

    A' = T A T^-1, B' = T B, C' = C T^-1, Q' = T Q T, P0' = T P0 T, x0' = T x0 (and the
    initial estimate and reference), Qc' = T^-1 Qc T^-1 (the same LQR cost); R, Rc and
    the network keys unchanged (an explicit ``network.state_scale`` is multiplied by T).
    Works on a raw TOML table too, so that a plant the core refuses can be tried in other
    units.

    Parameters
    ----------
    config : dict
        A ``model.kind = "custom"`` scenario table (``Scenario.config`` or raw TOML).
    T : array_like, shape (nx,)
        Positive diagonal of T.

    Returns
    -------
    dict
        A new table (the input is not modified), named ``"<name> (rescaled)"``.

    Raises
    ------
    ValueError
        For a missing key, a model that is not custom, explicit decoders (no rule for
        them here), or a T of the wrong shape or sign.
    """
    for section, key in (("model", "A"), ("model", "B"), ("model", "C"), ("simulation", "x0"), ("simulation", "P0"),
                         ("noise", "Q"), ("controller", "Qc")):
        if not isinstance(config.get(section), dict) or key not in config[section]:
            raise ValueError(f"rescale: {section}.{key} is missing")
    model = config["model"]
    if model.get("kind") != "custom":
        raise ValueError(f"rescale: model.kind must be 'custom', got {model.get('kind')!r}")
    net = config.get("network", {})
    if net.get("D") is not None or net.get("Dbar") is not None:
        raise ValueError("rescale: explicit network.D / network.Dbar are not transformed; remove them")
    A, B, C = _model_matrices(model)
    nx = A.shape[0]
    t = np.asarray(T, dtype=float).reshape(-1)
    if t.shape != (nx,) or not np.all(np.isfinite(t)) or not np.all(t > 0):
        raise ValueError(f"rescale: T must be {nx} positive finite numbers, got {T!r}")
    Tm, Ti = np.diag(t), np.diag(1.0 / t)
    cfg = copy.deepcopy(config)
    sim, noise, ctrl = cfg["simulation"], cfg["noise"], cfg["controller"]
    cfg["model"].update(A=(Tm @ A @ Ti).tolist(), B=(Tm @ B).tolist(), C=(C @ Ti).tolist())
    sim["x0"] = (t * np.asarray(sim["x0"], dtype=float)).tolist()
    sim["P0"] = (Tm @ _matrix(sim["P0"], nx) @ Tm).tolist()
    if sim.get("xhat0") is not None:
        sim["xhat0"] = (t * np.asarray(sim["xhat0"], dtype=float)).tolist()
    noise["Q"] = (Tm @ _matrix(noise["Q"], nx) @ Tm).tolist()
    ctrl["Qc"] = (Ti @ _matrix(ctrl["Qc"], nx) @ Ti).tolist()
    ref = cfg.get("reference", {})
    if ref.get("x") is not None:
        ref["x"] = (t * np.asarray(ref["x"], dtype=float)).tolist()
    if ref.get("values") is not None:
        ref["values"] = (np.asarray(ref["values"], dtype=float) * t).tolist()
    scale = net.get("state_scale")
    if scale is not None and not isinstance(scale, str):
        cfg["network"]["state_scale"] = (t * np.asarray(scale, dtype=float)).tolist()
    cfg["name"] = f"{config.get('name', 'custom')} (rescaled)"
    return cfg


def rescale_scenario(scenario, T):
    """The same scenario in the state units x' = T x, T diagonal (:func:`rescale_config`).

    A stand-in for ``snnctrl.change_state_units(scenario, T)`` (being added to the package).

    Parameters
    ----------
    scenario : snnctrl.Scenario
        A ``model.kind = "custom"`` scenario.
    T : array_like, shape (nx,)
        Positive diagonal of T.

    Returns
    -------
    snnctrl.Scenario
        Named ``"<name> (rescaled)"``.

    Raises
    ------
    ValueError
        As :func:`rescale_config`; ``ScenarioError`` if the core refuses the result.
    """
    return snnctrl.Scenario(rescale_config(scenario.config, T), source=f"{scenario.source} (rescaled)")


def _file_name(path):
    """The ``name`` of a scenario file that does not validate.

    Parameters
    ----------
    path : str or pathlib.Path

    Returns
    -------
    str
        Its top-level ``name``, or the file's stem if it has none or is not TOML.
    """
    name = (_read_toml(path) or {}).get("name")
    return name if isinstance(name, str) and name else pathlib.Path(path).stem


def _failure(seed, exc=None, diverged=None):
    """One failure record from an exception or a kept divergence.

    Parameters
    ----------
    seed : int or None
        The run's seed (None: the scenario as a whole).
    exc : Exception, optional
        The exception raised: a ValueError (a ``ScenarioError`` when read, or the core
        refusing the design when run) is ``refused``, anything else ``error``.
    diverged : dict, optional
        ``SimulationResult.diverged``: state -1 is the ``spike cap``, others ``divergence``.

    Returns
    -------
    dict
        ``seed``, ``kind``, ``step`` (or None), ``message``.
    """
    if diverged is not None:
        kind = "spike cap" if diverged["state"] == -1 else "divergence"
        return {"seed": seed, "kind": kind, "step": diverged["step"], "message": diverged["message"]}
    # A ValueError from a run of a valid method and seed is the core refusing the
    # scenario's design (a Riccati equation it cannot solve, ...): a refused scenario.
    kind = "refused" if isinstance(exc, ValueError) else "error"
    return {"seed": seed, "kind": kind, "step": None, "message": f"{type(exc).__name__}: {exc}"}


def run_seed(scenario, method, seed, keep_x=False):
    """One run, its failure caught.

    Parameters
    ----------
    scenario : snnctrl.Scenario
    method : str
    seed : int
    keep_x : bool, optional
        Also return the true-state trajectory as ``x``.

    Returns
    -------
    dict
        ``avg`` (averaged |x| per state, or None), ``spikes``, ``steps``, ``N``,
        ``worst_step`` (most neurons in one step), ``ms_per_step``, ``failure`` (None or
        a dict ``seed, kind, step, message``).
    """
    out = {"avg": None, "spikes": 0, "steps": scenario.steps, "N": 0, "worst_step": 0, "ms_per_step": None,
           "failure": None}
    try:
        t0 = time.perf_counter()
        r = snnctrl.simulate(scenario, method, seed=seed, keep_diverged=True)
        wall = r.wall_seconds if r.wall_seconds > 0 else time.perf_counter() - t0
    except Exception as exc:  # noqa: BLE001 - every failure becomes a row, never a crash
        out["failure"] = _failure(seed, exc)
        return out
    out["ms_per_step"] = 1e3 * wall / max(1, r.steps if r.diverged is None else max(1, r.t.size - 1))
    if r.diverged is not None:
        out["failure"] = _failure(seed, diverged=r.diverged)
        return out
    avg = np.asarray(r.avg_abs_state, dtype=float)
    if not np.all(np.isfinite(avg)):
        out["failure"] = {"seed": seed, "kind": "divergence", "step": None, "message": "non-finite averaged |x|"}
        return out
    out["avg"] = avg
    if keep_x:
        out["x"] = np.array(r.x)
    if r.is_spiking:
        out.update(spikes=r.spike_count, N=r.N, worst_step=int(np.max(r.active_count)) if r.active_count.size else 0)
    return out


def _dims(scenario):
    """States, inputs and measurements of a scenario.

    Parameters
    ----------
    scenario : snnctrl.Scenario

    Returns
    -------
    tuple of int
        ``(n, m, p)``.
    """
    return scenario.nx, scenario.B.shape[1], scenario.C.shape[0]


def _summarise(name, path, dims, method, runs, base):
    """One table row from the per-seed runs of a method and those of lqg.

    Parameters
    ----------
    name : str
        Plant label.
    path : str or pathlib.Path
        Its file.
    dims : tuple of int
        ``(n, m, p)``.
    method : str
    runs : dict
        Seed -> :func:`run_seed` result of the method.
    base : dict
        Seed -> :func:`run_seed` result of lqg (the pairing).

    Returns
    -------
    dict
        ``plant, file, n, m, p, method, seeds, seeds_ok`` (both finished), ``ratio`` (mean
        paired ratio per state), ``ratio_seeds``, ``worst``, ``worst_state`` (0-based),
        ``avg_abs_state`` (per seed), ``spike_share``, ``spikes_per_step``,
        ``worst_step_spikes``, ``failures``, ``ms_per_step``.
    """
    ok = [s for s, r in runs.items() if r["avg"] is not None and base.get(s, {}).get("avg") is not None]
    ratios = [runs[s]["avg"] / base[s]["avg"] for s in ok]
    ratio = np.mean(ratios, axis=0) if ratios else None
    spiking = [s for s in ok if runs[s]["N"]]
    per_step = [runs[s]["spikes"] / runs[s]["steps"] for s in spiking]
    times = [r["ms_per_step"] for r in runs.values() if r["ms_per_step"] is not None]
    failures = [r["failure"] for r in runs.values() if r["failure"] is not None]
    failures += [{"seed": s, "kind": "lqg failed", "step": None, "message": "no paired lqg run"}
                 for s, r in runs.items() if r["avg"] is not None and base.get(s, {}).get("avg") is None]
    finite = ratio is not None and bool(np.all(np.isfinite(ratio)))
    return {"plant": name, "file": str(path), "n": dims[0], "m": dims[1], "p": dims[2], "method": method,
            "seeds": sorted(runs), "seeds_ok": ok,
            "ratio": None if ratio is None else ratio.tolist(),
            "ratio_seeds": [r.tolist() for r in ratios],
            "worst": None if not finite else float(np.max(ratio)),
            "worst_state": None if not finite else int(np.argmax(ratio)),
            "avg_abs_state": {s: runs[s]["avg"].tolist() for s in ok},
            "spike_share": (float(np.mean([runs[s]["spikes"] / (runs[s]["N"] * runs[s]["steps"]) for s in spiking]))
                            if spiking else None),
            "spikes_per_step": float(np.mean(per_step)) if spiking else None,
            "worst_step_spikes": int(max(runs[s]["worst_step"] for s in spiking)) if spiking else None,
            "failures": failures,
            "ms_per_step": float(np.mean(times)) if times else None}


def _refused_row(name, path, method, seeds, exc, dims=(None, None, None)):
    """The row of a scenario that could not be read or built (every seed ``refused``).

    Parameters
    ----------
    name : str
        Plant label.
    path : str or pathlib.Path
    method : str
    seeds : list of int
    exc : Exception
        Why it was refused.
    dims : tuple, optional
        ``(n, m, p)`` if known.

    Returns
    -------
    dict
        A row as :func:`_summarise` makes, with no finished seed.
    """
    fails = [_failure(s, exc) for s in seeds]
    return {"plant": name, "file": str(path), "n": dims[0], "m": dims[1], "p": dims[2], "method": method,
            "seeds": list(seeds), "seeds_ok": [], "ratio": None, "ratio_seeds": [], "worst": None,
            "worst_state": None, "avg_abs_state": {}, "spike_share": None, "spikes_per_step": None,
            "worst_step_spikes": None, "failures": fails, "ms_per_step": None}


def scenario_rows(scenario, methods, seeds, path="", label=None):
    """The rows (lqg first, then each method) of one scenario.

    Parameters
    ----------
    scenario : snnctrl.Scenario
    methods : list of str
        Methods compared with lqg (``lqg`` itself is always run first).
    seeds : list of int
    path : str or pathlib.Path, optional
        Its file, for the JSON.
    label : str, optional
        Plant name in the table (default the scenario's name).

    Returns
    -------
    rows : list of dict
        See :func:`_summarise`; the lqg row has ratio 1 on its finished seeds.
    base : dict
        lqg's per-seed runs (:func:`run_seed`).
    """
    name = label or scenario.name
    dims = _dims(scenario)
    base = {s: run_seed(scenario, "lqg", s, keep_x=True) for s in seeds}
    rows = [_summarise(name, path, dims, "lqg", base, base)]
    for m in methods:
        if m == "lqg":
            continue
        rows.append(_summarise(name, path, dims, m, {s: run_seed(scenario, m, s) for s in seeds}, base))
    return rows, base


def rescale_check(scenario, base, seeds, T):
    """Whether lqg behaves the same in the units x' = T x.

    Parameters
    ----------
    scenario : snnctrl.Scenario
        The rescaled scenario.
    base : dict
        The original scenario's lqg runs per seed (:func:`run_seed`).
    seeds : list of int
    T : numpy.ndarray
        The diagonal of T.

    Returns
    -------
    dict
        ``max_rel_change``: the largest |averaged |x'_i| / (T_i averaged |x_i|) - 1| over
        states and the seeds both finished (None if none); ``max_traj_change``: the
        largest max_k |x'_i[k] - T_i x_i[k]| / max_k |T_i x_i[k]| (the trajectories');
        ``unchanged``: both are below :data:`RESCALE_TOL` and the same seeds finished;
        ``failures``: the rescaled runs' failures; ``runs``: the rescaled lqg runs.
    """
    runs = {s: run_seed(scenario, "lqg", s, keep_x=True) for s in seeds}
    both = [s for s in seeds if runs[s]["avg"] is not None and base[s]["avg"] is not None]
    rel = [float(np.max(np.abs(runs[s]["avg"] / (T * base[s]["avg"]) - 1.0))) for s in both]
    traj = [float(np.max(np.max(np.abs(runs[s]["x"] - T * base[s]["x"]), axis=0)
                         / np.maximum(np.max(np.abs(T * base[s]["x"]), axis=0), np.finfo(float).tiny)))
            for s in both]
    same_ok = [s for s in seeds if runs[s]["avg"] is not None] == [s for s in seeds if base[s]["avg"] is not None]
    worst, worst_traj = (max(rel), max(traj)) if rel else (None, None)
    return {"T": T.tolist(), "max_rel_change": worst, "max_traj_change": worst_traj,
            "unchanged": bool(same_ok and worst is not None and worst < RESCALE_TOL and worst_traj < RESCALE_TOL),
            "failures": [r["failure"] for r in runs.values() if r["failure"] is not None], "runs": runs}


def _read_toml(path):
    """The raw table of a scenario file, or None if it is not readable TOML.

    Parameters
    ----------
    path : str or pathlib.Path

    Returns
    -------
    dict or None
    """
    try:
        import tomllib
    except ModuleNotFoundError:  # pragma: no cover - Python < 3.11
        import tomli as tomllib
    try:
        return tomllib.loads(pathlib.Path(path).read_text(encoding="utf-8"))
    except Exception:  # noqa: BLE001 - unreadable: the caller reports the core's message
        return None


def plant_rows(path, methods, seeds, rescaled=False):
    """Every row of one plant file (and of its rescaled form).

    Parameters
    ----------
    path : pathlib.Path
        Scenario file.
    methods : list of str
        Methods compared with lqg.
    seeds : list of int
    rescaled : bool, optional
        Also run it in the units x' = T x (:func:`scaling`, :func:`rescale_config`); a
        plant refused in its own units is still tried in the rescaled ones.

    Returns
    -------
    rows : list of dict
        Table rows (:func:`scenario_rows`); a refused scenario gives one row per method
        with every seed failed.
    check : dict or None
        :func:`rescale_check`'s result with ``plant``, ``original_refused`` and
        ``rescaled_refused`` added (None without ``rescaled``).
    """
    all_methods = ["lqg"] + [m for m in methods if m != "lqg"]
    sc, refusal = None, None
    try:
        sc = snnctrl.load_scenario(str(path))
        name = sc.name
    except Exception as exc:  # noqa: BLE001 - a refused plant is a row
        name, refusal = _file_name(path), exc
    if sc is not None:
        rows, base = scenario_rows(sc, methods, seeds, path)
    else:
        rows, base = [_refused_row(name, path, m, seeds, refusal) for m in all_methods], None
    if not rescaled:
        return rows, None
    label = f"{name} (rescaled)"
    raw = sc.config if sc is not None else _read_toml(path)
    T = None
    try:
        if raw is None:
            raise refusal
        T = scaling(_model_matrices(raw["model"])[0].shape[0])
        sc2 = snnctrl.Scenario(rescale_config(raw, T), source=f"{path} (rescaled)")
    except Exception as exc:  # noqa: BLE001 - the rescaled plant refused: rows too
        rows += [_refused_row(label, path, m, seeds, exc, _dims(sc) if sc is not None else (None,) * 3)
                 for m in all_methods]
        return rows, {"plant": name, "T": None if T is None else T.tolist(), "max_rel_change": None,
                      "max_traj_change": None, "unchanged": False, "failures": [_failure(None, exc)],
                      "original_refused": sc is None, "rescaled_refused": True}
    if base is not None:
        check = rescale_check(sc2, base, seeds, T)
        lqg2 = check["runs"]
    else:
        lqg2 = {s: run_seed(sc2, "lqg", s) for s in seeds}
        check = {"T": T.tolist(), "max_rel_change": None, "max_traj_change": None, "unchanged": False,
                 "failures": [r["failure"] for r in lqg2.values() if r["failure"] is not None]}
    check.update(plant=name, original_refused=sc is None, rescaled_refused=False)
    dims = _dims(sc2)
    rows.append(_summarise(label, path, dims, "lqg", lqg2, lqg2))
    for m in all_methods[1:]:
        rows.append(_summarise(label, path, dims, m, {s: run_seed(sc2, m, s) for s in seeds}, lqg2))
    return rows, check


def _seed_ranges(seeds):
    """Seeds as ranges for a table cell.

    Parameters
    ----------
    seeds : list of int

    Returns
    -------
    str
        e.g. ``"0-3, 7"`` for ``[0, 1, 2, 3, 7]``.
    """
    parts, run = [], []
    for s in sorted(set(seeds)):
        if run and s != run[-1] + 1:
            parts.append(run)
            run = []
        run.append(s)
    if run:
        parts.append(run)
    return ", ".join(f"{r[0]}-{r[-1]}" if len(r) > 2 else ", ".join(map(str, r)) for r in parts)


def riccati_checks(scenario):
    """Whether the core solves the two algebraic Riccati equations of a scenario.

    The filter's steady state (the Kalman-Bucy CARE of (A^T, C^T) with the sampled noise's
    density R dt) is what ``network.state_scale = "auto"`` starts from; when the core
    refuses it, the automatic coordinates fall back to sqrt(P0) without a message. The
    LQR CARE refused stops every method.

    Parameters
    ----------
    scenario : snnctrl.Scenario

    Returns
    -------
    dict
        ``filter`` and ``lqr``: None when solved, else the core's one-line message.
    """
    cfg, n = scenario.config, scenario.nx
    A = cfg["faults"]["model_scale"] * scenario.A
    R = _matrix(cfg["noise"]["R"], scenario.C.shape[0])
    if cfg["estimator"]["measurement_density"] == "R*dt":
        R = R * scenario.dt
    out = {}
    for key, args in (("filter", (A.T, scenario.C.T, _matrix(cfg["noise"]["Q"], n), R)),
                      ("lqr", (A, scenario.B, _matrix(cfg["controller"]["Qc"], n),
                               _matrix(cfg["controller"]["Rc"], scenario.B.shape[1])))):
        try:
            snnctrl.lqr(*args)
            out[key] = None
        except ValueError as exc:
            out[key] = str(exc).splitlines()[0]
    return out


def design_row(path, rescaled=False):
    """:func:`riccati_checks` of a plant file in its own units (and rescaled).

    Parameters
    ----------
    path : str or pathlib.Path
    rescaled : bool, optional
        Also in the units x' = T x of :func:`scaling`.

    Returns
    -------
    dict
        ``plant``, ``own`` and ``rescaled`` (each :func:`riccati_checks`' dict, or
        ``{"refused": message}`` when the scenario itself is refused; ``rescaled`` None
        without ``rescaled``).
    """
    raw = _read_toml(path)
    name = _file_name(path)
    row = {"plant": name, "own": None, "rescaled": None}
    for key, make in (("own", lambda: snnctrl.load_scenario(str(path))),
                      ("rescaled", lambda: snnctrl.Scenario(rescale_config(
                          raw, scaling(_model_matrices(raw["model"])[0].shape[0]))))):
        if key == "rescaled" and not rescaled:
            continue
        try:
            row[key] = riccati_checks(make())
        except Exception as exc:  # noqa: BLE001 - refused: say so
            row[key] = {"refused": re.sub(r"\S+\.toml(?: \(\w+\))*: ", "", str(exc).splitlines()[0])}
    return row


def _failure_text(failures):
    """Failures grouped by kind, for a table cell.

    Parameters
    ----------
    failures : list of dict
        :func:`_failure` records.

    Returns
    -------
    str
        ``"divergence: seeds 1, 3 (first at step 120): message; ..."`` (``-`` for none),
        without ``|``.
    """
    if not failures:
        return "-"
    parts = []
    for kind in dict.fromkeys(f["kind"] for f in failures):
        fs = [f for f in failures if f["kind"] == kind]
        seeds = _seed_ranges([f["seed"] for f in fs if f["seed"] is not None])
        msg = fs[0]["message"].splitlines()[0] if fs[0]["message"] else ""
        msg = re.sub(r"\S+\.toml(?: \((?:rescaled|overridden)\))*: ", "", msg)  # the file is in the row
        if len(msg) > 130:
            msg = msg[:127] + "..."
        where = f" (first at step {fs[0]['step']})" if fs[0]["step"] is not None else ""
        parts.append(f"{kind}: seeds {seeds}{where}: {msg}" if seeds else f"{kind}: {msg}")
    return "; ".join(parts).replace("|", "/")


def _num(v, fmt):
    """A number for the table.

    Parameters
    ----------
    v : float, int or None
    fmt : str
        Format specification.

    Returns
    -------
    str
        ``-`` for None or NaN.
    """
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, fmt)


def _short(message):
    """A refusal message cut for a table cell.

    Parameters
    ----------
    message : str

    Returns
    -------
    str
        ``"Hamiltonian on the imaginary axis"`` for that refusal, else the message cut to
        90 characters, without ``|``.
    """
    if "Hamiltonian has eigenvalues on the imaginary axis" in message:
        return "Hamiltonian on the imaginary axis"
    return (message if len(message) <= 90 else message[:87] + "...").replace("|", "/")


def _design_cell(d):
    """A :func:`riccati_checks` result as two table cells (filter, LQR).

    Parameters
    ----------
    d : dict or None

    Returns
    -------
    str
        ``"ok | REFUSED: ..."``-style cells (``- | -`` for None).
    """
    if d is None:
        return "- | -"
    if "refused" in d:
        return f"scenario refused: {_short(d['refused'])} | -"
    return " | ".join("ok" if d[k] is None else f"REFUSED: {_short(d[k])}" for k in ("filter", "lqr"))


def markdown(rows, checks=None, design=None):
    """The rows (and the rescaling and Riccati checks) as Markdown tables.

    Parameters
    ----------
    rows : list of dict
        From :func:`plant_rows`.
    checks : list of dict, optional
        From :func:`plant_rows` with ``rescaled``.
    design : list of dict, optional
        From :func:`design_row`.

    Returns
    -------
    str
    """
    out = ["| plant | n/m/p | method | ratio per state vs lqg | worst (state) | spike share | spikes/step "
           "| worst step | ok seeds | failures | ms/step |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        dims = "-" if r["n"] is None else f"{r['n']}/{r['m']}/{r['p']}"
        if r["method"] == "lqg":
            ratio, worst = ("reference" if r["seeds_ok"] else "-"), "-"
        else:
            ratio = "-" if r["ratio"] is None else ", ".join(f"{v:.3g}" for v in r["ratio"])
            worst = "-" if r["worst"] is None else f"{r['worst']:.3g} (x{r['worst_state'] + 1})"
        share = "-" if r["spike_share"] is None else f"{100 * r['spike_share']:.2f} %"
        out.append(f"| {r['plant']} | {dims} | {r['method']} | {ratio} | {worst} | {share} "
                   f"| {_num(r['spikes_per_step'], '.2f')} | {_num(r['worst_step_spikes'], 'd')} "
                   f"| {len(r['seeds_ok'])}/{len(r['seeds'])} | {_failure_text(r['failures'])} "
                   f"| {_num(r['ms_per_step'], '.3f')} |")
    if checks:
        out += ["", "Rescaled units x' = T x, T = diag(logspace(3, -3, n)): lqg's averaged |x'| against T times "
                "the original's.", "",
                "| plant | lqg unchanged | averaged abs x': max relative change | trajectory: max relative change "
                "| rescaled failures |", "|---|---|---|---|---|"]
        for c in checks:
            if c.get("original_refused"):
                after = "refused too" if c.get("rescaled_refused", True) else "loads"
                out.append(f"| {c['plant']} | - (refused in its own units; rescaled: {after}) | - | - "
                           f"| {_failure_text(c['failures'])} |")
                continue
            out.append(f"| {c['plant']} | {'yes' if c['unchanged'] else 'NO'} | {_num(c['max_rel_change'], '.2e')} "
                       f"| {_num(c.get('max_traj_change'), '.2e')} | {_failure_text(c['failures'])} |")
    if design:
        resc = any(d["rescaled"] is not None for d in design)
        out += ["", "Riccati equations the core solves today (snnctrl.lqr; filter: the steady-state Kalman-Bucy CARE "
                "behind state_scale = \"auto\", which falls back to sqrt(P0) when it is refused).", "",
                "| plant | filter CARE | LQR CARE |"
                + (" filter CARE, rescaled | LQR CARE, rescaled |" if resc else ""),
                "|---|---|---|" + ("---|---|" if resc else "")]
        for d in design:
            extra = f" {_design_cell(d['rescaled'])} |" if resc else ""
            out.append(f"| {d['plant']} | {_design_cell(d['own'])} |{extra}")
    return "\n".join(out)


def _jsonable(obj):
    """Rows and checks made JSON-friendly.

    Parameters
    ----------
    obj : object
        Nested dicts, lists, numpy arrays and scalars.

    Returns
    -------
    object
        The same with lists and plain numbers, string keys, and the ``runs`` entries
        (per-seed trajectories) dropped.
    """
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items() if k != "runs"}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def table(plants=None, methods=("snn-lqg",), seeds=5, subset="all", rescaled=False, progress=None):
    """Run the whole table.

    Parameters
    ----------
    plants : list of str or pathlib.Path, optional
        Files or folders (default examples/zoo/).
    methods : sequence of str
        Methods compared with lqg.
    seeds : int
        Seeds 0..seeds-1.
    subset : {"all", "fast"}
    rescaled : bool
        Also the rescaled-units check.
    progress : callable, optional
        Called with each file's path before it runs.

    Returns
    -------
    dict
        ``rows``, ``checks`` (empty without ``rescaled``), ``design`` (one
        :func:`design_row` per plant), ``methods``, ``seeds``, ``seconds`` (wall time).

    Raises
    ------
    ValueError
        On an unknown method, a bad seed count or an empty plant selection.
    """
    methods = list(methods)
    for m in methods:
        snnctrl.method_info(m)  # ValueError naming the known methods
    if not isinstance(seeds, int) or seeds < 1:
        raise ValueError(f"seeds: must be a positive integer, got {seeds!r}")
    t0 = time.perf_counter()
    rows, checks, design = [], [], []
    for path in plant_files(plants, subset):
        if progress:
            progress(path)
        r, c = plant_rows(path, methods, list(range(seeds)), rescaled)
        rows += r
        if c is not None:
            checks.append(c)
        design.append(design_row(path, rescaled))
    return {"rows": rows, "checks": checks, "design": design, "methods": methods, "seeds": seeds,
            "seconds": time.perf_counter() - t0}


def nonlinear(methods, seeds):
    """The nonlinear cart-pole of examples/zoo_nonlinear.py on the same methods and seeds.

    Parameters
    ----------
    methods : list of str
    seeds : int

    Returns
    -------
    dict
        :func:`zoo_nonlinear.compare`'s result with ``markdown`` added; the FMU path
        only when fmpy is importable (``fmu`` says whether it ran).
    """
    sys.path.insert(0, str(HERE))
    try:
        import zoo_nonlinear
    finally:
        sys.path.pop(0)
    fmu = importlib.util.find_spec("fmpy") is not None
    res = zoo_nonlinear.compare(methods, seeds, fmu=fmu)
    res["fmu"] = fmu
    res["markdown"] = zoo_nonlinear.markdown(res) + ("" if fmu else "\n\n(FMU path skipped: fmpy not installed)")
    return res


def main(argv=None):
    """Print the zoo table (and write the JSON).

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).
    """
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=5, help="seeds 0..S-1 (default 5)")
    p.add_argument("--methods", default="snn-lqg", help="comma-separated methods compared with lqg (default snn-lqg)")
    p.add_argument("--subset", choices=("all", "fast"), default="all", help="fast: a subset that runs in < 60 s")
    p.add_argument("--plants", nargs="*", help="scenario files or folders (default examples/zoo/)")
    p.add_argument("--rescaled", action="store_true", help="also run every plant in units x' = T x")
    p.add_argument("--nonlinear", action="store_true",
                   help="also the nonlinear cart-pole of zoo_nonlinear.py (step-wise API; the FMU too with fmpy)")
    p.add_argument("--json", metavar="FILE", help="write the raw numbers")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    args = p.parse_args(argv)
    if args.seeds < 1:
        p.error(f"--seeds: must be >= 1, got {args.seeds}")
    try:
        res = table(args.plants, [m for m in args.methods.split(",") if m], args.seeds, args.subset, args.rescaled,
                    None if args.quiet else lambda f: print(f"running {f.name}", file=sys.stderr, flush=True))
    except ValueError as exc:
        p.error(str(exc).splitlines()[0])
    print(markdown(res["rows"], res["checks"], res["design"]))
    if args.nonlinear:
        t0 = time.perf_counter()
        res["nonlinear"] = nonlinear(res["methods"], args.seeds)
        res["seconds"] += time.perf_counter() - t0
        print("\n" + res["nonlinear"]["markdown"])
    print(f"\n{len(res['rows'])} rows, seeds 0-{args.seeds - 1}, {res['seconds']:.1f} s")
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(_jsonable(res), indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()

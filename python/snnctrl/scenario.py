"""Scenarios: TOML files (the presets are embedded ones) validated into the core's form.

A scenario is a nested dictionary with the sections of :data:`SCHEMA`; unknown
sections or keys are errors that name them. :class:`Scenario` keeps the dictionary
(so that sweeps can override single keys) and converts it into the C++ core's
scenario, whose plain-text form is also what an FMU carries in its resources.
"""

import copy
import math
import pathlib

import numpy as np

from . import _core
from ._matrices import as_matrix, as_vector
from .errors import ScenarioError

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - exercised only on 3.9/3.10
    import tomli as tomllib

_REQUIRED = object()

#: Every accepted key with its default (``_REQUIRED`` where there is none).
SCHEMA = {
    "": {"name": "custom", "description": ""},
    "model": {"kind": _REQUIRED, "variant": "corrected", "mu": 398600.0, "orbit_radius": 6771.0,
              "A": None, "B": None, "C": None},
    "simulation": {"dt": _REQUIRED, "t_final": _REQUIRED, "t_avg": 0.0, "x0": _REQUIRED, "xhat0": None,
                   "P0": _REQUIRED, "divergence_limit": 1e8},
    "noise": {"Q": _REQUIRED, "R": _REQUIRED, "process": "zoh"},
    "controller": {"Qc": _REQUIRED, "Rc": _REQUIRED, "feedback": "estimate"},
    "estimator": {"time": "continuous", "integrator": "exact", "measurement_density": "R*dt",
                  "covariance": "own", "delta": 0.005, "sat_first_channel_only": False,
                  "noisy_prediction": False},
    "network": {"N": 250, "lambda": 0.01, "mu": 0.005, "nu": 0.005, "D_scale": 0.25,
                "Dbar_scale": 1.0 / 300.0, "voltage_noise": 0.0, "spike_mode": "impulse",
                "fast_weights": "boerlin", "threshold_divisor": 2.0, "initial_rates": "pinv-stacked",
                "leak": "leaky", "max_spikes_per_step": 0, "state_scale": None,
                "normalize_columns": False, "D": None, "Dbar": None},
    "faults": {"model_scale": 1.0, "outliers": [], "silencing": []},
    "reference": {"x": None, "times": None, "values": None},
}

_CHOICES = {
    ("model", "kind"): ("double-integrator", "clohessy-wiltshire", "custom"),
    ("model", "variant"): ("corrected", "paper-code"),
    ("noise", "process"): ("zoh", "paper-code-rk4"),
    ("controller", "feedback"): ("estimate", "true-state"),
    ("estimator", "time"): ("continuous", "discrete"),
    ("estimator", "integrator"): ("exact", "paper-code-rk4"),
    ("estimator", "measurement_density"): ("R*dt", "R"),
    ("estimator", "covariance"): ("own", "kalman"),
    ("network", "spike_mode"): ("impulse", "paper-code"),
    ("network", "fast_weights"): ("boerlin", "paper-code"),
    ("network", "initial_rates"): ("pinv-stacked", "pinv-D"),
    ("network", "leak"): ("leaky", "compensated"),
}


def _merge_defaults(raw):
    if not isinstance(raw, dict):
        raise ScenarioError("scenario: expected a table of sections")
    out = {}
    for section, keys in SCHEMA.items():
        if section == "":
            continue
        given = raw.get(section, {})
        if not isinstance(given, dict):
            raise ScenarioError(f"[{section}]: expected a table")
        unknown = sorted(set(given) - set(keys))
        if unknown:
            raise ScenarioError(f"[{section}]: unknown key(s) {', '.join(unknown)} "
                                f"(known: {', '.join(keys)})")
        merged = {}
        for key, default in keys.items():
            if key in given:
                merged[key] = given[key]
            elif default is _REQUIRED:
                raise ScenarioError(f"{section}.{key}: required but missing")
            else:
                merged[key] = copy.deepcopy(default)
            choices = _CHOICES.get((section, key))
            if choices and merged[key] not in choices:
                raise ScenarioError(f"{section}.{key}: {merged[key]!r} is not one of {', '.join(choices)}")
        out[section] = merged
    top_unknown = sorted(k for k in raw if k not in SCHEMA and k not in SCHEMA[""])
    if top_unknown:
        raise ScenarioError(f"unknown top-level key(s) or section(s): {', '.join(top_unknown)}")
    out["name"] = str(raw.get("name", "custom"))
    out["description"] = str(raw.get("description", ""))
    return out


def _num(v):
    return repr(float(v))


def _mat_line(key, m):
    m = np.asarray(m, dtype=float)
    if m.ndim == 1:
        m = m.reshape(-1, 1)
    flat = " ".join(_num(v) for v in m.flatten(order="F"))
    return f"{key} {m.shape[0]} {m.shape[1]} {flat}".rstrip()


class Scenario:
    """A validated closed-loop scenario.

    Parameters
    ----------
    config : dict
        Nested dictionary with the sections of :data:`SCHEMA` (as read from TOML).
    source : str, optional
        Where it came from, for messages.

    Raises
    ------
    ScenarioError
        On an unknown or missing key, a value of the wrong type or shape, or any
        check of the C++ core (the message names the parameter).
    """

    def __init__(self, config, source="<dict>"):
        self.source = source
        self.config = _merge_defaults(config)
        self._core = self._build_core()

    # ------------------------------------------------------------------ loading
    @classmethod
    def from_toml(cls, path_or_text):
        """Read a scenario from a TOML file path or a TOML string.

        Parameters
        ----------
        path_or_text : str or pathlib.Path
            A path to an existing ``.toml`` file, or TOML text.

        Returns
        -------
        Scenario
        """
        p = pathlib.Path(str(path_or_text))
        try:
            is_file = p.suffix == ".toml" and p.exists()
        except OSError:
            is_file = False
        if is_file:
            try:
                text, source = p.read_text(encoding="utf-8"), str(p)
            except (OSError, UnicodeDecodeError) as exc:
                raise ScenarioError(f"{p}: cannot read the scenario file ({exc})") from None
        elif str(path_or_text).rstrip().endswith(".toml") and "\n" not in str(path_or_text):
            raise ScenarioError(f"scenario file not found: {path_or_text}")
        else:
            text, source = str(path_or_text), "<text>"
        try:
            raw = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ScenarioError(f"{source}: not valid TOML: {exc}") from None
        return cls(raw, source=source)

    def with_overrides(self, overrides):
        """Return a copy with dotted keys replaced, e.g. ``{"network.N": 100}``.

        Parameters
        ----------
        overrides : dict
            Mapping ``"section.key"`` to the new value.

        Returns
        -------
        Scenario
        """
        cfg = copy.deepcopy(self.config)
        for dotted, value in overrides.items():
            section, _, key = dotted.partition(".")
            if section not in SCHEMA or section == "" or key not in SCHEMA[section]:
                raise ScenarioError(f"override {dotted!r}: unknown key")
            cfg[section][key] = value
        return Scenario(cfg, source=f"{self.source} (overridden)")

    # ------------------------------------------------------------- properties
    @property
    def name(self):
        """Scenario name."""
        return self.config["name"]

    @property
    def dt(self):
        """Step length in seconds."""
        return self._core.dt

    @property
    def steps(self):
        """Number of steps of a run."""
        return self._core.steps

    @property
    def t_avg(self):
        """Start of the averaging window for the averaged errors (s)."""
        return self._core.t_avg

    @property
    def A(self):
        """True system matrix."""
        return np.array(self._core.A)

    @property
    def B(self):
        """Input matrix."""
        return np.array(self._core.B)

    @property
    def C(self):
        """Measurement matrix."""
        return np.array(self._core.C)

    @property
    def nx(self):
        """Number of states."""
        return self._core.nx

    @property
    def N(self):
        """Number of neurons of the spiking methods."""
        return self._core.N

    def to_text(self):
        """The core's plain-text form (what an FMU stores in its resources).

        Returns
        -------
        str
        """
        return self._core.to_text()

    # --------------------------------------------------------------- building
    def _model_matrices(self):
        m = self.config["model"]
        if m["kind"] == "double-integrator":
            return _core.double_integrator()
        if m["kind"] == "clohessy-wiltshire":
            return _core.clohessy_wiltshire(float(m["mu"]), float(m["orbit_radius"]), m["variant"])
        if m["A"] is None or m["B"] is None or m["C"] is None:
            raise ScenarioError("model: kind 'custom' needs A, B and C")
        A = as_matrix(m["A"], "model.A")
        B = np.atleast_2d(np.asarray(m["B"], dtype=float))
        if B.shape[0] == 1 and A.shape[0] != 1:
            B = B.T
        C = np.atleast_2d(np.asarray(m["C"], dtype=float))
        return A, as_matrix(B, "model.B"), as_matrix(C, "model.C")

    def _reference_trajectory(self, nx, steps, dt):
        ref = self.config["reference"]
        if ref["x"] is not None:
            x = as_vector(ref["x"], "reference.x", nx)
            return np.repeat(x.reshape(-1, 1), steps + 1, axis=1)
        if ref["times"] is None and ref["values"] is None:
            return None
        if ref["times"] is None or ref["values"] is None:
            raise ScenarioError("reference: 'times' and 'values' go together")
        times = as_vector(ref["times"], "reference.times")
        values = np.asarray(ref["values"], dtype=float)
        if values.shape != (times.size, nx):
            raise ScenarioError(f"reference.values: expected shape ({times.size}, {nx}), got {values.shape}")
        if np.any(np.diff(times) <= 0):
            raise ScenarioError("reference.times: must be strictly increasing")
        t = np.arange(steps + 1) * dt
        return np.vstack([np.interp(t, times, values[:, i]) for i in range(nx)])

    def _lines(self):
        c = self.config
        try:
            A, B, C = self._model_matrices()
            nx, nu, nz = A.shape[0], B.shape[1], C.shape[0]
            sim = c["simulation"]
            dt = float(sim["dt"])
            if not (math.isfinite(dt) and dt > 0):
                raise ScenarioError(f"simulation.dt: must be a positive finite number, got {sim['dt']}")
            t_final = float(sim["t_final"])
            if not (math.isfinite(t_final) and t_final > 0):
                raise ScenarioError(f"simulation.t_final: must be a positive finite number, got {sim['t_final']}")
            steps = int(round(t_final / dt))
            x0 = as_vector(sim["x0"], "simulation.x0", nx)
            xhat0 = x0 if sim["xhat0"] is None else as_vector(sim["xhat0"], "simulation.xhat0", nx)
            net = c["network"]
            fl = c["faults"]
            est = c["estimator"]
            lines = [
                f"name {c['name']}",
                _mat_line("A", A), _mat_line("B", B), _mat_line("C", C),
                f"dt {_num(dt)}", f"steps {steps}", f"t_avg {_num(sim['t_avg'])}",
                _mat_line("x0", x0), _mat_line("xhat0", xhat0),
                _mat_line("P0", as_matrix(sim["P0"], "simulation.P0", (nx, nx))),
                _mat_line("Qc", as_matrix(c["controller"]["Qc"], "controller.Qc", (nx, nx))),
                _mat_line("Rc", as_matrix(c["controller"]["Rc"], "controller.Rc", (nu, nu))),
                f"feedback {c['controller']['feedback']}",
                _mat_line("Q", as_matrix(c["noise"]["Q"], "noise.Q", (nx, nx))),
                _mat_line("R", as_matrix(c["noise"]["R"], "noise.R", (nz, nz))),
                f"process_noise {c['noise']['process']}",
                f"estimator.time {est['time']}",
                f"estimator.integrator {est['integrator']}",
                f"estimator.measurement_density {est['measurement_density']}",
                f"estimator.covariance {est['covariance']}",
                f"estimator.delta {_num(est['delta'])}",
                f"estimator.sat_first_channel_only {int(bool(est['sat_first_channel_only']))}",
                f"estimator.noisy_prediction {int(bool(est['noisy_prediction']))}",
                f"estimator.model_scale {_num(fl['model_scale'])}",
            ]
            n_neurons = net["N"]
            if not isinstance(n_neurons, int) or isinstance(n_neurons, bool):
                raise ScenarioError(f"network.N: must be an integer, got {n_neurons!r}")
            lines += [
                f"network.N {n_neurons}",
                f"network.lambda {_num(net['lambda'])}",
                f"network.mu {_num(net['mu'])}",
                f"network.nu {_num(net['nu'])}",
                f"network.D_scale {_num(net['D_scale'])}",
                f"network.Dbar_scale {_num(net['Dbar_scale'])}",
                f"network.voltage_noise {_num(net['voltage_noise'])}",
                f"network.spike_mode {net['spike_mode']}",
                f"network.fast_weights {net['fast_weights']}",
                f"network.threshold_divisor {_num(net['threshold_divisor'])}",
                f"network.initial_rates {net['initial_rates']}",
                f"network.leak {net['leak']}",
                f"network.max_spikes_per_step {int(net['max_spikes_per_step'])}",
                "network.state_scale 0 0" if net["state_scale"] is None else
                _mat_line("network.state_scale", as_vector(net["state_scale"], "network.state_scale", nx)),
                f"network.normalize_columns {int(bool(net['normalize_columns']))}",
                "network.D 0 0" if net["D"] is None else
                _mat_line("network.D", as_matrix(np.atleast_2d(net["D"]), "network.D", (nx, n_neurons))),
                "network.Dbar 0 0" if net["Dbar"] is None else
                _mat_line("network.Dbar", as_matrix(np.atleast_2d(net["Dbar"]), "network.Dbar", (nx, n_neurons))),
            ]
            ref = self._reference_trajectory(nx, steps, dt)
            lines.append("x_ref 0 0" if ref is None else _mat_line("x_ref", ref))
            lines.append(f"divergence_limit {_num(sim['divergence_limit'])}")
            outliers = [(float(o["t"]), float(o["factor"])) for o in _events(fl["outliers"], "faults.outliers",
                                                                             ("t", "factor"))]
            lines.append("outliers 0 0" if not outliers else _mat_line("outliers", np.array(outliers).T))
            for ev in _events(fl["silencing"], "faults.silencing", ("t",), ("fraction", "neurons")):
                neurons = [int(i) for i in ev.get("neurons", [])]
                frac = float(ev.get("fraction", 0.0))
                lines.append(f"silencing {_num(ev['t'])} {_num(frac)} {len(neurons)} "
                             + " ".join(str(i) for i in neurons))
        except (TypeError, KeyError) as exc:
            raise ScenarioError(f"{self.source}: invalid value ({exc})") from None
        return lines

    def _build_core(self):
        try:
            lines = self._lines()
            return _core.Scenario.from_text("\n".join(lines) + "\n")
        except ScenarioError:
            raise
        except ValueError as exc:
            raise ScenarioError(f"{self.source}: {exc}") from None

    def __repr__(self):
        return f"Scenario({self.name!r}, dt={self.dt}, steps={self.steps}, nx={self.nx})"


def _events(items, name, required, optional=()):
    if not isinstance(items, list):
        raise ScenarioError(f"{name}: expected a list of tables")
    for i, ev in enumerate(items):
        if not isinstance(ev, dict):
            raise ScenarioError(f"{name}[{i}]: expected a table")
        unknown = set(ev) - set(required) - set(optional)
        if unknown:
            raise ScenarioError(f"{name}[{i}]: unknown key(s) {', '.join(sorted(unknown))}")
        for key in required:
            if key not in ev:
                raise ScenarioError(f"{name}[{i}]: missing '{key}'")
    return items

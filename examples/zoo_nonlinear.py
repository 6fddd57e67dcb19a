"""A nonlinear zoo plant: the cart-pole from a large angle, controlled through the step-wise
API and through an exported controller FMU, both designed on its linearisation.

    python examples/zoo_nonlinear.py                        # seeds 0-4, theta0 = 0.6 rad
    python examples/zoo_nonlinear.py --seeds 10 --theta0 0.6 --methods snn-lqg,snn-kf+lqr
    python examples/zoo_nonlinear.py --no-fmu               # the step-wise loop only

The true plant is the full nonlinear cart-pole (cart M = 1 kg, point-mass pole m = 0.1 kg
at l = 0.5 m, angle from upright, force on the cart; e.g. Barto, Sutton and Anderson,
IEEE SMC 13 (1983) 834, frictionless), integrated here with RK4 in numpy, with its own
process noise (the scenario's density Q) and sensor noise (the scenario's R per sample);
cart position and pole angle are measured. The controller (lqg, snn-lqg, ...) is
designed by snnctrl on the linearisation about the upright position
(:func:`linear_scenario`, derived from the same parameters). For the FMU path the
scenario is exported with ``snnctrl export-fmu``'s function
(:func:`snnctrl.fmu_export.export_fmu`) and stepped by fmpy in a master loop against the
same nonlinear plant (the approach of examples/fmu_closed_loop.py, with the plant FMU
replaced by Python). With the same seed the two paths see the same noise, so their
trajectories agree to rounding.

Cost per run: averaged |x_i| over t >= t_avg, and the quadratic cost
J = mean over the run of x^T Qc x + u^T Rc u; ratios are paired by seed against lqg.
"""

import argparse
import pathlib
import shutil
import tempfile

import numpy as np

import snnctrl

#: Cart mass (kg), pole mass (kg), pole length to its mass (m), gravity (m/s^2).
M_CART, M_POLE, LENGTH, G = 1.0, 0.1, 0.5, 9.81


def cartpole_rhs(x, u):
    """Nonlinear cart-pole dynamics.

    Parameters
    ----------
    x : numpy.ndarray, shape (4,)
        [cart position (m), cart velocity (m/s), pole angle from upright (rad), pole rate (rad/s)].
    u : float
        Force on the cart (N).

    Returns
    -------
    numpy.ndarray, shape (4,)
        The time derivative.
    """
    _, v, th, w = x
    s, c = np.sin(th), np.cos(th)
    den = M_CART + M_POLE * s * s
    acc = (u + M_POLE * LENGTH * w * w * s - M_POLE * G * s * c) / den
    alpha = ((M_CART + M_POLE) * G * s - c * (u + M_POLE * LENGTH * w * w * s)) / (LENGTH * den)
    return np.array([v, acc, w, alpha])


def rk4(x, u, dt):
    """One classical Runge-Kutta step of :func:`cartpole_rhs` with ``u`` held.

    Parameters
    ----------
    x : numpy.ndarray, shape (4,)
    u : float
    dt : float

    Returns
    -------
    numpy.ndarray, shape (4,)
    """
    k1 = cartpole_rhs(x, u)
    k2 = cartpole_rhs(x + 0.5 * dt * k1, u)
    k3 = cartpole_rhs(x + 0.5 * dt * k2, u)
    k4 = cartpole_rhs(x + dt * k3, u)
    return x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def linearisation():
    """Jacobians of :func:`cartpole_rhs` at the upright rest, in closed form.

    Returns
    -------
    A : numpy.ndarray, shape (4, 4)
    B : numpy.ndarray, shape (4, 1)
    """
    A = np.array([[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, -M_POLE * G / M_CART, 0.0], [0.0, 0.0, 0.0, 1.0],
                  [0.0, 0.0, (M_CART + M_POLE) * G / (LENGTH * M_CART), 0.0]])
    B = np.array([[0.0], [1.0 / M_CART], [0.0], [-1.0 / (LENGTH * M_CART)]])
    return A, B


def linear_scenario(theta0=0.6, t_final=8.0, t_avg=4.0):
    """The design scenario: the linearised cart-pole, SI units, N = 400, automatic coordinates.

    Parameters
    ----------
    theta0 : float, optional
        Initial pole angle (rad), also the design's x0 (the automatic network coordinates
        cover the state's range).
    t_final, t_avg : float, optional
        Horizon and start of the averaging window (s).

    Returns
    -------
    snnctrl.Scenario
    """
    import control

    A, B = linearisation()
    C = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])
    sys = control.ss(A, B, C, 0)
    return snnctrl.Scenario.from_system(
        sys, dt=0.01, t_final=t_final, t_avg=t_avg, x0=[0.0, 0.0, float(theta0), 0.0],
        P0=[1e-4, 1e-3, 1e-2, 1e-2],
        Q=[1e-8, 1e-4, 1e-8, 1e-4],        # force and torque disturbances on the rates (density)
        R=[1e-6, 1e-5],                    # 1 mm encoder, 3 mrad angle sensor per sample
        Qc=[1.0, 0.1, 10.0, 0.1], Rc=[0.1], name="zoo-cartpole-nonlinear",
        overrides={"network.N": 400, "network.state_scale": "auto"})


def _diagonal(value):
    """The diagonal of a scenario matrix.

    Parameters
    ----------
    value : float, list or list of lists
        A number, a flat list (the diagonal) or rows.

    Returns
    -------
    numpy.ndarray
    """
    a = np.asarray(value, dtype=float)
    return np.diag(a) if a.ndim == 2 else np.broadcast_to(a, (1,) if a.ndim == 0 else a.shape).copy()


def _noise(scenario):
    """Per-step process noise and per-sample sensor noise standard deviations (diagonals).

    Parameters
    ----------
    scenario : snnctrl.Scenario

    Returns
    -------
    q, r : numpy.ndarray
        ``sqrt(diag(Q) dt)`` (Q a spectral density) and ``sqrt(diag(R))``.
    """
    return (np.sqrt(_diagonal(scenario.config["noise"]["Q"]) * scenario.dt),
            np.sqrt(_diagonal(scenario.config["noise"]["R"])))


class _StepwiseController:
    """The step-wise API's controller behind the loop's interface.

    Parameters
    ----------
    scenario : snnctrl.Scenario
    method : str
    seed : int
    """

    def __init__(self, scenario, method, seed):
        self.c = snnctrl.Controller(scenario, method, seed=seed)

    def control(self):
        """The control to apply over the next step (numpy.ndarray)."""
        return self.c.control()

    def update(self, z, u):
        """Advance the controller over one step.

        Parameters
        ----------
        z : numpy.ndarray
            Measurement at the end of the step.
        u : numpy.ndarray
            Control applied during it.
        """
        self.c.update(z, u)

    @property
    def spikes(self):
        """Spikes of the last step (int)."""
        return len(self.c.spikes)

    def close(self):
        """Nothing to release."""


class _FmuController:
    """An exported controller FMU (FMI 2 co-simulation) stepped by fmpy.

    Parameters
    ----------
    fmu_path : str or pathlib.Path
        The ``.fmu`` file.
    seed : int
        Its ``seed`` parameter (set in initialisation mode).
    """

    def __init__(self, fmu_path, seed):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        md = read_model_description(str(fmu_path))
        self.refs = {v.name: v.valueReference for v in md.modelVariables}
        self.dt = float(md.defaultExperiment.stepSize)
        self.dir = extract(str(fmu_path))
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.dir, modelIdentifier=md.coSimulation.modelIdentifier,
                             instanceName="controller")
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.setInteger([self.refs["seed"]], [int(seed)])
        self.fmu.exitInitializationMode()
        self.k = 0
        self.nx = len(self._vector("x_hat"))

    def _vector(self, name):
        """Value references of ``name[1], name[2], ...``.

        Parameters
        ----------
        name : str

        Returns
        -------
        list of int
        """
        refs, i = [], 1
        while f"{name}[{i}]" in self.refs:
            refs.append(self.refs[f"{name}[{i}]"])
            i += 1
        return refs

    def control(self):
        """The FMU's output ``u`` (numpy.ndarray)."""
        return np.array(self.fmu.getReal(self._vector("u")))

    def update(self, z, u):
        """Feed ``z`` and a zero desired state, then one communication step.

        Parameters
        ----------
        z : numpy.ndarray
            Measurement at the end of the step.
        u : numpy.ndarray
            Control applied during it (the FMU holds its own).
        """
        self.fmu.setReal(self._vector("z"), [float(v) for v in z])
        self.fmu.setReal(self._vector("x_ref"), [0.0] * self.nx)
        self.fmu.doStep(currentCommunicationPoint=self.k * self.dt, communicationStepSize=self.dt)
        self.k += 1

    @property
    def spikes(self):
        """Spikes of the last communication step (int; 0 for a non-spiking method)."""
        ref = self.refs.get("spikes")
        return int(self.fmu.getInteger([ref])[0]) if ref is not None else 0

    def close(self):
        """Terminate and free the instance, remove its extracted folder."""
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def closed_loop(scenario, controller, seed, x0=None):
    """Close the loop of a controller around the nonlinear cart-pole.

    Parameters
    ----------
    scenario : snnctrl.Scenario
        The design (dt, steps, noise levels, weights).
    controller : object
        With ``control()`` -> u, ``update(z, u)``, ``spikes`` (of the last step), ``close()``.
    seed : int
        Seed of this loop's plant and sensor noise.
    x0 : array_like, optional
        True initial state (default the scenario's x0).

    Returns
    -------
    dict
        ``t``, ``x`` (steps + 1, 4), ``u`` (steps, 1), ``diverged`` (None or a message),
        ``spikes`` (the controller's spikes over the run).
    """
    rng = np.random.default_rng([int(seed), 29])
    q, r = _noise(scenario)
    dt = scenario.dt
    x = np.asarray(scenario.config["simulation"]["x0"] if x0 is None else x0, dtype=float).copy()
    C = scenario.C
    xs, us, diverged, spikes = [x.copy()], [], None, 0
    try:
        for _ in range(scenario.steps):
            u = np.asarray(controller.control(), dtype=float)
            x = rk4(x, float(u[0]), dt) + q * rng.standard_normal(4)
            if not np.all(np.isfinite(x)) or abs(x[2]) > np.pi / 2 or abs(x[0]) > 100.0:
                diverged = f"pole fell or cart ran away at t = {len(xs) * dt:.2f} s"
                break
            z = C @ x + r * rng.standard_normal(C.shape[0])
            controller.update(z, u)
            spikes += controller.spikes
            xs.append(x.copy())
            us.append(u.copy())
    except snnctrl.SimulationDiverged as exc:
        diverged = f"controller: {exc}"
    finally:
        controller.close()
    return {"t": np.arange(len(xs)) * dt, "x": np.array(xs), "u": np.array(us).reshape(-1, 1), "diverged": diverged,
            "spikes": spikes}


def _failed(message):
    """The record of a run that could not start.

    Parameters
    ----------
    message : str
        Why.

    Returns
    -------
    dict
        As :func:`closed_loop` returns, with no step and ``diverged`` = message.
    """
    return {"t": np.zeros(0), "x": np.zeros((0, 4)), "u": np.zeros((0, 1)), "diverged": message, "spikes": 0}


def cost(scenario, rec):
    """Averaged |x_i| over t >= t_avg and the quadratic cost of one run.

    Parameters
    ----------
    scenario : snnctrl.Scenario
    rec : dict
        From :func:`closed_loop`.

    Returns
    -------
    avg_abs : numpy.ndarray, shape (4,) or None
        None for a diverged run.
    J : float or None
        Mean of x^T Qc x + u^T Rc u over the steps.
    """
    if rec["diverged"] is not None:
        return None, None
    Qc = np.asarray(scenario.config["controller"]["Qc"], dtype=float)
    Rc = np.asarray(scenario.config["controller"]["Rc"], dtype=float)
    Qc = np.diag(Qc) if Qc.ndim == 1 else Qc
    Rc = np.diag(Rc) if Rc.ndim == 1 else np.atleast_2d(Rc)
    x, u = rec["x"][:-1], rec["u"]
    J = float(np.mean(np.einsum("ki,ij,kj->k", x, Qc, x) + np.einsum("ki,ij,kj->k", u, Rc, u)))
    late = rec["t"] >= scenario.t_avg
    return np.mean(np.abs(rec["x"][late]), axis=0), J


def compare(methods=("snn-lqg",), seeds=5, theta0=0.6, fmu=True, t_final=8.0):
    """Per-method cost of the nonlinear cart-pole, and ratios paired by seed against lqg.

    Parameters
    ----------
    methods : sequence of str
        Methods compared with lqg (lqg is always run).
    seeds : int
        Seeds 0..seeds-1.
    theta0 : float
        Initial pole angle (rad); the linear design's validity shrinks with it.
    fmu : bool
        Also run every method through an exported controller FMU (needs fmpy).
    t_final : float
        Horizon (s); t_avg is half of it.

    Returns
    -------
    dict
        ``scenario`` (name), ``theta0``, ``seeds``, ``rows``: one dict per (path, method)
        with ``path`` (``"stepwise"`` or ``"fmu"``), ``method``, ``avg_abs`` (mean over the
        finished seeds per state), ``J`` (mean), ``ratio`` (mean paired ratio of averaged
        |x_i| to lqg's on the same path), ``J_ratio``, ``failures`` (seed, message),
        ``spikes_per_step``; ``fmu_vs_stepwise``: the largest |x| difference between the
        two paths per method (None without ``fmu``).
    """
    methods = ["lqg"] + [m for m in methods if m != "lqg"]
    for m in methods:
        snnctrl.method_info(m)
    sc = linear_scenario(theta0, t_final=t_final, t_avg=t_final / 2)
    paths = ["stepwise"] + (["fmu"] if fmu else [])
    folder = pathlib.Path(tempfile.mkdtemp(prefix="zoo_nl_")) if fmu else None
    recs = {}
    try:
        for m in methods:
            fmu_path, export_error = None, None
            if fmu:
                from snnctrl.fmu_export import export_fmu

                try:
                    fmu_path = export_fmu(sc, folder / f"{m.replace('+', '_')}.fmu", method=m)
                except Exception as exc:  # noqa: BLE001 - reported per seed, never raised
                    export_error = f"FMU export: {type(exc).__name__}: {exc}"
            for path in paths:
                for s in range(seeds):
                    if path == "fmu" and export_error:
                        recs[(path, m, s)] = _failed(export_error)
                        continue
                    try:
                        ctrl = _StepwiseController(sc, m, s) if path == "stepwise" else _FmuController(fmu_path, s)
                    except Exception as exc:  # noqa: BLE001 - a refused controller is a failure row
                        recs[(path, m, s)] = _failed(f"controller refused: {type(exc).__name__}: {exc}")
                        continue
                    recs[(path, m, s)] = closed_loop(sc, ctrl, s)
    finally:
        if folder is not None:
            shutil.rmtree(folder, ignore_errors=True)
    rows = []
    for path in paths:
        base = {s: cost(sc, recs[(path, "lqg", s)]) for s in range(seeds)}
        for m in methods:
            costs = {s: cost(sc, recs[(path, m, s)]) for s in range(seeds)}
            ok = [s for s in range(seeds) if costs[s][0] is not None and base[s][0] is not None]
            rows.append({
                "path": path, "method": m,
                "avg_abs": np.mean([costs[s][0] for s in ok], axis=0).tolist() if ok else None,
                "J": float(np.mean([costs[s][1] for s in ok])) if ok else None,
                "ratio": np.mean([costs[s][0] / base[s][0] for s in ok], axis=0).tolist() if ok else None,
                "J_ratio": float(np.mean([costs[s][1] / base[s][1] for s in ok])) if ok else None,
                "failures": [(s, recs[(path, m, s)]["diverged"]) for s in range(seeds)
                             if recs[(path, m, s)]["diverged"] is not None],
                "spikes_per_step": (float(np.mean([recs[(path, m, s)]["spikes"] / sc.steps for s in ok]))
                                    if ok and snnctrl.method_info(m).spiking else None)})
    agree = None
    if fmu:
        agree = {}
        for m in methods:
            d = [float(np.max(np.abs(recs[("fmu", m, s)]["x"] - recs[("stepwise", m, s)]["x"])))
                 for s in range(seeds) if recs[("fmu", m, s)]["x"].shape == recs[("stepwise", m, s)]["x"].shape]
            agree[m] = max(d) if d else None
    return {"scenario": sc.name, "theta0": theta0, "seeds": seeds, "rows": rows, "fmu_vs_stepwise": agree}


def markdown(result):
    """:func:`compare`'s result as a Markdown table.

    Parameters
    ----------
    result : dict
        From :func:`compare`.

    Returns
    -------
    str
    """
    out = [f"Nonlinear cart-pole from theta0 = {result['theta0']} rad, seeds 0-{result['seeds'] - 1}", "",
           "| path | method | averaged abs x (x, v, theta, omega) | ratio vs lqg | J | J ratio | spikes/step "
           "| failures |",
           "|---|---|---|---|---|---|---|---|"]
    for r in result["rows"]:
        avg = "-" if r["avg_abs"] is None else ", ".join(f"{v:.3g}" for v in r["avg_abs"])
        ratio = "-" if r["ratio"] is None else ", ".join(f"{v:.3f}" for v in r["ratio"])
        J = "-" if r["J"] is None else f"{r['J']:.4g}"
        Jr = "-" if r["J_ratio"] is None else f"{r['J_ratio']:.3f}"
        fails = "; ".join(f"seed {s}: {msg}" for s, msg in r["failures"]) or "-"
        sp = "-" if r["spikes_per_step"] is None else f"{r['spikes_per_step']:.2f}"
        out.append(f"| {r['path']} | {r['method']} | {avg} | {ratio} | {J} | {Jr} | {sp} | {fails} |")
    if result["fmu_vs_stepwise"]:
        out += ["", "max |x_fmu - x_stepwise| per method: " + ", ".join(
            f"{m} {'-' if d is None else f'{d:.2g}'}" for m, d in result["fmu_vs_stepwise"].items())]
    return "\n".join(out)


def main(argv=None):
    """Run :func:`compare` and print its table.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).
    """
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=5, help="seeds 0..S-1 (default 5)")
    p.add_argument("--theta0", type=float, default=0.6, help="initial pole angle (rad), default 0.6")
    p.add_argument("--methods", default="snn-lqg", help="comma-separated methods compared with lqg")
    p.add_argument("--t-final", type=float, default=8.0, help="horizon (s), default 8")
    p.add_argument("--no-fmu", action="store_true", help="skip the FMU path")
    args = p.parse_args(argv)
    if args.seeds < 1:
        p.error(f"--seeds: must be >= 1, got {args.seeds}")
    print(markdown(compare(args.methods.split(","), args.seeds, args.theta0, not args.no_fmu, args.t_final)))


if __name__ == "__main__":
    main()

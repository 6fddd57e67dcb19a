"""The engine's SNN-LQR-MSIF network as plain arrays, for building it in other simulators.

Everything comes from snnctrl's own scenario and decoders (``snnctrl.decoders``,
``Scenario.A/B/C/dt``, the LQR gain the engine records in ``SimulationResult.lqr_gain``)
and, for what the Python API does not expose (the MSIF gain sequence, the exact filter
propagator of the slow weights), from the formulas of docs/theory.md as the numpy
reference (``benchmarks/numpy_reference.py``) implements them.

The network (leaky voltage, impulse spikes, Boerlin fast weights; docs/theory.md s. 6):
one step of length h from t_k,

    V <- e^{-lam h} V + D^T w_k + psi D^T (L_top G r) + sigma_v sqrt(h) n,   r <- e^{-lam h} r,

then greedy resolution: while max_i (V_i - T_i) > 0 the neuron i furthest above fires,
``r_i += 1``, ``V -= G^T G_i + mu lam^2 e_i``. Here G = [D; Dbar] (12 x N), ``w_k = phi
K_xi z_{k+1}`` the measurement drive (phi = (1 - e^{-lam h}) / lam, psi = h e^{-lam h}),
``L_top = [F + lam I - B_f K_c, B_f K_c]`` the top half of the slow-weight matrix (the
bottom half is zero for regulation to zero with the leaky voltage), and the control
``u = -K_c (D - Dbar) r``. The network is driven by the measurements z, recorded from an
engine run (open-loop replay), or by a plant stepped in Python (closed loop).
"""

import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
import numpy_reference as ref  # noqa: E402

import snnctrl  # noqa: E402

PRESET, METHOD, SEED = "rendezvous", "snn-lqr-msif", 0


class NetworkSpec:
    """Matrices and constants of one scenario's SNN-LQR-MSIF network.

    Parameters
    ----------
    scenario : snnctrl.Scenario
        A scenario the numpy reference supports (corrected conventions, leaky voltage,
        no state scaling, regulation to zero).
    seed : int
        Seed of the decoders.

    Attributes
    ----------
    G, D, Dbar : numpy.ndarray
        Stacked decoder (12 x N) and its halves.
    T : numpy.ndarray
        Thresholds, shape (N,).
    r0 : numpy.ndarray
        Initial rates, the least-norm solution of ``G r0 = [xhat0; 0]``.
    Lq : numpy.ndarray
        ``L_top G`` (6 x N): the slow weights' read-out of r.
    Kxi, Kc : numpy.ndarray
        Measurement gain of the drive (6 x nz) and LQR gain (nu x 6).
    ea, phi, psi, sigma, self_reset : float
        Step constants (see the module docstring).
    """

    def __init__(self, scenario, seed=SEED):
        sc = scenario
        ref.check_scenario(sc)
        cfg = sc.config
        net = cfg["network"]
        if net["leak"] not in ("leaky", "auto") or net["state_scale"] is not None:  # "auto": leaky for the MSIF
            raise NotImplementedError("peers: leaky voltage and no state_scale only")
        self.scenario, self.seed = sc, seed
        A, B, C, dt = sc.A, sc.B, sc.C, sc.dt
        nx = sc.nx
        self.nx, self.dt, self.steps = nx, dt, sc.steps
        lam, mu, nu = float(net["lambda"]), float(net["mu"]), float(net["nu"])
        self.D, self.Dbar = snnctrl.decoders(sc, seed)
        self.G = np.ascontiguousarray(np.vstack([self.D, self.Dbar]))
        self.N = self.G.shape[1]
        self.T = (np.sum(self.G**2, axis=0) + nu * lam + mu * lam**2) / float(net["threshold_divisor"])
        self.self_reset = mu * lam**2
        self.ea = np.exp(-lam * dt)
        self.phi = (1.0 - self.ea) / lam
        self.psi = dt * self.ea
        self.sigma = float(net["voltage_noise"]) * np.sqrt(dt)
        self.lam = lam
        # LQR gain: the python API's lqr (python-control's convention, as the core)
        Qc = ref._mat(cfg["controller"]["Qc"], nx)
        Rc = ref._mat(cfg["controller"]["Rc"], B.shape[1])
        self.Kc = snnctrl.lqr(A, B, Qc, Rc)[0]
        # MSIF gain over the run (data independent); the peers need it constant
        self.K = self._msif_gain(sc)
        Ahat = float(cfg["faults"]["model_scale"]) * A
        Phi_x, Phi_u, Phi_z = ref.filter_propagator(Ahat, B, C, self.K, dt)
        F, Bf, self.Kxi = (Phi_x - np.eye(nx)) / dt, Phi_u / dt, Phi_z / dt
        BK = Bf @ self.Kc
        self.L_top = np.hstack([F + lam * np.eye(nx) - BK, BK])
        self.Lq = self.L_top @ self.G
        sim = cfg["simulation"]
        x0 = np.asarray(sim["x0"], dtype=float)
        xhat0 = x0 if sim["xhat0"] is None else np.asarray(sim["xhat0"], dtype=float)
        y0 = np.concatenate([xhat0, np.zeros(nx)])
        self.r0 = self.G.T @ np.linalg.solve(self.G @ self.G.T, y0)
        self.Ad, self.Bd = ref.zoh(A, B, dt)
        self.C = C
        self.t_avg = float(sim["t_avg"])

    def _msif_gain(self, sc):
        cfg = sc.config
        nx, C = sc.nx, sc.C
        P = ref._mat(cfg["simulation"]["P0"], nx)
        R = ref._mat(cfg["noise"]["R"], C.shape[0])
        Q = ref._mat(cfg["noise"]["Q"], nx)
        delta = float(cfg["estimator"]["delta"])
        Cp = np.linalg.pinv(C)
        gains = None
        for _ in range(sc.steps):
            K = Cp * np.clip(np.diag(C @ P @ C.T + R) / delta, -1.0, 1.0)
            if gains is None:
                gains = K
                Phi, Qd = ref.van_loan(sc.A - K @ C, Q + K @ (R * sc.dt) @ K.T, sc.dt)
            elif not np.array_equal(K, gains):
                raise NotImplementedError("peers: the MSIF gain changes during the run (saturated gain only)")
            P = Phi @ P @ Phi.T + Qd
        return gains

    def measurement_drive(self, z):
        """Per-step measurement drive ``w_k = phi K_xi z_{k+1}``, shape (steps, 6), from z (steps + 1, nz)."""
        return self.phi * (np.asarray(z)[1:] @ self.Kxi.T)

    def decode(self, r):
        """Estimate ``D r`` and control ``-K_c (D - Dbar) r`` for rates r (..., N)."""
        r = np.asarray(r)
        return r @ self.D.T, -(r @ (self.D - self.Dbar).T) @ self.Kc.T


def greedy_resolve(spec, V, r, cap=None):
    """Exact greedy resolution in place: the neuron furthest above threshold fires first.

    Returns the neurons that fired, in order. ``V`` and ``r`` are float64 arrays (N,).
    """
    G, T, reset = spec.G, spec.T, spec.self_reset
    cap = 4 * spec.N + 100 if cap is None else cap
    fired = []
    margin = V - T
    while True:
        i = int(np.argmax(margin))
        if margin[i] <= 0.0:
            return fired
        if len(fired) >= cap:
            raise RuntimeError(f"more than {cap} spikes in one step (runaway network)")
        dV = G.T @ G[:, i]
        dV[i] += reset
        V -= dV
        margin -= dV
        r[i] += 1.0
        fired.append(i)


def native_resolve(spec, V, r):
    """Brian2's rule: every neuron above threshold fires at once, then the fast weights act.

    Applied low-rank, ``V -= G^T (sum of the fired columns) + mu lam^2`` on the fired.
    """
    s = np.flatnonzero(V > spec.T)
    if s.size:
        V -= spec.G.T @ spec.G[:, s].sum(axis=1)
        V[s] -= spec.self_reset
        r[s] += 1.0
    return s


def fast_weights(spec):
    """Dense fast weights ``G^T G + mu lam^2 I`` (subtracted on a spike), N x N."""
    W = spec.G.T @ spec.G
    W[np.diag_indices(spec.N)] += spec.self_reset
    return W


def replay_numpy(spec, w, rule="greedy", rng=None):
    """The network driven by the measurement drive ``w`` (steps, 6), in numpy.

    Returns the rates at every step (steps + 1, N) and the spikes per step.
    """
    V, r = np.zeros(spec.N), spec.r0.copy()
    rates = np.empty((w.shape[0] + 1, spec.N))
    rates[0] = r
    counts = np.zeros(w.shape[0], dtype=np.int64)
    for k in range(w.shape[0]):
        V = spec.ea * V + spec.D.T @ (w[k] + spec.psi * (spec.Lq @ r))
        if rng is not None and spec.sigma > 0:
            V += spec.sigma * rng.standard_normal(spec.N)
        r *= spec.ea
        fired = greedy_resolve(spec, V, r) if rule == "greedy" else native_resolve(spec, V, r)
        counts[k] = len(fired)
        rates[k + 1] = r
    return rates, counts


def engine_run(sc, seed=SEED):
    """The engine's run of the method on ``sc`` (its z drives the replays)."""
    return snnctrl.simulate(sc, METHOD, seed)


def load(N=None, steps=None, voltage_noise=None):
    """The preset with N, the horizon and the voltage noise optionally overridden."""
    sc = snnctrl.load_scenario(PRESET)
    ov = {}
    if N is not None:
        ov["network.N"] = int(N)
    if steps is not None:
        ov["simulation.t_final"] = steps * sc.dt
        t_avg = float(sc.config["simulation"]["t_avg"])
        ov["simulation.t_avg"] = t_avg if steps * sc.dt > t_avg else 0.0
    if voltage_noise is not None:
        ov["network.voltage_noise"] = float(voltage_noise)
    return sc.with_overrides(ov) if ov else sc


def metrics(spec, x, xhat, spikes_per_step):
    """Spikes per step and the averaged errors over ``t >= t_avg``: mean |x|, mean |x - xhat|."""
    t = np.arange(x.shape[0]) * spec.dt
    w = t >= spec.t_avg - 1e-9
    return {"spikes_per_step": float(spikes_per_step),
            "avg_abs_state": np.mean(np.abs(x[w]), axis=0).tolist(),
            "avg_abs_est_error": np.mean(np.abs(x[w] - xhat[w]), axis=0).tolist()}


def peer_inputs(args):
    """What a peer's child process needs: the scenario, its network, the engine's run of it,
    the measurement drive to replay and, for a closed loop, the engine's realised noise.

    Parameters
    ----------
    args : argparse.Namespace
        The child's arguments (``N``, ``steps``, ``no_noise``, ``closed_loop``).

    Returns
    -------
    tuple
        ``(sc, spec, eng, w, closed)``; ``closed`` is None for an open-loop replay.
    """
    sc = load(N=args.N, steps=args.steps, voltage_noise=0.0 if args.no_noise else None)
    spec = NetworkSpec(sc)
    eng = engine_run(sc)
    w = spec.measurement_drive(eng.z)
    closed = None
    if args.closed_loop:
        import numpy_reference as ref
        closed = ref.noise_from_result(sc, eng)
    return sc, spec, eng, w, closed

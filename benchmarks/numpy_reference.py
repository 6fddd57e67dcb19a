"""A plain numpy implementation of the SNN-LQR-MSIF closed loop (the baseline).

Written from docs/theory.md, not from the C++ sources, for the corrected conventions
(presets ``rendezvous``, ``workbench`` and their ``-scaled`` variants):

* plant: exact zero-order hold, ``x[k+1] = Ad x[k] + Bd u[k] + w[k]``,
  ``w ~ N(0, Qd)`` (Van Loan), ``z[k] = C x[k] + v[k]``, ``v ~ N(0, R)``;
* MSIF gain ``K = C^+ diag(sat(diag(C P C^T + R) / delta))`` used as a
  continuous-time gain, covariance of the filter actually run
  ``P' = F P + P F^T + Q + K Rc K^T``, ``F = Ahat - K C``, ``Rc = R dt``,
  integrated exactly over each step (Van Loan: ``P <- Phi P Phi^T + Qd_F``);
* network (SNN-LQR-MSIF, Fig. 3): stacked decoder ``G = [D; Dbar]``,
  ``V' = -lambda V + G^T g(r) + Omega_f s + eta`` with
  ``g = [(F + lambda I - Bf Kc) xhat + Bf Kc xD + Kf z ; xD' + lambda xD]``,
  ``xhat = D r``, ``xD`` the reference, ``u = -Kc (D - Dbar) r``. The filter matrices
  ``F, Bf, Kf`` are the paper's ``Ahat - K C, B, K`` (``slow_weights="continuous"``)
  or, as the core uses them for the exact-integrator presets, the exactly discretised
  filter written as a rate (``slow_weights="exact-filter"``, the default):
  ``F = (Phi_x - I)/dt, Bf = Phi_u/dt, Kf = Phi_z/dt`` with ``xhat+ = Phi_x xhat +
  Phi_u u + Phi_z z`` the exact step of ``xhat' = (Ahat - K C) xhat + B u + K z``, so
  that the spike-free limit of the network is the exact filter;
* optionally (docs/theory.md section 8) network coordinates ``xi = S^-1 x``,
  ``S = diag(state_scale)``: every filter matrix, the reference and the LQR are
  transformed (``S^-1 F S``, ``S^-1 Bf``, ``S^-1 Kf``, ``Kc S``), ``x_hat = S D r``;
  and the leak-compensated voltage (``leak = "compensated"``):
  ``V' = G^T (X' + lambda G r) + mu lambda^3 r + Omega_f s`` with no ``-lambda V``;
  ``Omega_f = -(G^T G + mu lambda^2 I)``, thresholds
  ``T_i = (|G_i|^2 + nu lambda + mu lambda^2) / divisor``;
  between step boundaries ``r`` decays as ``exp(-lambda t)`` and the voltage ODE is
  integrated exactly; at the boundary the neuron furthest above threshold fires
  (``r_i += 1``, ``V += Omega_f[:, i]``) until none is above (greedy resolution);
  voltage noise is a per-step increment ``N(0, voltage_noise^2 dt)``;
* ``r0 = G^+ [xhat0; xD0]``, ``V0 = 0``; loop order: ``u[k]`` from the network,
  plant to ``x[k+1]``, ``z[k+1]``, network and covariance over the step.

Two ways of applying the recurrent weights: ``weights="lowrank"`` (the natural numpy
way, ``G^T (M (G r))``, O(N m) per step and per spike) and ``weights="dense"`` (every
N x N weight matrix formed, as the paper writes them; O(N^2) per step).

The random streams of the C++ core cannot be reproduced here, so the noise can be
given (``process_noise``, ``sensor_noise``, e.g. taken from a C++ run by
:func:`noise_from_result`); otherwise numpy draws its own.
"""

import time

import numpy as np
import scipy.linalg

import snnctrl

SUPPORTED = {
    ("noise", "process"): "zoh",
    ("controller", "feedback"): "estimate",
    ("estimator", "time"): "continuous",
    ("estimator", "integrator"): "exact",
    ("estimator", "measurement_density"): "R*dt",
    ("estimator", "covariance"): "own",
    ("estimator", "sat_first_channel_only"): False,
    ("estimator", "noisy_prediction"): False,
    ("network", "spike_mode"): "impulse",
    ("network", "fast_weights"): "boerlin",
    ("network", "initial_rates"): "pinv-stacked",
}


def _mat(value, n):
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        return a * np.eye(n)
    if a.ndim == 1:
        return np.diag(a)
    return a


def zoh(A, B, dt):
    """Exact discretisation with the input held: ``Ad, Bd``."""
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A
    M[:n, n:] = B
    E = scipy.linalg.expm(M * dt)
    return E[:n, :n], E[:n, n:]


def van_loan(F, Q, dt):
    """``Phi = e^{F dt}`` and ``Qd = int_0^dt e^{F s} Q e^{F^T s} ds``."""
    n = F.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -F
    M[:n, n:] = Q
    M[n:, n:] = F.T
    E = scipy.linalg.expm(M * dt)
    Phi = E[n:, n:].T
    Qd = Phi @ E[:n, n:]
    return Phi, 0.5 * (Qd + Qd.T)


def psd_factor(S):
    """A matrix ``L`` with ``L L^T = S`` for a symmetric positive semidefinite ``S``."""
    w, U = np.linalg.eigh(0.5 * (S + S.T))
    return U * np.sqrt(np.clip(w, 0.0, None))


def check_scenario(sc):
    """Raise ``NotImplementedError`` for conventions this reference does not implement."""
    cfg = sc.config
    for (section, key), want in SUPPORTED.items():
        if cfg[section][key] != want:
            raise NotImplementedError(f"{section}.{key} = {cfg[section][key]!r} (only {want!r})")
    if cfg["faults"]["silencing"] or cfg["faults"]["outliers"]:
        raise NotImplementedError("faults (silencing, outliers)")
    if any(cfg["reference"][k] is not None for k in ("x", "times", "values")):
        raise NotImplementedError("a reference trajectory (the regulation target is zero)")
    if cfg["network"]["leak"] not in ("auto", "leaky", "compensated"):  # pragma: no cover - schema
        raise NotImplementedError(f"network.leak = {cfg['network']['leak']!r}")


def noise_from_result(sc, result):
    """The plant and sensor noise realised in a C++ run, recovered from its records.

    Returns
    -------
    w : numpy.ndarray, shape (steps, nx)
        ``x[k+1] - Ad x[k] - Bd u[k]``.
    v : numpy.ndarray, shape (steps + 1, nz)
        ``z[k] - C x[k]``.
    """
    Ad, Bd = zoh(sc.A, sc.B, sc.dt)
    x, u = result.x, result.u
    w = x[1:] - x[:-1] @ Ad.T - u[:-1] @ Bd.T
    v = result.z - x @ sc.C.T
    return w, v


def filter_propagator(Ahat, B, C, K, dt):
    """``Phi_x, Phi_u, Phi_z`` of the exact step of ``xhat' = (Ahat - K C) xhat + B u + K z``."""
    n, m, p = Ahat.shape[0], B.shape[1], C.shape[0]
    M = np.zeros((n + m + p, n + m + p))
    M[:n, :n] = Ahat - K @ C
    M[:n, n:n + m] = B
    M[:n, n + m:] = K
    E = scipy.linalg.expm(M * dt)
    return E[:n, :n], E[:n, n:n + m], E[:n, n + m:]


def simulate(scenario, seed=0, weights="lowrank", process_noise=None, sensor_noise=None,
             voltage_noise=True, rng=None, slow_weights="exact-filter"):
    """Run the SNN-LQR-MSIF closed loop in numpy.

    Parameters
    ----------
    scenario : str or snnctrl.Scenario
        Preset name or scenario (corrected conventions, see :data:`SUPPORTED`).
    seed : int
        Seed of the decoders (taken from the core, ``snnctrl.decoders``) and of numpy's
        own noise when no noise is given.
    weights : {"lowrank", "dense"}
        How the recurrent weights are applied.
    process_noise : array (steps, nx), optional
        ``w[k]`` added at step ``k -> k+1``; default: drawn from ``N(0, Qd)``.
    sensor_noise : array (steps + 1, nz), optional
        ``v[k]`` of ``z[k]``; default: drawn from ``N(0, R)``.
    voltage_noise : bool
        Draw the network's voltage noise (when its density is not zero).
    rng : numpy.random.Generator, optional
        Source of numpy's own noise (default ``default_rng(seed)``).
    slow_weights : {"exact-filter", "continuous"}
        Filter matrices of the slow weights (see the module docstring).

    Returns
    -------
    dict
        ``t, x, x_hat, u, z`` (rows per step), ``spike_steps, spike_neurons``,
        ``setup_seconds`` and ``loop_seconds``.
    """
    if weights not in ("lowrank", "dense"):
        raise ValueError(f"weights: 'lowrank' or 'dense', got {weights!r}")
    if slow_weights not in ("exact-filter", "continuous"):
        raise ValueError(f"slow_weights: 'exact-filter' or 'continuous', got {slow_weights!r}")
    t_start = time.perf_counter()
    sc = snnctrl.load_scenario(scenario)
    check_scenario(sc)
    cfg = sc.config
    rng = np.random.default_rng(seed) if rng is None else rng

    # ---------------------------------------------------------------- set-up
    A, B, C = sc.A, sc.B, sc.C
    nx, nz, dt, steps = sc.nx, C.shape[0], sc.dt, sc.steps
    sim, net, est = cfg["simulation"], cfg["network"], cfg["estimator"]
    x0 = np.asarray(sim["x0"], dtype=float)
    xhat0 = x0 if sim["xhat0"] is None else np.asarray(sim["xhat0"], dtype=float)
    P = _mat(sim["P0"], nx)
    Q = _mat(cfg["noise"]["Q"], nx)
    R = _mat(cfg["noise"]["R"], nz)
    Qc = _mat(cfg["controller"]["Qc"], nx)
    Rc_lqr = _mat(cfg["controller"]["Rc"], B.shape[1])
    Ahat = float(cfg["faults"]["model_scale"]) * A
    delta = float(est["delta"])
    Rc = R * dt                                   # measurement density of sampled noise

    S = scipy.linalg.solve_continuous_are(A, B, Qc, Rc_lqr)
    Kc = np.linalg.solve(Rc_lqr, B.T @ S)         # u = -Kc (x - xD)
    Ad, Bd = zoh(A, B, dt)
    Lq = psd_factor(van_loan(A, Q, dt)[1])
    Lr = psd_factor(R)
    C_pinv = np.linalg.pinv(C)

    lam, mu, nu = float(net["lambda"]), float(net["mu"]), float(net["nu"])
    D, Dbar = snnctrl.decoders(sc, seed)
    N = D.shape[1]
    G = np.ascontiguousarray(np.vstack([D, Dbar]))      # m x N, m = 2 nx
    m = G.shape[0]
    T = (np.sum(G * G, axis=0) + nu * lam + mu * lam**2) / float(net["threshold_divisor"])
    self_reset = mu * lam**2
    sigma_v = float(net["voltage_noise"]) * np.sqrt(dt) if voltage_noise else 0.0
    cap = int(net["max_spikes_per_step"]) or 4 * N + 100   # safety cap (theory.md: 4 N + 100)

    leaky = net["leak"] in ("leaky", "auto")  # "auto": leaky for the MSIF network (theory.md section 10)
    scale = np.ones(nx) if net["state_scale"] is None else np.asarray(net["state_scale"], dtype=float)
    Sm, Sinv = np.diag(scale), np.diag(1.0 / scale)
    Kc_xi = Kc @ Sm                               # the LQR in network coordinates

    # Exact integration over a step of V' = -a V + G^T (c + L y0 e^{-lam t}) + kappa r0 e^{-lam t}:
    # V(dt) = e^{-a dt} V + phi G^T c + psi (G^T L y0 + kappa r0).
    decay = np.exp(-lam * dt)                     # of r and y = G r
    if leaky:                                     # a = lam, kappa = 0
        a_decay, kappa = decay, 0.0
        phi = (1.0 - decay) / lam                 # int_0^dt e^{-lam (dt - s)} ds
        psi = dt * decay                          # int_0^dt e^{-lam (dt - s)} e^{-lam s} ds
    else:                                         # compensated: a = 0, kappa = mu lam^3
        a_decay, kappa = 1.0, mu * lam**3
        phi = dt
        psi = (1.0 - decay) / lam                 # int_0^dt e^{-lam s} ds

    if weights == "dense":
        W_fast = -(G.T @ G)                       # Omega_f = -(G^T G + mu lam^2 I)
        W_fast[np.diag_indices(N)] -= self_reset
        W_slow, L_slow = None, None

    x_ref = np.zeros(nx)                          # regulation to zero
    x_ref_prev = x_ref.copy()
    r = np.linalg.pinv(G) @ np.concatenate([xhat0 / scale, x_ref / scale])
    V = np.zeros(N)

    if process_noise is None:
        process_noise = rng.standard_normal((steps, nx)) @ Lq.T
    if sensor_noise is None:
        sensor_noise = rng.standard_normal((steps + 1, nz)) @ Lr.T
    process_noise = np.asarray(process_noise, dtype=float)
    sensor_noise = np.asarray(sensor_noise, dtype=float)

    xs = np.empty((steps + 1, nx))
    xhats = np.empty((steps + 1, nx))
    us = np.empty((steps + 1, B.shape[1]))
    zs = np.empty((steps + 1, nz))
    spike_steps, spike_neurons = [], []
    cov_K, cov_Phi, cov_Qd = None, None, None
    filt_K = None
    x = x0.copy()
    z = C @ x + sensor_noise[0]
    t_loop = time.perf_counter()

    # ------------------------------------------------------------------ loop
    for k in range(steps + 1):
        y = G @ r
        u = -Kc_xi @ (y[:nx] - y[nx:])
        xs[k], xhats[k], us[k], zs[k] = x, scale * y[:nx], u, z
        if k == steps:
            break
        # plant and sensor
        x = Ad @ x + Bd @ u + process_noise[k]
        z = C @ x + sensor_noise[k + 1]
        # reference (zero here) and its derivative
        x_ref_prev, x_ref = x_ref, np.zeros(nx)
        x_ref_dot = (x_ref - x_ref_prev) / dt
        # MSIF gain from the current covariance
        Pzz = C @ P @ C.T + R
        K = C_pinv * np.clip(np.diag(Pzz) / delta, -1.0, 1.0)   # C^+ diag(sat(.))
        # filter matrices of the slow weights (rebuilt when the gain changes)
        if filt_K is None or not np.array_equal(K, filt_K):
            if slow_weights == "continuous":
                F, Bf, Kf = Ahat - K @ C, B, K
            else:
                Phi_x, Phi_u, Phi_z = filter_propagator(Ahat, B, C, K, dt)
                F, Bf, Kf = (Phi_x - np.eye(nx)) / dt, Phi_u / dt, Phi_z / dt
            F, Bf, Kf = Sinv @ F @ Sm, Sinv @ Bf, Sinv @ Kf     # network coordinates
            L = np.zeros((m, m))
            BK = Bf @ Kc_xi
            L[:nx, :nx] = F + lam * np.eye(nx) - BK
            L[:nx, nx:] = BK
            if not leaky:
                L[nx:, nx:] = lam * np.eye(nx)        # X' + lam G r: the decoded reference
            filt_K = K
        # drive in decoded coordinates: g = c + L y
        ref_term = x_ref_dot + lam * x_ref if leaky else x_ref_dot
        c = np.concatenate([Kf @ z, ref_term / scale])
        if weights == "lowrank":
            V = a_decay * V + G.T @ (phi * c + psi * (L @ y))
            if kappa:
                V += (psi * kappa) * r
        else:
            if L_slow is not L:
                W_slow, L_slow = G.T @ (L @ G), L   # all slow weights, N x N (new gain)
                W_slow[np.diag_indices(N)] += kappa
            V = a_decay * V + phi * (G.T @ c) + psi * (W_slow @ r)
        if sigma_v > 0:
            V += sigma_v * rng.standard_normal(N)
        r *= decay
        # greedy spike resolution
        margin = V - T
        for count in range(cap + 1):
            i = int(np.argmax(margin))
            if margin[i] <= 0.0:
                break
            if count == cap:
                raise RuntimeError(f"step {k + 1}: more than {cap} spikes (runaway network)")
            r[i] += 1.0
            if weights == "lowrank":
                dV = G.T @ G[:, i]
                dV[i] += self_reset
                V -= dV
                margin -= dV
            else:
                V += W_fast[i]                      # symmetric: row i = column i
                margin += W_fast[i]
            spike_steps.append(k + 1)
            spike_neurons.append(i)
        # MSIF covariance over the step (exact Lyapunov flow for the gain used)
        if cov_K is None or not np.array_equal(K, cov_K):
            cov_Phi, cov_Qd = van_loan(Ahat - K @ C, Q + K @ Rc @ K.T, dt)
            cov_K = K
        P = cov_Phi @ P @ cov_Phi.T + cov_Qd
        P = 0.5 * (P + P.T)

    t_end = time.perf_counter()
    return {
        "t": np.arange(steps + 1) * dt, "x": xs, "x_hat": xhats, "u": us, "z": zs,
        "spike_steps": np.asarray(spike_steps, dtype=np.int64),
        "spike_neurons": np.asarray(spike_neurons, dtype=np.int64),
        "N": N, "steps": steps,
        "setup_seconds": t_loop - t_start, "loop_seconds": t_end - t_loop,
        "wall_seconds": t_end - t_start,
    }

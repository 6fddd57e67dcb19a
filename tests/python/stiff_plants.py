"""Custom plants written in SI units with precise sensors or strong actuators: Riccati
problems whose numbers span many decades (the unit-free solver's test cases)."""

import numpy as np


def _scenario(A, B, C, *, dt, t_final, x0, P0, Q, R, Qc, Rc, name):
    return {"name": name,
            "model": {"kind": "custom", "A": np.asarray(A, float).tolist(), "B": np.asarray(B, float).tolist(),
                      "C": np.asarray(C, float).tolist()},
            "simulation": {"dt": dt, "t_final": t_final, "t_avg": 0.0, "x0": list(x0), "P0": list(P0),
                           "divergence_limit": 1e12},
            "noise": {"Q": list(Q), "R": list(R)},
            "controller": {"Qc": list(Qc), "Rc": list(Rc)}}


def pneumatic_cylinder():
    """Double-acting pneumatic cylinder in SI: state [x m, v m/s, p1 Pa, p2 Pa], u the valve's mass flow (kg/s).

    Mass 1 kg, piston area 1e-3 m^2, chamber volume 1e-4 m^3 at 3e5 Pa, adiabatic
    (kappa = 1.4, R T = 287 * 293), friction 10 N s/m, leakage 0.5 /s; a 10 um encoder and
    100 Pa pressure sensors sampled at 1 kHz.
    """
    area, volume, p0, kappa, rt = 1e-3, 1e-4, 3e5, 1.4, 287.0 * 293.0
    stiff = kappa * p0 * area / volume   # Pa per m of stroke
    flow = kappa * rt / volume           # Pa/s per kg/s
    A = [[0, 1, 0, 0], [0, -10.0, area, -area], [0, -stiff, -0.5, 0], [0, stiff, 0, -0.5]]
    B = [[0], [0], [flow], [-flow]]
    C = [[1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    return _scenario(A, B, C, dt=1e-3, t_final=0.5, x0=[0.01, 0, 0, 0], P0=[1e-8, 1e-4, 1e6, 1e6],
                     Q=[0, 1e-2, 1e6, 1e6], R=[1e-10, 1e4, 1e4], Qc=[1e6, 1e2, 1e-10, 1e-10], Rc=[1e6],
                     name="pneumatic-si")


def flexible_spacecraft():
    """Rigid-body attitude with one lightly damped flexible mode (20 rad/s, 0.5 % damping):
    state [theta rad, omega rad/s, q m, q' m/s]; a 10 urad star tracker, torque in N m (J = 1e3 kg m^2)."""
    wf, zeta, J = 20.0, 0.005, 1e3
    A = [[0, 1, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1], [0, 0, -wf ** 2, -2 * zeta * wf]]
    B = [[0], [1 / J], [0], [0.02]]
    C = [[1, 0, 0, 0], [0, 0, 1, 0]]
    return _scenario(A, B, C, dt=0.01, t_final=5.0, x0=[1e-3, 0, 1e-3, 0], P0=[1e-8, 1e-8, 1e-6, 1e-4],
                     Q=[0, 1e-10, 0, 1e-6], R=[1e-10, 1e-8], Qc=[1e6, 1e6, 1e2, 1e2], Rc=[1e-4],
                     name="flexible-spacecraft")


def dc_motor_si():
    """A small DC servo in SI with an armature-current state: [angle rad, rate rad/s, current A]."""
    J, b, kt, L, Ra = 1e-5, 1e-6, 0.05, 1e-2, 1.0
    A = [[0, 1, 0], [0, -b / J, kt / J], [0, -kt / L, -Ra / L]]
    B = [[0], [0], [1 / L]]
    C = [[1, 0, 0], [0, 0, 1]]
    return _scenario(A, B, C, dt=1e-3, t_final=0.3, x0=[0.1, 0, 0], P0=[1e-6, 1e-2, 1e-4],
                     Q=[0, 1e2, 1e-2], R=[1e-10, 1e-4], Qc=[1e4, 1e-2, 1e-2], Rc=[10.0], name="dc-motor-si")


PLANTS = {"pneumatic": pneumatic_cylinder, "spacecraft": flexible_spacecraft, "dc_motor_si": dc_motor_si}


def matrices(cfg):
    """(A, B, C, Q, R, Qc, Rc) of a scenario dict as dense arrays (A, B, C as the core reads them)."""
    import snnctrl

    sc = snnctrl.Scenario(cfg)

    def dense(v, n):
        v = np.asarray(v, float)
        return v * np.eye(n) if v.ndim == 0 else np.diag(v) if v.ndim == 1 else v

    nx, nu, nz = sc.A.shape[0], sc.B.shape[1], sc.C.shape[0]
    return (sc.A, sc.B, sc.C, dense(cfg["noise"]["Q"], nx), dense(cfg["noise"]["R"], nz),
            dense(cfg["controller"]["Qc"], nx), dense(cfg["controller"]["Rc"], nu))

"""Continuous-time linear systems as objects (the paper's two presets included)."""

import numpy as np

from . import _core
from .api import lqr as _lqr


class LinearSystem:
    """A continuous-time LTI system ``x' = A x + B u``, ``z = C x``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        System matrix.
    B : array_like, shape (n, m)
        Input matrix; a flat list is one column (one row when n = 1).
    C : array_like, shape (p, n)
        Measurement matrix; a flat list is one row.

    Raises
    ------
    ValueError
        On shape mismatch or NaN/Inf.
    """

    def __init__(self, A, B, C):
        self.A, self.B, self.C = (np.asarray(m) for m in _core.linear_model(A, B, C))

    @property
    def nx(self):
        """Number of states."""
        return self.A.shape[0]

    def is_controllable(self):
        """Rank test of the controllability matrix (a bool)."""
        return bool(_core.is_controllable(self.A, self.B))

    def is_observable(self):
        """Rank test of the observability matrix (a bool)."""
        return bool(_core.is_observable(self.A, self.C))

    def is_stabilizable(self):
        """PBH test: every uncontrollable mode is strictly stable (a bool)."""
        return bool(_core.is_stabilizable(self.A, self.B))

    def zoh(self, dt):
        """Exact zero-order-hold discretisation.

        Parameters
        ----------
        dt : float
            Step (s), > 0.

        Returns
        -------
        Ad, Bd : numpy.ndarray
        """
        Ad, Bd = _core.zoh(self.A, self.B, float(dt))
        return np.asarray(Ad), np.asarray(Bd)

    def process_noise_covariance(self, Q, dt):
        """Covariance over ``dt`` of white process noise of spectral density ``Q``.

        Parameters
        ----------
        Q : array_like, shape (n, n)
            Spectral density.
        dt : float
            Step (s).

        Returns
        -------
        numpy.ndarray
        """
        return np.asarray(_core.process_noise_covariance(self.A, _core.square_matrix(Q, "Q", self.nx), float(dt)))

    def lqr(self, Q, R):
        """LQR gain, Riccati solution and closed-loop eigenvalues (see :func:`snnctrl.lqr`).

        Parameters
        ----------
        Q : array_like
            State weight.
        R : array_like
            Input weight.

        Returns
        -------
        K, S, E : numpy.ndarray
        """
        return _lqr(self.A, self.B, Q, R)

    def __repr__(self):
        return f"LinearSystem(nx={self.nx}, nu={self.B.shape[1]}, nz={self.C.shape[0]})"


def double_integrator():
    """The workbench of case study 1 (Eq. 27 corrected).

    Returns
    -------
    LinearSystem
    """
    return LinearSystem(*_core.double_integrator())


def clohessy_wiltshire(mu=398600.0, orbit_radius=6771.0, variant="corrected"):
    """The rendezvous of case study 2, state ``[x y z vx vy vz]``, positions measured.

    Parameters
    ----------
    mu : float
        Gravitational parameter (km^3/s^2).
    orbit_radius : float
        Target orbit radius (km).
    variant : {"corrected", "paper-code"}
        ``"paper-code"`` reproduces the published matrix (theory.md section 1).

    Returns
    -------
    LinearSystem
    """
    return LinearSystem(*_core.clohessy_wiltshire(float(mu), float(orbit_radius), variant))


def mean_motion(mu=398600.0, orbit_radius=6771.0):
    """Mean motion ``n = sqrt(mu / Ro^3)`` (rad/s).

    Parameters
    ----------
    mu : float
        Gravitational parameter (km^3/s^2).
    orbit_radius : float
        Orbit radius (km).

    Returns
    -------
    float
    """
    return float(_core.mean_motion(float(mu), float(orbit_radius)))

"""The actuators' lag in the design rules' sampled loops: a DC motor's
current-mode drive with an armature inductance L (drake_flex.systems.motor)
brings the torque to the law's command through the current's first-order
lag,

    L di/dt = V - R i - Ke G qdot,   V = R i_cmd + Ke G qdot
    =>  tau' = (tau_cmd - tau) / T,  T = L / R,

exact while the voltage stays within its limit (friction aside, which
only damps). A joint with T = 0 takes its torque at once.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from drake_flex.base.errors import excerpt


def check_lag(lag: Sequence[float] | None, n: int) -> np.ndarray | None:
    """``lag`` as n time constants [s] >= 0 (one for all, or one per
    joint); None when every one is 0 (ideal torque)."""
    if lag is None:
        return None
    T = np.broadcast_to(np.asarray(lag, float), (n,)).copy() \
        if np.size(lag) in (1, n) else None
    if T is None or not np.all(np.isfinite(T)) or np.any(T < 0.0):
        raise ValueError(f"actuator_lag must be one time constant >= 0 [s] "
                         f"or {n} of them, got "
                         f"{excerpt(np.ravel(lag).tolist())}")
    return T if np.any(T > 0.0) else None


def behind_actuators(A: np.ndarray, Bu: np.ndarray,
                     lag: np.ndarray | None):
    """(A, B, m) of the arm x' = A x + Bu tau driven through the lag
    (module doc) of each joint with T > 0: the state [x, tau of those m
    joints], the input the law's torque command."""
    if lag is None:
        return A, Bu, 0
    slow = np.flatnonzero(lag > 0.0)
    nx, m = A.shape[0], slow.size
    A_lag = np.zeros((nx + m, nx + m))
    A_lag[:nx, :nx], A_lag[:nx, nx:] = A, Bu[:, slow]
    A_lag[nx:, nx:] = -np.diag(1.0 / lag[slow])
    B_lag = np.zeros((nx + m, Bu.shape[1]))
    B_lag[:nx] = Bu
    B_lag[:nx, slow] = 0.0
    B_lag[nx + np.arange(m), slow] = 1.0 / lag[slow]
    return A_lag, B_lag, m


def place(M: np.ndarray, G: np.ndarray, Phi: np.ndarray, Gp: np.ndarray,
          nx: int, m: int) -> None:
    """Put the discretised arm (Phi, Gp: its state [x, lag states]) into a
    loop's map M, G whose first nx states are x and last m the lag's."""
    N = M.shape[0]
    a = np.r_[0:nx, N - m:N]
    M[np.ix_(a, a)] = Phi
    G[a] = Gp


__all__ = ["behind_actuators", "check_lag", "place"]

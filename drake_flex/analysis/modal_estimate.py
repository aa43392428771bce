"""The link's first mode estimated from a record alone: no beam, motor or
geometry, only that the deflection alpha answers the hub angle theta as
one lightly damped mode does,

    alpha(s) / theta(s) = (b2 s^2 + b1 s + b0) / (s^2 + 2 zeta w s + w^2),

fitted by output error (the transfer replayed from the measured theta,
held first-order between samples, against the measured alpha). For given
(w, zeta) the replay is linear in b, so b comes from a linear least
squares (variable projection): a grid over w and zeta finds the basin,
scipy's ``least_squares`` refines it. A reference a model's identified
frequency is checked against.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_flex.analysis.replay_fit import fit_percent, linear_replay


@dataclasses.dataclass(frozen=True)
class ModeEstimate:
    """The fitted mode: ``frequency`` [Hz], ``damping`` (zeta), the
    numerator ``b`` (b2, b1, b0) and the fit [%] of alpha."""

    frequency: float
    damping: float
    b: tuple
    fit: float


def _responses(t: np.ndarray, theta: np.ndarray, w: float,
               zeta: float) -> np.ndarray:
    """Rows: s^2, s and 1 over s^2 + 2 zeta w s + w^2, replayed from
    theta (controllable form: x = [z, z'], z'' = theta - 2 zeta w z' -
    w^2 z; s^k z is read from x and theta)."""
    A = np.array([[0.0, 1.0], [-w * w, -2.0 * zeta * w]])
    B = np.array([[0.0], [1.0]])
    C = np.array([[-w * w, -2.0 * zeta * w], [0.0, 1.0], [1.0, 0.0]])
    y = linear_replay(A, B, C, t, theta[None, :], hold="foh")
    y[0] += theta  # s^2 z = theta - 2 zeta w z' - w^2 z
    return y


def _projected(t, theta, alpha, w, zeta):
    Y = _responses(t, theta, w, zeta)
    b, *_ = np.linalg.lstsq(Y.T, alpha, rcond=None)
    return b, Y.T @ b


def first_mode(t: np.ndarray, theta: np.ndarray, alpha: np.ndarray,
               band=(0.5, 20.0)) -> ModeEstimate:
    """The mode of the module doc fitted to a record (t evenly spaced;
    the mode's frequency sought within ``band`` [Hz])."""
    from scipy.optimize import least_squares

    t = np.asarray(t, float) - float(t[0])
    theta, alpha = np.asarray(theta, float), np.asarray(alpha, float)

    def residual(p):
        return _projected(t, theta, alpha, p[0], p[1])[1] - alpha

    grid = [(2 * np.pi * f, z)
            for f in np.geomspace(band[0], band[1], 60)
            for z in (0.005, 0.02, 0.08)]
    start = min(grid, key=lambda p: float(np.sum(residual(p)**2)))
    lo, hi = 2 * np.pi * band[0], 2 * np.pi * band[1]
    found = least_squares(residual, start, bounds=([lo, 1e-4], [hi, 1.0]),
                          x_scale=[start[0], 0.01])
    w, zeta = found.x
    b, model = _projected(t, theta, alpha, w, zeta)
    return ModeEstimate(float(w / (2 * np.pi)), float(zeta),
                        tuple(float(v) for v in b), fit_percent(alpha, model))


__all__ = ["ModeEstimate", "first_mode"]

"""A model replayed against a measured record: the fit of each signal
(fit = 100 (1 - |y - y_model| / |y - mean(y)|), the system-identification
convention: 100 is exact, 0 no better than the record's mean) over chosen
windows, for a run of the package and for a linear state-space model
replayed from the same input (zero-order hold at the record's samples).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

from drake_flex.models.sensing import gauge_angle_matrix, tip_angle_matrix


def fit_percent(measured: np.ndarray, model: np.ndarray) -> float:
    """100 (1 - |y - y_model| / |y - mean(y)|) (module doc)."""
    measured, model = np.asarray(measured, float), np.asarray(model, float)
    spread = np.linalg.norm(measured - measured.mean())
    if spread == 0.0:
        raise ValueError("a constant signal has no fit")
    return float(100.0 * (1.0 - np.linalg.norm(measured - model) / spread))


def window_fits(t: np.ndarray, measured: dict, model: dict,
                windows: dict) -> dict:
    """{window: {signal: fit}} over each window (t0, t1) of ``windows``."""
    out = {}
    for name, (t0, t1) in windows.items():
        inside = (t >= t0) & (t <= t1)
        out[name] = {key: fit_percent(measured[key][inside],
                                      model[key][inside])
                     for key in measured}
    return out


def linear_replay(A, B, C, t: np.ndarray, u: np.ndarray,
                  hold: str = "zoh") -> np.ndarray:
    """y = C x of x' = A x + B u from rest, u held at each sample t_k over
    [t_k, t_k+1) (t evenly spaced; ``hold`` zoh: u_k, foh: the line from
    u_k to u_k+1), y at the samples (rows: outputs); exact for an input
    so held."""
    A, B, C = (np.atleast_2d(np.asarray(m, float)) for m in (A, B, C))
    B = B.reshape(A.shape[0], -1)
    h = float(t[1] - t[0])
    if not np.allclose(np.diff(t), h, rtol=1e-6):
        raise ValueError("linear_replay needs evenly spaced samples")
    n, m = A.shape[0], B.shape[1]
    # over a sample, [x, u, du]' = [A x + B u, du / h, 0]
    block = np.zeros((n + 2 * m,) * 2)
    block[:n, :n], block[:n, n:n + m] = A * h, B * h
    block[n:n + m, n + m:] = np.eye(m)
    E = expm(block)
    Phi, Gamma, Gamma1 = E[:n, :n], E[:n, n:n + m], E[:n, n + m:]
    u = np.atleast_2d(np.asarray(u, float))
    du = np.zeros_like(u)
    if hold == "foh":
        du[:, :-1] = np.diff(u, axis=1)
    elif hold != "zoh":
        raise ValueError(f"linear_replay holds zoh or foh, got {hold!r:.20}")
    x = np.zeros(n)
    out = np.empty((C.shape[0], t.size))
    for k in range(t.size):
        out[:, k] = C @ x
        x = Phi @ x + Gamma @ u[:, k] + Gamma1 @ du[:, k]
    return out


def arm_signals(result, t: np.ndarray) -> dict:
    """A one-link run's hub angle ``theta`` and its deflection ``alpha
    (gauge)`` (the root gauge read as an angle) and ``alpha (tip)`` (w(l)
    / l), at the times ``t`` (linear interpolation of the log)."""
    model = result.built.plant.model
    ts, x = result.signals["state"]
    rows = {"theta": np.eye(x.shape[0])[0],
            "alpha (gauge)": gauge_angle_matrix(model)[0],
            "alpha (tip)": tip_angle_matrix(model)[0]}
    return {k: np.interp(t, ts, row @ x) for k, row in rows.items()}


__all__ = ["arm_signals", "fit_percent", "linear_replay", "window_fits"]

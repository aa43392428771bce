"""What a lab arm's sensors read, as numbers (SI units): an incremental
encoder at each joint and a strain gauge at the root of each flexible
link.

Encoders: the joint angle quantised to the encoder's resolution
Delta = 2 pi / counts (counts per revolution after decoding), read as the
nearest count, q_m = Delta round(q / Delta): an error uniform on
[-Delta/2, Delta/2], of standard deviation Delta / sqrt(12).

Strain gauges: the bending strain at the root's surface,
eps = (h / 2) w''(0) = (h / 2) Phi''(0)^T delta / l^2 (h the link's
thickness, Phi the link's mode shapes in x / l), plus white noise of
standard deviation ``strain_std`` drawn at every sample.

``sensor_matrix`` is C_m of m = C_m x on x = [q, v] (before
quantisation and noise); ``measurement_std`` the standard deviation per
row that an estimator takes as its noise.

A lab's root gauge is read as a deflection angle: its strain times the
factor that makes it the tip's angle from the hub's line, w(l) / l, in
the first mode, c = Phi_1(1) / (l (h / 2) Phi_1''(0) / l^2)
(``gauge_angle_matrix``). It reads w(l) / l exactly while the link bends
in its first mode only; a higher mode, whose curvature at the root is
larger for the same tip angle, reads larger.
"""

from __future__ import annotations

import math

import numpy as np


def encoder_resolution(counts: int) -> float:
    """Delta = 2 pi / counts [rad]; 0 for an unquantised reading."""
    return 0.0 if counts == 0 else 2.0 * math.pi / counts


def quantise(q: np.ndarray, resolution: float) -> np.ndarray:
    """q read as the nearest multiple of ``resolution`` (0: q itself)."""
    q = np.asarray(q, float)
    if resolution == 0.0:
        return q
    return resolution * np.round(q / resolution)


def sensor_matrix(model) -> np.ndarray:
    """C_m: the joint angles, then the strain at each flexible link's root
    (upper surface) for the state [q, v] of ``model``."""
    n, nq = model.n_u, model.n_q
    links = getattr(model, "flexible_links", []) if nq > n else []
    C = np.zeros((n + len(links), 2 * nq))
    C[:n, :n] = np.eye(n)
    if not links:
        return C
    for row, ((_, link, cols), beam) in enumerate(
            zip(links, model.link_beams(), strict=True), start=n):
        C[row, n + cols.start:n + cols.stop] = 0.5 * beam.thickness \
            * link.shapes.ddphi(np.zeros(1))[:, 0] / link.length**2
    return C


def gauge_angle_matrix(model) -> np.ndarray:
    """Rows of each flexible link's root gauge read as its deflection
    angle (module doc), on the state [q, v] of ``model``."""
    n = model.n_u
    C = sensor_matrix(model)[n:]
    for row, (_, link, cols) in enumerate(model.flexible_links):
        first = n + cols.start
        tip = link.shapes.phi(np.ones(1))[0, 0] / link.length
        C[row] *= tip / C[row, first]
    return C


def tip_angle_matrix(model) -> np.ndarray:
    """Rows of w(l) / l of each flexible link on [q, v] (the mode shapes
    at the tip)."""
    n, nq = model.n_u, model.n_q
    links = model.flexible_links
    C = np.zeros((len(links), 2 * nq))
    for row, (_, link, cols) in enumerate(links):
        C[row, n + cols.start:n + cols.stop] = link.shapes.phi(
            np.ones(1))[:, 0] / link.length
    return C


def measurement_std(model, counts: int, strain_std: float,
                    floor: float = 1e-9) -> np.ndarray:
    """Per row of ``sensor_matrix(model)``: the encoders' quantisation
    error Delta / sqrt(12), the gauges' ``strain_std`` (each at least
    ``floor``, so an exact sensor keeps an estimator regular)."""
    n = model.n_u
    gauges = sensor_matrix(model).shape[0] - n
    std = np.concatenate([
        np.full(n, encoder_resolution(counts) / math.sqrt(12.0)),
        np.full(gauges, float(strain_std))])
    return np.maximum(std, floor)

"""Input shapers (Singer and Seering 1990; Singhose, Seering and Singer
1994): a sequence of impulses A_i at t_i, sum A_i = 1, that convolved with
a command leaves no residual vibration of a mode (omega_n, zeta).

With omega_d = omega_n sqrt(1 - zeta^2) and K = exp(-zeta pi /
sqrt(1 - zeta^2)):

- ZV:  A = [1, K] / (1 + K), t = [0, pi / omega_d];
- ZVD: A = [1, 2K, K^2] / (1 + K)^2, t = [0, 1, 2] pi / omega_d;
- EI (extra-insensitive, tolerance V at the design frequency):
  A = [(1 + V)/4, (1 - V)/2, (1 + V)/4], t = [0, 1, 2] pi / omega_d
  (the undamped design; the amplitudes keep their sum).

The residual vibration of a mode (omega, zeta) after the last impulse, as
a fraction of an unshaped step's (Singer and Seering's V):

    V = exp(-zeta omega t_N) sqrt(C^2 + S^2),
    C = sum A_i exp(zeta omega t_i) cos(omega_d t_i),  S likewise with sin.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

KINDS = ("none", "zv", "zvd", "ei")


@dataclasses.dataclass(frozen=True)
class Shaper:
    """Impulses ``amplitudes`` (sum 1) at ``times`` [s] (the first 0)."""

    amplitudes: tuple[float, ...]
    times: tuple[float, ...]

    @property
    def duration(self) -> float:
        """The time of the last impulse [s]: what the shaper delays."""
        return self.times[-1]


def design(kind: str, omega: float, zeta: float = 0.0,
           tolerance: float = 0.05) -> Shaper:
    """The ``kind`` shaper (zv, zvd or ei) for the mode (omega [rad/s],
    zeta); ``none`` is the single unit impulse."""
    if kind not in KINDS:
        raise ValueError(f"shaper kind must be one of {', '.join(KINDS)}, "
                         f"got {kind!r}")
    if kind == "none":
        return Shaper((1.0,), (0.0,))
    if not (omega > 0.0 and math.isfinite(omega)):
        raise ValueError(f"shaper frequency must be > 0, got {omega!r}")
    if not 0.0 <= zeta < 1.0:
        raise ValueError(f"shaper damping must be in [0, 1), got {zeta!r}")
    root = math.sqrt(1.0 - zeta * zeta)
    half = math.pi / (omega * root)  # half the damped period
    K = math.exp(-zeta * math.pi / root)
    if kind == "zv":
        return Shaper((1.0 / (1.0 + K), K / (1.0 + K)), (0.0, half))
    times = (0.0, half, 2.0 * half)
    if kind == "zvd":
        s = (1.0 + K) ** 2
        return Shaper((1.0 / s, 2.0 * K / s, K * K / s), times)
    V = tolerance
    return Shaper(((1.0 + V) / 4.0, (1.0 - V) / 2.0, (1.0 + V) / 4.0), times)


def residual_vibration(shaper: Shaper, omega, zeta: float = 0.0):
    """Singer and Seering's V of ``shaper`` for modes ``omega`` [rad/s]
    (a number or an array) of damping ``zeta``."""
    omega = np.asarray(omega, float)
    wd = omega * math.sqrt(1.0 - zeta * zeta)
    A, t = np.asarray(shaper.amplitudes), np.asarray(shaper.times)
    decay = np.exp(zeta * np.multiply.outer(omega, t))
    C = (A * decay * np.cos(np.multiply.outer(wd, t))).sum(axis=-1)
    S = (A * decay * np.sin(np.multiply.outer(wd, t))).sum(axis=-1)
    return np.exp(-zeta * omega * t[-1]) * np.hypot(C, S)

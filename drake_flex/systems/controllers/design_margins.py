"""Gain and phase margins of a sampled-data loop, loop at a time at each
actuator input, from its one-period map (design_sampled.SampledLoop).

A loop broken at actuator input j, with the others closed, has the
return ratio L_j(z) (the loop closes as 1 + L_j = 0). Its gain margin is
the smallest factor (up or down, in dB) that brings L_j through -1 along
the negative real axis, its phase margin the smallest rotation that takes
a crossing of |L_j| = 1 to -1: the classical margins, read from
L_j(e^(j omega h)) on a grid up to the Nyquist frequency pi / h that
holds every pole's own frequency and its half-power neighbours (a mode
with 0.5% damping rises and falls within 1% of its frequency).
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg

if TYPE_CHECKING:
    from drake_flex.systems.controllers.design_sampled import SampledLoop


@dataclasses.dataclass
class Margins:
    """Per actuator input: gain margin [dB] (inf when the phase never
    crosses -180 degrees), phase margin [deg] (inf without a crossing of
    unit gain) and the peak of |1 / (1 + L_j)|."""

    gain_db: np.ndarray
    phase_deg: np.ndarray
    peak_sensitivity: np.ndarray

    def meets(self, gain_db: float, phase_deg: float) -> bool:
        return bool(np.all(self.gain_db >= gain_db)
                    and np.all(self.phase_deg >= phase_deg))


def frequency_grid(loop: SampledLoop, points: int = 4000) -> np.ndarray:
    """omega [rad/s] from 1e-3 to pi / h: a logarithmic grid with every
    pole's frequency and its half-power neighbours (module doc)."""
    h = loop.period
    top = math.pi / h
    grid = [np.geomspace(1e-3, top, points)]
    for M in (loop.M_open, loop.M):
        lam = np.linalg.eigvals(M)
        lam = lam[np.abs(lam) > 1e-12]
        s = np.log(lam) / h  # the continuous pole of each discrete one
        w = np.abs(s.imag)
        zeta = -s.real / np.maximum(np.abs(s), 1e-300)
        for f in (-2, -1, -0.5, 0, 0.5, 1, 2):
            grid.append(w * (1.0 + f * np.clip(zeta, 1e-5, 0.5)))
    omega = np.concatenate(grid)
    return np.unique(omega[(omega > 0) & (omega < top)])


def _opened(loop: SampledLoop, j: int):
    """(M_j, g, h) of the loop with input j open and the others closed:
    x+ = M_j x + g u_j, the law's u_j = h x."""
    n = loop.H.shape[0]
    E = np.eye(n)
    E[j, j] = 0.0
    return loop.M_open + loop.G @ E @ loop.H, loop.G[:, j], loop.H[j]


def return_ratio(loop: SampledLoop, j: int,
                 omega: np.ndarray) -> np.ndarray:
    """L_j(e^(j omega h)) = -h (zI - M_j)^-1 g: input j open, the others
    closed. M_j = U T U^H (complex Schur form, once), then for every z
    at once the triangular system (zI - T) x = U^H g by back-substitution,
    backward stable at each z, defective poles (an open joint's double
    pole at z = 1) included."""
    M, g, hrow = _opened(loop, j)
    T, U = scipy.linalg.schur(M, output="complex")
    b, c = U.conj().T @ g, hrow @ U
    z = np.exp(1j * omega * loop.period)
    x = np.zeros((z.size, T.shape[0]), complex)
    for i in range(T.shape[0] - 1, -1, -1):
        x[:, i] = (b[i] + x[:, i + 1:] @ T[i, i + 1:]) / (z - T[i, i])
    return -(x @ c)


def solved_return_ratio(loop: SampledLoop, j: int,
                        omega: np.ndarray) -> np.ndarray:
    """return_ratio by a dense linear solve at each frequency (the
    reference it is checked and measured against)."""
    M, g, hrow = _opened(loop, j)
    z = np.exp(1j * omega * loop.period)
    eye = np.eye(M.shape[0])
    out = np.empty(z.size, complex)
    for k in range(0, z.size, 256):  # (zI - M) x = g, a block at a time
        zs = z[k:k + 256]
        x = np.linalg.solve(zs[:, None, None] * eye - M, g)
        out[k:k + 256] = -(x @ hrow)
    return out


def _crossings(values: np.ndarray) -> np.ndarray:
    """Indices i where ``values`` changes sign between i and i + 1."""
    return np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)


def channel_margins(L: np.ndarray) -> tuple[float, float, float]:
    """(gain margin dB, phase margin deg, peak sensitivity) of a return
    ratio sampled on a grid (linear interpolation between samples)."""
    gm = math.inf
    for i in _crossings(L.imag):
        t = L.imag[i] / (L.imag[i] - L.imag[i + 1])
        re = L.real[i] + t * (L.real[i + 1] - L.real[i])
        if re < 0.0:
            gm = min(gm, abs(20.0 * math.log10(1.0 / -re)))
    pm = math.inf
    for i in _crossings(np.abs(L) - 1.0):
        a, b = np.abs(L[i]) - 1.0, np.abs(L[i + 1]) - 1.0
        t = a / (a - b)
        point = L[i] + t * (L[i + 1] - L[i])
        pm = min(pm, 180.0 - abs(math.degrees(np.angle(point))))
    peak = float(np.max(np.abs(1.0 / (1.0 + L))))
    return gm, pm, peak


def margins(loop: SampledLoop, omega: np.ndarray | None = None) -> Margins:
    """Loop-at-a-time margins at every actuator input (module doc)."""
    omega = frequency_grid(loop) if omega is None else omega
    n = loop.H.shape[0]
    rows = [channel_margins(return_ratio(loop, j, omega)) for j in range(n)]
    gm, pm, peak = (np.array(col) for col in zip(*rows, strict=True))
    return Margins(gm, pm, peak)


__all__ = ["Margins", "channel_margins", "frequency_grid", "margins",
           "return_ratio", "solved_return_ratio"]

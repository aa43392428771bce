"""How far the slow motion trails the reference model behind the fast
loop's lag (drake_flex.systems.controllers.design).

Below the fast loop's bandwidth the law leaves e_F = F - ydd ~ tau_f
yddd, tau_f = mu D1 / K1, so ydd + tau_f yddd = F and the output is the
reference model's y_m seen through 1 / (tau_f s + 1): y - y_m ~ -tau_f
y_m'. Once y_m has settled (2%, at t_s) the deviation still left is about
tau_f |y_m'(t_s)| per radian of step. For a given damping xi, t_s scales
with Td and y_m'(t_s) with 1 / Td, so a reference model with

    Td >= Td tau_f |y_m'(t_s)| / tolerance

is followed within ``tolerance`` after it settles: the fastest the law
realises at that lag. A design at a sample period needs
a slower fast loop than the continuous rule's (design_sampled), which is
where this lag matters.

The first-order picture misses what the beam, the channels' coupling and
the filter's own dynamics add (on the geared flex2 with its filter the
run trails twice as far as tau_f |y_m'(t_s)|). ``loop_deviation`` gives
the deviation itself: the sampled loop linearised at the target, started
at rest 1 rad from it in every joint (the step response in error
coordinates), against the reference model's.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm

TRACKING_TOLERANCE = 1.0e-3  # |y - y_m| after settling [rad per rad]
SETTLING_BAND = 0.02


EVERY = 1.0e-3  # the deviation is read on a grid no finer than this [s]


def loop_deviation(M: np.ndarray, h: float, y_rows: np.ndarray,
                   filter_rows: np.ndarray | None, Td: float,
                   xi: float) -> float:
    """max |y - y_m| per rad after y_m settles (2%), up to 1.5 times its
    settling time, of the one-period map ``M`` (design_sampled.SampledLoop
    .M) started 1 rad from the target at rest: the joints at -1 (the
    first rows of the state; y = ``y_rows`` x), the law at rest and its
    filter, if any (``filter_rows``: the state's entries of y_hat), at the
    output it starts from. Read every ``EVERY`` s or every period when
    longer (M to that power per reading)."""
    n = y_rows.shape[0]
    x = np.zeros(M.shape[0])
    x[:n] = -1.0
    if filter_rows is not None:
        x[filter_rows] = -1.0
    stride = max(1, int(round(EVERY / h)))
    M, h = np.linalg.matrix_power(M, stride), h * stride
    A = np.array([[0.0, 1.0], [-1.0 / Td**2, -2.0 * xi / Td]])
    step = expm(A * h)
    steps = int(math.ceil(40.0 * Td / min(xi, 1.0) / h))
    y_m, m = np.empty(steps), np.array([-1.0, 0.0])
    for k in range(steps):  # y_m - r
        y_m[k] = m[0]
        m = step @ m
    outside = np.flatnonzero(np.abs(y_m) > SETTLING_BAND)
    settled = outside[-1] + 1 if outside.size else 0
    worst = 0.0
    for k in range(min(int(1.5 * settled) + 1, steps)):
        if k >= settled:
            worst = max(worst, float(np.max(np.abs(y_rows @ x - y_m[k]))))
        x = M @ x
    return worst


def lag_report(tau_f: float, Td: float, left: float,
               tolerance: float = TRACKING_TOLERANCE) -> str | None:
    """One line when the deviation ``left`` after settling (per rad of
    step, ``loop_deviation``) is more than ``tolerance``, with the fastest
    Td that would keep it within (Td in proportion to the deviation, as
    the module doc's first-order picture has it); None otherwise."""
    if left <= tolerance:
        return None
    return (f"the fast loop lags the reference model by "
            f"{tau_f:.3g} s: after settling y trails it by about "
            f"{left:.2g} rad per rad of step; Td >= "
            f"{Td * left / tolerance:.3g} s keeps that "
            f"within {tolerance:g}")

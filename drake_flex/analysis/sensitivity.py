"""The closed loop's sensitivity at the plant's input, and its margins,
for any scenario's law: the loop is broken at the plant's input
(``build_diagram(..., loop_input=True)``) and linearised by Drake about
the step's final equilibrium.

With u_p = u_c + d at the plant's input and L the loop gain seen there,
the transfer from d to u_p is the input sensitivity S = (I + L)^-1 and
T = I - S. Entry j of the diagonal, with every other loop closed, is
1 / (1 + L_j), L_j the loop gain with only channel j broken (loop at a
time), so L_j = 1 / S_jj - 1 gives that channel's classical margins
(python-control's ``stability_margins`` on its frequency response).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_flex.analysis.closed_loop import linearize_closed_loop


@dataclasses.dataclass
class Sensitivity:
    """S(j omega) (len(omega), n, n) at the plant's input, T = I - S, and
    each channel's loop-at-a-time margins: gain margin (a factor, inf when
    the phase never crosses -180 degrees), phase margin [deg], and the
    peak |S_jj| (Ms; 1/Ms is the distance of L_j from -1)."""

    omega: np.ndarray
    S: np.ndarray
    gain_margin: np.ndarray
    phase_margin: np.ndarray
    peak: np.ndarray

    @property
    def T(self) -> np.ndarray:
        return np.eye(self.S.shape[1])[None] - self.S


def input_sensitivity(scenario, omega: np.ndarray) -> Sensitivity:
    """The input sensitivity of ``scenario``'s closed loop about its
    step's final equilibrium, at the frequencies ``omega`` [rad/s]."""
    import control

    linear, _ = linearize_closed_loop(scenario, "final", loop_input=True)
    system = control.ss(linear.A(), linear.B(), linear.C(), linear.D())
    response = control.frequency_response(system, omega, squeeze=False)
    S = np.moveaxis(np.asarray(response.complex), -1, 0)
    n = S.shape[1]
    gm, pm, peak = np.empty(n), np.empty(n), np.empty(n)
    for j in range(n):
        L = control.frd(1.0 / S[:, j, j] - 1.0, omega)
        margins = control.stability_margins(L)
        gm[j], pm[j] = margins[0], margins[1]
        peak[j] = np.max(np.abs(S[:, j, j]))
    return Sensitivity(omega, S, gm, pm, peak)

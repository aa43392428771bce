"""How well a shaper cancels the mode it was designed for, measured on
the closed loop: the amplitude of the loop's first flexible mode (its
modal coordinate, from the left eigenvector of Drake's linearisation
about the target) after the shaped step, against the unshaped step's at
the same time; and the robustness curve, that ratio against the error of
the design frequency, beside Singer and Seering's formula."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from drake_flex.analysis.closed_loop import linearize_closed_loop
from drake_flex.analysis.shaper_mode import first_flexible_pole, unshaped
from drake_flex.models.shaping import design, residual_vibration
from drake_flex.scenario.overrides import set_value


@dataclasses.dataclass
class ModalProbe:
    """The scenario's first flexible mode (omega [rad/s], zeta) and the
    modal amplitude of a run's state at time ``at`` [s]; ``scenario`` is
    unshaped (``amplitude`` sets the shaper of each run)."""

    scenario: object
    omega: float
    zeta: float
    left: np.ndarray
    x_final: np.ndarray
    at: float

    def amplitude(self, kind: str = "none",
                  frequency: float | None = None) -> float:
        """The mode's amplitude after the step shaped by ``kind`` designed
        for ``frequency`` (default the mode's own) and the mode's zeta."""
        from drake_flex.run import run

        s = self.scenario
        if kind != "none":
            for key, value in {
                    "reference.shaper.kind": kind,
                    "reference.shaper.frequency": frequency or self.omega,
                    "reference.shaper.damping": self.zeta}.items():
                s = set_value(s, key, value)
        t, x = run(s).signals["state"]
        state = x[:, np.searchsorted(t, self.at)]
        return float(abs(self.left @ (state - self.x_final)))


def modal_probe(scenario, at: float = 0.3) -> ModalProbe:
    """The probe of ``scenario`` (a step; its loop's state is the plant's:
    a law without states of its own, such as PD)."""
    plain = unshaped(scenario)
    linear, built = linearize_closed_loop(plain)
    pole = first_flexible_pole(linear, built.plant.model)
    omega, zeta = abs(pole), -pole.real / abs(pole)
    lam, vectors = np.linalg.eig(linear.A())
    left = np.linalg.inv(vectors)[np.argmin(np.abs(lam - pole))]
    if lam.size != 2 * built.plant.model.n_q:
        raise ValueError("the modal probe reads the plant's state: the "
                         "law must have no state of its own (pd)")
    x_final = np.zeros(lam.size)
    n = built.plant.model.n_u
    x_final[:n] = np.asarray(scenario.reference.target, float)[:n]
    return ModalProbe(plain, omega, zeta, left, x_final, at)


def same_time_ratio(kind: str, frequency: float, omega: float,
                    zeta: float) -> float:
    """Singer and Seering's V of the ``kind`` shaper designed for
    ``frequency``, on the mode (omega, zeta), as the ratio to the unshaped
    response at the same time after the last impulse (x exp(zeta omega
    t_N)): what the probe measures."""
    shaper = design(kind, frequency, zeta)
    return float(residual_vibration(shaper, omega, zeta)
                 * math.exp(zeta * omega * shaper.duration))


ERRORS = (-0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3)


def robustness(probe: ModalProbe, kinds=("zv", "zvd", "ei"),
               errors=ERRORS) -> dict:
    """For each shaper: the ratio measured on the loop and the formula's
    at each design-frequency error e (design = omega / (1 + e))."""
    unshaped = probe.amplitude()
    out = {}
    for kind in kinds:
        measured, formula = [], []
        for e in errors:
            frequency = probe.omega / (1.0 + e)
            measured.append(probe.amplitude(kind, frequency) / unshaped)
            formula.append(same_time_ratio(kind, frequency, probe.omega,
                                           probe.zeta))
        out[kind] = {"errors": np.asarray(errors).tolist(),
                     "measured": measured, "formula": formula}
    return out

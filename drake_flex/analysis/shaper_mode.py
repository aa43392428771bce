"""The mode an input shaper is designed for by default: the closed loop's
first flexible mode, from Drake's linearisation of the scenario's loop
(without the shaper) about its target."""

from __future__ import annotations

import dataclasses

import numpy as np


def first_flexible_pole(linear, model) -> complex:
    """The pole (upper half-plane) of the linearised closed loop
    ``linear`` nearest ``model``'s first hub-free natural frequency."""
    from drake_flex.analysis.linear import modes

    if model.n_q == model.n_u:
        raise ValueError("reference.shaper needs a flexible arm's mode, or "
                         "its frequency and damping")
    omega_1 = modes(model).free[0]
    poles = np.linalg.eigvals(linear.A())
    pairs = poles[poles.imag > 1e-9]
    if pairs.size == 0:
        raise ValueError("the closed loop has no oscillatory mode to "
                         "shape; give reference.shaper.frequency")
    return complex(pairs[np.argmin(np.abs(np.abs(pairs) - omega_1))])


def unshaped(scenario):
    """``scenario`` with its shaper off."""
    reference = dataclasses.replace(
        scenario.reference,
        shaper=dataclasses.replace(scenario.reference.shaper, kind="none"))
    return dataclasses.replace(scenario, reference=reference)


def first_flexible_mode(scenario) -> tuple[float, float]:
    """(omega_n [rad/s], zeta) of the closed-loop pole pair nearest the
    arm's first hub-free natural frequency."""
    from drake_flex.analysis.closed_loop import linearize_closed_loop

    linear, built = linearize_closed_loop(unshaped(scenario), "final")
    pole = first_flexible_pole(linear, built.plant.model)
    return float(abs(pole)), float(-pole.real / abs(pole))

"""The mode an input shaper is designed for by default: the closed loop's
first flexible mode, from Drake's linearisation of the scenario's loop
(without the shaper) about its target (drake_flex.linearize, which the
diagram's own construction uses)."""

from __future__ import annotations

from drake_flex.diagram import build_diagram
from drake_flex.linearize import first_flexible_pole, unshaped
from drake_flex.scenario import Scenario

__all__ = ["first_flexible_mode", "first_flexible_pole", "unshaped"]


def first_flexible_mode(scenario: Scenario) -> tuple[float, float]:
    """(omega_n [rad/s], zeta) of the closed-loop pole pair nearest the
    arm's first hub-free natural frequency."""
    from drake_flex.linearize import flexible_mode_of

    plain = unshaped(scenario)
    return flexible_mode_of(build_diagram(plain), plain)

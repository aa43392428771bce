"""The text ``run_diagram.py --poles`` prints: a scenario's linearised
closed loop (drake_flex.analysis.closed_loop) and, for the dynamic
controller, the design it rests on (drake_flex.systems.controllers.design)."""

from __future__ import annotations

import numpy as np

from drake_flex.analysis.closed_loop import closed_loop_poles
from drake_flex.scenario import Scenario
from drake_flex.systems.controllers.design_loop import (
    is_flexible,
    refined,
    required_damping,
)


def _poles(p: np.ndarray) -> str:
    if p.size == 0:
        return "-"
    return ", ".join(f"{z.real:.4g}" if abs(z.imag) < 1e-9 * max(abs(z), 1)
                     else f"{z.real:.4g}{z.imag:+.4g}j" for z in p
                     if z.imag >= -1e-9 * max(abs(z), 1))


def design_lines(controller, plant_model) -> list[str]:
    """What the dynamic controller's design chose and why."""
    d = getattr(controller, "design", None)
    if d is None:
        return []
    acceleration = controller.acceleration
    source = (f"filter_mu = {d.filter_mu:.3g} s" if acceleration == "filter"
              else f"acceleration {acceleration}")
    lines = [
        f"design: K0 = {np.round(d.K0, 4).tolist()}, mu = "
        f"{d.mu:.4g}, D1 = {np.round(d.D1, 4).tolist()}, D0 = "
        f"{np.round(d.D0, 4).tolist()}, {source}, "
        f"lag tau_f = mu D1 / K1 = "
        f"{', '.join(f'{1e3 * x:.2f}' for x in d.tau_f)} ms",
        f"  eig(B K0): {np.round(d.lam, 2).tolist()} (design model), "
        f"{np.round(d.lam_refined, 2).tolist()} (12-mode model)",
    ]
    model = controller.model
    if model is not None and is_flexible(model):
        fine = refined(plant_model)
        need = required_damping(d, fine, acceleration=acceleration)
        have = plant_model.modal_damping_ratios()
        lines.append(
            f"  modal damping this design needs on the 12-mode plant: "
            f"{100 * need:.2f}%; the plant's: "
            f"{', '.join(f'{100 * z:.1f}' for z in have)}%")
    return lines


def format_poles(scenario: Scenario, about: str = "final") -> str:
    """The report: design, reference model, slow, fast, internal poles."""
    cl = closed_loop_poles(scenario, about)
    where = ("the final equilibrium" if about == "final"
             else "the initial state")
    lines = [f"{scenario.plant} + {scenario.law_label()}: closed loop "
             f"linearised about {where} (Drake), {cl.poles.size} states"]
    lines += design_lines(cl.built.controller, cl.built.plant.model)
    kind = scenario.law_kind()
    target = kind.target_name if kind.target_poles is not None else None
    if target:
        lines.append(f"{target} poles [1/s]: {_poles(cl.reference)}")
    lines += [
        f"slow poles: {_poles(cl.slow)}",
        f"fast poles: {_poles(cl.fast)}",
        f"internal poles: {_poles(cl.internal)}",
        f"stable: {'yes' if cl.stable else 'NO'} (largest real part "
        f"{np.max(cl.poles.real):.4g})" + (
            f"; slow characteristic polynomial within "
            f"{100 * cl.slow_polynomial_error():.2f}% of the {target}'s"
            if target else ""),
    ]
    return "\n".join(lines)

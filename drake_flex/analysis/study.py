"""The linear study of one arm that ``scripts/analyze.py`` prints and
draws: natural frequencies against the configuration and the payload,
the mode shapes, the transmission zeros over alpha and the alpha* they
give, the open-loop channels' frequency responses, and every shipped
law's input sensitivity with its margins (drake_flex.systems.linear,
drake_flex.analysis.sensitivity)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from drake_flex import kinds
from drake_flex.models.zero_dynamics import alpha_star
from drake_flex.systems.linear import (
    alpha_star_from_zeros,
    channel_response,
    linearize_plant,
    modes,
    output_matrix,
    zero_locus,
)

ALPHAS = np.linspace(0.0, 1.0, 101)
# rad/s: from well below the slow loops to above the fastest filter
OMEGA = np.logspace(-1, 6, 701)


def scenario_for(plant: str, law: str | None = None,
                 n_modes: int | None = None, payload: float | None = None):
    """The shipped defaults of ``plant`` under ``law`` (the arm's default
    law when None), with ``n_modes`` and the payload mass [kg] set."""
    from drake_flex.scenario import DEFAULT_LAW, Scenario
    from drake_flex.scenario.overrides import set_value

    scenario = Scenario.for_plant(plant, law or DEFAULT_LAW)
    if n_modes is not None:
        scenario = set_value(scenario, "n_modes", n_modes)
    if payload is not None:
        beam = scenario.plant_kind().payload_beam
        scenario = set_value(scenario, f"{plant}.{beam}.payload_mass",
                             payload)
    scenario.validate()
    return scenario


def _plant(plant: str, n_modes=None, payload=None):
    from drake_flex.diagram import make_plant

    return make_plant(scenario_for(plant, None, n_modes, payload))


def configurations(plant) -> list[np.ndarray]:
    """Joint configurations worth a row: the elbow's angle for a two-joint
    arm (the first joint does not change a horizontal arm's modes)."""
    n = plant.model.n_u
    if n == 1:
        return [np.zeros(1)]
    return [np.array([0.0, a]) for a in np.linspace(0.0, math.pi, 5)]


def frequency_table(plant_name: str, n_modes=None) -> list[dict]:
    """Rows: configuration, payload [kg], hub-free and hub-clamped
    frequencies [rad/s]."""
    nominal = _plant(plant_name, n_modes).model.payload[0]
    payloads = sorted({0.0, nominal, max(2.0 * nominal, 0.2)})
    rows = []
    for payload in payloads:
        plant = _plant(plant_name, n_modes, payload)
        for q in configurations(plant):
            m = modes(plant.model, q)
            rows.append({"q": q.tolist(), "payload_mass": payload,
                         "free": m.free.tolist(),
                         "clamped": m.clamped.tolist()})
    return rows


def sensitivities(plant_name: str, n_modes=None) -> dict:
    """Every law that runs on the arm: its input sensitivity's margins per
    channel, or why it could not be linearised."""
    from drake_flex.analysis.sensitivity import input_sensitivity

    out = {}
    for name, kind in kinds.laws().items():
        if not kind.supports(plant_name) or not kind.feedback:
            continue
        scenario = scenario_for(plant_name, name, n_modes)
        if hasattr(scenario.law_config(), "sensor_noise"):
            from drake_flex.scenario.overrides import set_value

            # linearised without its noise source (the same filter)
            scenario = set_value(scenario, f"{name}.sensor_noise", False)
        try:
            s = input_sensitivity(scenario, OMEGA)
        except ValueError as err:
            out[name] = {"refused": str(err).splitlines()[0]}
            continue
        out[name] = {"gain_margin": s.gain_margin.tolist(),
                     "phase_margin_deg": s.phase_margin.tolist(),
                     "peak_sensitivity": s.peak.tolist(),
                     "S": s.S, "T": s.T}
    return out


def study(plant_name: str, n_modes=None) -> dict:
    """Everything the analysis reports, as numbers (and the arrays its
    figures draw under the keys starting with an underscore)."""
    plant = _plant(plant_name, n_modes)
    model = plant.model
    lin = linearize_plant(plant)
    shapes = modes(model)
    locus = zero_locus(plant, ALPHAS)
    j = model.n_u - 1  # the flexible link's joint
    channels = {}
    for label, alpha in (("joint angle", 0.0), ("tip angle", 1.0),
                         (f"y_alpha (alpha = {model.alpha[-1]:g})",
                          float(model.alpha[-1]))):
        C = output_matrix(model, alpha)[j:j + 1]
        channels[label] = channel_response(
            _column(lin, j), C, OMEGA)[:, 0, 0]
    return {
        "plant": plant_name, "n_modes": model.n_modes,
        "alpha": float(model.alpha[-1]),
        "frequencies": frequency_table(plant_name, n_modes),
        # the zeros move every flexible link's alpha together: so does
        # the zero dynamics' alpha* beside them
        "alpha_star_zeros": alpha_star_from_zeros(plant),
        "alpha_star_zero_dynamics": alpha_star(model, damped=True,
                                               link=None),
        "alpha_star_per_link": per_link_alpha_star(model),
        "laws": sensitivities(plant_name, n_modes),
        "_modes": shapes, "_alphas": ALPHAS, "_locus": locus,
        "_omega": OMEGA, "_channels": channels, "_channel": j,
    }


def per_link_alpha_star(model) -> dict:
    """With several flexible links, alpha* of each one's output (the
    others at the arm's alpha; damped zero dynamics), by joint number from
    1; empty with one flexible link."""
    links = model.flexible_links
    if len(links) < 2:
        return {}
    return {str(j + 1): alpha_star(model, damped=True, link=j)
            for j, _, _ in links}


def _column(lin, j: int):
    """The linearisation with only input ``j`` (one torque's channel)."""
    return dataclasses.replace(lin, B=lin.B[:, j:j + 1])

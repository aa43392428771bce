"""The lab rotary flexible link (plant rotflex) against what is known of
it: its link clamped has the published first frequency (the beam's own
frequency equation, from the figures), the published linear model
replayed from the recorded voltage gives the fits its source states (a
check of our replay and fit), and the package's model on the published
figures, replayed open loop from the same voltage, follows the measured
servo angle better than that linear model and the deflection as well."""

import math

import numpy as np
import pytest

from drake_flex.analysis.replay_fit import (
    arm_signals,
    fit_percent,
    linear_replay,
)
from drake_flex.base.tables import load_table
from drake_flex.diagram import make_plant
from drake_flex.models.rotflex import (
    BETA1,
    CLAMPED_HZ,
    PUBLISHED_A,
    PUBLISHED_B,
)
from drake_flex.run import run
from drake_flex.scenario.catalog import load_named
from drake_flex.scenario.overrides import apply
from drake_flex.systems.controllers.design_loop import linear_plant


def record():
    scenario = load_named("rotflex_replay")
    table = load_table(scenario.input.path(),
                       ["voltage_V", "theta_rad", "alpha_rad"], "t_s")
    return scenario, table


def test_the_link_clamped_has_the_published_first_frequency():
    """The hub held (its inertia 1e6 kg m^2, no motor): the arm's first
    bending frequency is the clamped-free beam's, beta1^2 sqrt(EI / (rho
    A l^4)), which the figures put at 3 Hz; 3 modes converge to 1e-4."""
    scenario = apply(load_named("rotflex_replay"), {
        "rotflex.hub_inertia": 1e6, "actuators.kind": "ideal",
        "controller": "pd", "input.file": None})
    beam = scenario.plant_params().beam
    EI = beam.youngs_modulus * beam.width * beam.thickness**3 / 12.0
    rho_A = beam.density * beam.width * beam.thickness
    clamped = BETA1**2 * math.sqrt(EI / (rho_A * beam.length**4))
    assert clamped == pytest.approx(2.0 * math.pi * CLAMPED_HZ, rel=1e-9)
    model = make_plant(scenario).model
    A, _, _ = linear_plant(model, np.zeros(model.n_q))
    omega = np.sort(np.abs(np.linalg.eigvals(A).imag))
    first = omega[omega > 1.0][0]
    assert first == pytest.approx(clamped, rel=1e-4)


def test_the_published_linear_model_replays_as_its_source_says():
    """Its source: 78% on alpha and 35% on theta over the whole record."""
    _, table = record()
    y = linear_replay(PUBLISHED_A, PUBLISHED_B,
                      np.eye(4)[:2], table.time, table.columns["voltage_V"])
    assert round(fit_percent(table.columns["alpha_rad"], y[1])) == 78
    assert round(fit_percent(table.columns["theta_rad"], y[0])) == 35


def test_our_model_replayed_from_the_voltage_follows_the_record():
    """Open loop from the recorded voltage through the servo's voltage
    drive, on the published figures (nothing fitted): theta better than
    the published linear model over the whole record, alpha as the tip's
    angle within a point of it and as the gauge reads it (the higher
    modes weigh more there) within 10."""
    scenario, table = record()
    ours = arm_signals(run(scenario), table.time)
    theirs = linear_replay(PUBLISHED_A, PUBLISHED_B, np.eye(4)[:2],
                           table.time, table.columns["voltage_V"])
    theta, alpha = table.columns["theta_rad"], table.columns["alpha_rad"]
    assert fit_percent(theta, ours["theta"]) > fit_percent(theta, theirs[0])
    published = fit_percent(alpha, theirs[1])
    assert fit_percent(alpha, ours["alpha (tip)"]) > published - 1.0
    assert fit_percent(alpha, ours["alpha (gauge)"]) > published - 10.0

"""flex2 on geared DC motors of a realistic size under the dynamic law
designed by the rule at 1 kHz (one period of computation delay): the
sampled loop keeps its margins, and the arm follows the reference model
within 1e-3 rad after it settles and settles within 10% of its time, on
the default modes and on the beam refined to 12 modes at 0.5% damping
with the law on the default modes (diagrams/flex2_geared_1khz.yaml)."""

import dataclasses

import numpy as np
import pytest

from drake_flex.analysis.closed_loop import (
    reference_model_deviation,
    reference_model_response,
)
from drake_flex.diagram import make_law, make_plant
from drake_flex.run import run
from drake_flex.scenario.catalog import load_named
from drake_flex.scenario.overrides import apply
from drake_flex.systems.controllers import design_sampled as ds
from drake_flex.systems.controllers.design_loop import refined

REFINED = {"n_modes": 12, "flex2.beam.damping_ratios": [0.005],
           "model_error.n_modes": 3}


@pytest.fixture(scope="module", params=["default", "refined"])
def geared_run(request):
    scenario = load_named("flex2_geared_1khz")
    if request.param == "refined":
        scenario = apply(scenario, REFINED)
    scenario.duration = 8.0
    result = run(scenario)
    t = result.signals["controlled_output"][0]
    r = np.ones_like(t)
    target = reference_model_response(t, r, 0 * r, 0.0, 0.0)
    t_s = t[np.flatnonzero(np.abs(target - 1.0) > 0.02)[-1] + 1]
    return result, t_s


def test_the_geared_arm_keeps_its_margins_and_model_at_1khz(geared_run):
    """One test per run (a module fixture is built once per worker)."""
    result, t_s_target = geared_run
    design = result.metrics["sampled_design"]
    assert design["realised"] and result.metrics["stable"]
    assert design["period"] == 1e-3 and design["delay_periods"] == 1
    assert min(design["gain_margin_db"]) >= ds.GAIN_MARGIN_DB
    assert min(design["phase_margin_deg"]) >= ds.PHASE_MARGIN_DEG
    assert max(result.metrics["settling_time"]) <= 1.1 * t_s_target
    assert max(reference_model_deviation(result, after=t_s_target)) < 1e-3


def test_with_its_filter_the_geared_arm_is_designed_at_1khz():
    """The law with the thesis's differentiating filter on the geared arm
    at 1 kHz: the rule finds the margins with the fastest filter the
    period carries (1 / mu_f = FILTER_SAMPLES / h; every filter of
    FILTER_RATIOS at that mu falls short), and Drake's linearisation
    of the loop agrees (tests/test_sampled_reports.py checks the
    rule's loop against Drake's on the thesis's arms)."""
    scenario = apply(load_named("flex2_geared_1khz"),
                     {"dynamic.acceleration": "filter"})
    law = make_law(scenario, make_plant(scenario)).controller
    found, h = law.design.sampled, 1e-3
    assert found.realised
    assert min(found.margins.gain_db) >= ds.GAIN_MARGIN_DB
    assert min(found.margins.phase_deg) >= ds.PHASE_MARGIN_DEG
    assert law.design.filter_mu == pytest.approx(h / ds.FILTER_SAMPLES)
    fine = ds.with_damping(refined(law.model), found.damping_floor)
    for c in ds.FILTER_RATIOS:
        slower = dataclasses.replace(law.design, filter_mu=max(
            law.design.mu / (c * np.sqrt(law.design.K1.max())),
            h / ds.FILTER_SAMPLES))
        if slower.filter_mu == law.design.filter_mu:
            continue
        loop = ds.sampled_loop(slower, fine, h, 1, acceleration="filter")
        assert loop.spectral_radius() >= 1.0 or not ds.margins(loop).meets(
            ds.GAIN_MARGIN_DB, ds.PHASE_MARGIN_DEG)

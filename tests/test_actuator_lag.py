"""The design rules at a sample period judge their loops behind the
motors' current lag (drake_flex.systems.controllers.actuator_lag): the
rule's loop against Drake's linearisation of the package's DcMotorDrive
on the refined arm (tests/drake_sampled_loop.py), and what the lag does
to the geared flex2's design at 1 kHz."""

import numpy as np
import pytest

from drake_flex.diagram import make_law, make_plant
from drake_flex.scenario.catalog import load_named
from drake_flex.scenario.overrides import apply
from drake_flex.systems.controllers import design_sampled as ds
from drake_flex.systems.controllers.actuator_lag import check_lag
from drake_flex.systems.controllers.design_loop import refined, with_damping
from tests.drake_sampled_loop import drake_loop, nonzero_poles, rule_loop

H, FLOOR = 1e-3, 0.005
# ten times the geared motor class's 0.0823 mH: L / R = 2.75 ms, a slow
# current loop; no friction, which the lag leaves out (it only damps)
SLOW = {"actuators.motor.inductance": 8.23e-4,
        "actuators.motor.viscous_friction": 0.0}


def geared(law: str, delay: int, extra: dict | None = None):
    overrides = dict(SLOW, **{"control.delay_periods": delay})
    if law == "ct":
        overrides["controller"] = "ct"
    return apply(load_named("flex2_geared_1khz"), dict(overrides,
                                                       **(extra or {})))


@pytest.mark.parametrize("law", ["dynamic", "ct"])
def test_the_rules_loop_behind_the_current_lag_is_drakes(law):
    """Drake linearises the DcMotorDrive (its armature current a state)
    on the refined arm and discretises it with the command held: its
    loop's poles equal the rule's, and so do its margins. (A discrete
    arm updates from the values before the sample, so the law built with
    no delay there is the rule's loop with one period of delay.)"""
    scenario = geared(law, 1)
    ours = make_law(scenario, make_plant(scenario)).controller
    lag = check_lag(scenario.actuators.lags(2), 2)
    assert lag == pytest.approx([8.23e-4 / 0.299] * 2)
    assert np.array_equal(ours.actuator_lag, lag)
    extra = {} if law == "ct" else {"dynamic.mu": float(ours.design.mu)}
    again = geared(law, 0, extra)
    systems = make_law(again, make_plant(again))
    fine = with_damping(refined(ours.model), FLOOR)
    drake = drake_loop(systems.controller, systems.filter, fine, H,
                       motors=scenario.actuators.per_joint(2))
    mine = rule_loop(ours, fine, H, "" if law == "ct" else ours.acceleration,
                     lag)
    assert mine.M.shape == drake.M.shape
    np.testing.assert_allclose(nonzero_poles(drake), nonzero_poles(mine),
                               atol=1e-6)
    found = ours.design.sampled
    if found.margins is None:
        assert drake.spectral_radius() > 1.0 and "unstable" in found.report
        assert "torque lag of 2.75 ms" in found.report
        return
    theirs = ds.margins(drake)
    np.testing.assert_allclose(theirs.gain_db, found.margins.gain_db,
                               atol=1e-3)
    np.testing.assert_allclose(theirs.phase_deg, found.margins.phase_deg,
                               atol=1e-3)


def test_the_geared_design_takes_a_slower_fast_loop_behind_a_slow_drive():
    """Behind the 2.75 ms lag the design the rule makes without it (mu
    0.1 s) is unstable on the refined beam; the rule, told the lag, slows
    the fast loop until the margins hold again."""
    ideal = apply(load_named("flex2_geared_1khz"),
                  {"actuators.motor.viscous_friction": 0.0})
    blind = make_law(ideal, make_plant(ideal)).controller
    scenario = geared("dynamic", 1)
    told = make_law(scenario, make_plant(scenario)).controller
    lag = check_lag(scenario.actuators.lags(2), 2)
    fine = with_damping(refined(told.model), FLOOR)
    assert rule_loop(blind, fine, H, blind.acceleration,
                     lag).spectral_radius() > 1.0
    assert told.design.mu > 1.5 * blind.design.mu
    assert told.design.sampled.realised
    # metrics.json says which lag the design judged (summary)
    np.testing.assert_allclose(told.design.sampled.summary()["actuator_lag"],
                               lag, rtol=1e-12)
    assert blind.design.sampled.summary()["actuator_lag"] is None
    assert told.design.sampled.margins.meets(ds.GAIN_MARGIN_DB,
                                             ds.PHASE_MARGIN_DEG)
    # the motor class's own 0.0823 mH (0.28 ms) costs margin but no mu
    own = apply(ideal, {"actuators.motor.inductance": 8.23e-5})
    close = make_law(own, make_plant(own)).controller
    assert close.design.mu == blind.design.mu
    assert np.min(close.design.sampled.margins.phase_deg) < np.min(
        blind.design.sampled.margins.phase_deg)


@pytest.mark.parametrize("lag", [[-1e-3], [np.nan], [1e-3, 1e-3, 1e-3],
                                 [1e-3] * 100_000])
def test_a_bad_lag_is_one_line(lag):
    with pytest.raises(ValueError, match="actuator_lag must be one time "
                       "constant >= 0") as caught:
        check_lag(lag, 2)
    assert "\n" not in str(caught.value) and len(str(caught.value)) < 200
    assert check_lag([0.0, 0.0], 2) is None and check_lag(None, 2) is None

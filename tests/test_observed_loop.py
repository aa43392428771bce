"""The design rules at a sample period judge the loop a lab arm runs: the
law reading its sensors through the observer
(drake_flex.systems.controllers.design_observed), checked against Drake's
linearisation of the package's own Sensors, OutputObserver and laws on
the refined arm (tests/drake_sampled_loop.drake_observed_loop), and what
the observer does to the designs."""

import numpy as np
import pytest

from drake_flex.diagram import build_diagram, make_law, make_plant
from drake_flex.scenario import load_scenario
from drake_flex.scenario.catalog import load_named
from drake_flex.scenario.overrides import apply
from drake_flex.systems.controllers import design_sampled as ds
from drake_flex.systems.controllers.actuator_lag import check_lag
from drake_flex.systems.controllers.design_loop import (
    linear_plant,
    refined,
    with_damping,
)
from drake_flex.systems.controllers.design_observed import (
    OBSERVED_DAMPINGS,
    observed_loop,
)
from drake_flex.systems.sensors import OutputObserver, observer_model
from tests.drake_sampled_loop import drake_observed_loop, nonzero_poles

H, FLOOR = 1e-3, 0.005


def arm(name: str, law: str, acceleration: str = "none", extra=None):
    """A scenario at 1 kHz with one period of delay, reading the sensors
    through the observer: "main_lab" (flex2 on geared motors) or a
    plant's defaults."""
    if name == "main_lab":  # no friction: the rule's lag leaves it out
        scenario = apply(load_named("main_lab"),
                         {"actuators.motor.viscous_friction": 0.0})
        if law == "ct":
            scenario = apply(scenario, {"controller": "ct"})
        elif acceleration:
            scenario = apply(scenario, {"dynamic.acceleration": acceleration})
    else:
        text = (f"plant: {name}\ncontroller: {law}\ncontrol: "
                "{sample_period: 0.001, delay_periods: 1}\n"
                "sensors: {kind: measured}\n")
        if law == "dynamic":
            text += f"dynamic: {{acceleration: {acceleration}}}\n"
        scenario = load_scenario(data=text)
    return apply(scenario, extra or {})


def observer_of(scenario, model):
    s = scenario.sensors
    return OutputObserver(observer_model(model, FLOOR),
                          scenario.reference.target, s.encoder_counts,
                          s.strain_std, H, s.process_noise,
                          s.disturbance_noise)


def drake_loop_of(scenario, ours, damping: float = FLOOR):
    """Drake's loop of the law ``ours`` designed at delay 1 on the beam at
    ``damping``: the same design built anew at delay 0 (the discrete arm
    adds the period)."""
    extra = {"control.delay_periods": 0}
    if scenario.controller == "dynamic":
        extra["dynamic.mu"] = float(ours.design.mu)
        if ours.acceleration == "filter":
            extra["dynamic.filter_mu"] = float(ours.design.filter_mu)
    again = apply(scenario, extra)
    systems = make_law(again, make_plant(again))
    fine = refined(ours.model)
    if fine.n_q > fine.n_u:
        fine = with_damping(fine, damping)
    motors = (scenario.actuators.per_joint(ours.model.n_u)
              if scenario.actuators.kind == "dc_motor" else None)
    return drake_observed_loop(systems.controller, systems.filter, fine, H,
                               observer_of(scenario, ours.model), motors)


@pytest.mark.parametrize("name, law, acceleration", [
    ("flex1", "dynamic", "none"), ("flex1", "dynamic", "filter"),
    ("rigid2", "ct", ""), ("main_lab", "dynamic", "none")])
def test_the_rules_observed_loop_is_drakes(name, law, acceleration):
    """The loop the rule judged (its poles at the floor, its worst
    margins at each actuator input over the beam at 0.5, 1 and 2%) is
    Drake's linearisation of the sensors, the observer and the law on the
    refined arm (behind the motors on main_lab)."""
    scenario = arm(name, law, acceleration)
    ours = make_law(scenario, make_plant(scenario)).controller
    found = ours.design.sampled
    assert found.observer and found.summary()["observer"]
    drake = drake_loop_of(scenario, ours)
    fine = with_damping(refined(ours.model), FLOOR)
    observer = scenario.sensors.observer_spec(
        scenario.reference.target).observer_map(ours.model, H, FLOOR)
    n = ours.model.n_u
    lag = check_lag(scenario.actuators.lags(n), n)
    if law == "ct":
        from drake_flex.systems.controllers.ct_sampled import ct_gain

        K = ct_gain(type(ours)(ours.model, kp=ours.kp, kd=ours.kd,
                               _checked=True))
        maps = (np.zeros((0, 0)), np.zeros((0, 2 * ours.model.n_q)),
                np.zeros((n, 0)), K)
    else:
        maps = (*ds.controller_map(ours.design, linear_plant(ours.model)[2],
                                   ours.model.n_q, H, ours.acceleration),
                None)
    mine = observed_loop(*maps, fine, observer, H, 1, lag=lag)
    np.testing.assert_allclose(nonzero_poles(drake), nonzero_poles(mine),
                               atol=1e-6)
    if found.margins is None:
        assert drake.spectral_radius() > 1.0 and "unstable" in found.report
        return
    theirs = min((ds.margins(drake_loop_of(scenario, ours, k * FLOOR))
                  for k in OBSERVED_DAMPINGS), key=ds.margin_score)
    np.testing.assert_allclose(theirs.gain_db, found.margins.gain_db,
                               atol=1e-3)
    np.testing.assert_allclose(theirs.phase_deg, found.margins.phase_deg,
                               atol=1e-3)


def test_an_observer_on_the_thesis_damping_loses_the_lab_arm():
    """main_lab's law read through an observer that predicts with the
    law's own model (the thesis's beam damping) is unstable on the beam
    at the 0.5% floor, in Drake's loop as in the rule's; the observer the
    runs build (observer_model: the modes damped at the floor) is
    stable, and the rule slows the fast loop until its margins hold."""
    scenario = arm("main_lab", "dynamic")
    ours = make_law(scenario, make_plant(scenario)).controller
    exact = make_law(apply(scenario, {"sensors.kind": "exact"}),
                     make_plant(scenario)).controller
    assert ours.design.mu > 2.0 * exact.design.mu
    assert ours.design.sampled.realised
    assert ours.design.sampled.margins.meets(ds.GAIN_MARGIN_DB,
                                             ds.PHASE_MARGIN_DEG)
    assert not exact.design.sampled.observer
    built = build_diagram(scenario)  # the observer the run builds
    np.testing.assert_array_equal(built.observer.model.E2, observer_model(
        ours.model, FLOOR).E2)
    assert not np.array_equal(built.observer.model.E2, ours.model.E2)
    extra = {"control.delay_periods": 0, "dynamic.mu": float(exact.design.mu)}
    again = apply(scenario, extra)
    fine = with_damping(refined(ours.model), FLOOR)
    motors = scenario.actuators.per_joint(2)
    s = scenario.sensors
    for model, stable in ((ours.model, False),
                          (observer_model(ours.model, FLOOR), True)):
        systems = make_law(again, make_plant(again))
        observer = OutputObserver(model, scenario.reference.target,
                                  s.encoder_counts, s.strain_std, H,
                                  s.process_noise, s.disturbance_noise)
        loop = drake_observed_loop(systems.controller, systems.filter, fine,
                                   H, observer, motors)
        assert (loop.spectral_radius() < 1.0) == stable

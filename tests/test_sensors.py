"""A lab arm's sensors and the observer a law reads them through
(drake_flex.systems.sensors): the encoders read the nearest count, the
gauges their strain with seeded noise; on exact sensors and the exact
model the observer reproduces the arm's output (an independent check of
its prediction: the arm itself, integrated by Drake's Simulator); and the
main diagram on a lab arm (geared motors, 1 kHz) through quantised
encoders and a noisy gauge keeps its reference model."""

import math

import numpy as np
import pytest

from drake_flex.analysis.closed_loop import reference_model_response
from drake_flex.models.sensing import sensor_matrix
from drake_flex.run import run
from drake_flex.scenario import load_scenario
from drake_flex.scenario.catalog import load_named
from drake_flex.scenario.overrides import apply
from drake_flex.systems.plants import FlexibleLinkPlant
from drake_flex.systems.sensors import Sensors

MEASURED = {"sensors.kind": "measured"}


def test_encoders_read_the_nearest_count_and_gauges_their_noise():
    model = FlexibleLinkPlant(n_modes=2).model
    sensors = Sensors(model, 4096, 1e-6, 1e-3, seed=3)
    context = sensors.CreateDefaultContext()
    x = np.array([0.3, 0.01, -0.002, 0.5, 0.1, 0.0])
    sensors.get_input_port().FixValue(context, x)
    count = 2.0 * math.pi / 4096
    noise = []
    for k in range(2000):
        context.SetTime(k * 1e-3)
        m = sensors.get_output_port().Eval(context)
        assert abs(m[0] - 0.3) <= count / 2 and \
            math.isclose(m[0] / count, round(m[0] / count), abs_tol=1e-9)
        noise.append(m[1] - sensor_matrix(model)[1] @ x)
    noise = np.array(noise)
    assert abs(np.mean(noise)) < 4 * 1e-6 / math.sqrt(noise.size)
    assert 0.93e-6 < np.std(noise) < 1.07e-6
    again = Sensors(model, 4096, 1e-6, 1e-3, seed=3)
    assert np.array_equal(again.noise(7), sensors.noise(7))
    assert not np.array_equal(Sensors(model, 4096, 1e-6, 1e-3, 4).noise(7),
                              sensors.noise(7))


def test_the_observer_on_exact_sensors_is_the_arm():
    """Unquantised, noise-free sensors and the plant's own model (its own
    damping, no friction): the estimate of y stays within 2e-5 rad and of
    ydot within 5e-4 rad/s of the arm's over a 2 s transient at 1 kHz."""
    scenario = apply(load_named("flex2_geared_1khz"), {
        **MEASURED, "sensors.encoder_counts": 0, "sensors.strain_std": 0.0,
        "sensors.observer_damping": "model",
        "actuators.motor.viscous_friction": 0.0, "duration": 2.0})
    error = run(scenario).metrics["estimation_error"]
    assert max(error["y_max"]) < 2e-5
    assert max(error["ydot_max"]) < 5e-4


def test_the_main_diagram_on_a_lab_arm_keeps_the_reference_model():
    """diagrams/main_lab.yaml up to its disturbance: the main diagram
    (the law integrated once, the prefilter, the torque limit) on geared
    motors at 1 kHz through 4096-count encoders and a gauge with 1e-6 of
    noise. The rule, judging the loop through the observer, realises it;
    once the reference model has settled (2% of its final value, on the
    run's prefiltered reference) y stays within 2e-3 rad of it until the
    disturbance; the estimate's errors are reported."""
    result = run(apply(load_named("main_lab"), {"duration": 10.0}))
    m = result.metrics
    assert m["stable"] and m["sampled_design"]["realised"]
    cfg = result.scenario.dynamic
    t, y = result.signals["controlled_output"]
    _, ref = result.signals["reference"]
    for i in range(2):
        y_m = reference_model_response(t, ref[i], ref[2 + i], y[i, 0],
                                       y[2 + i, 0], cfg.Td, cfg.xi,
                                       cfg.b1, cfg.b0)
        settled = t[np.flatnonzero(np.abs(y_m - 1.0) > 0.02)[-1] + 1]
        assert 5.0 < settled < 9.0
        assert np.max(np.abs(y[i] - y_m)[t >= settled]) < 2e-3
    error = m["estimation_error"]
    assert set(error) == {"y_max", "ydot_rms", "ydot_max"}
    assert 0.0 < max(error["ydot_rms"]) < 0.02  # quantisation's, reported


def test_the_observer_estimates_a_torque_the_law_does_not_know():
    """The geared flex2 at rest at 1 kHz, through its sensors, pushed by
    0.1 N m at the shoulder from 0.5 s: the observer's disturbance state
    finds that torque (its mean over the last 0.5 s within 2%, the
    elbow's within 2e-3 N m; before the push the encoders' quantisation
    moves it by 2.1e-3 N m at most, asserted below 5%), so the
    estimated rate carries no bias and the law brings y back (without
    that state y stays about 0.08 rad off: A1 / A0 times the rate's
    bias)."""
    result = run(apply(load_named("flex2_geared_1khz"), {
        **MEASURED, "reference.target": [0.0, 0.0],
        "disturbance.torque": [0.1, 0.0], "disturbance.start_time": 0.5,
        "duration": 4.0}))
    t, d = result.signals["estimated_disturbance"]
    assert np.max(np.abs(d[:, t < 0.5])) < 5e-3
    late = d[:, t >= t[-1] - 0.5].mean(axis=1)
    assert abs(late[0] - 0.1) < 2e-3 and abs(late[1]) < 2e-3
    _, y = result.signals["controlled_output"]
    assert np.max(np.abs(y[:2, -1])) < 0.3 * np.max(np.abs(y[:2]))


@pytest.mark.parametrize("text, what", [
    ("plant: flex1\ncontroller: dynamic\nsensors: {kind: measured}\n",
     "needs a digital law"),
    ("plant: flex1\ncontroller: lqr\ncontrol: {sample_period: 0.001}\n"
     "sensors: {kind: measured}\n", "for lqr with sensors.estimator ekf"),
    ("plant: flex1\ncontroller: lqg\ncontrol: {sample_period: 0.001}\n"
     "sensors: {kind: measured, estimator: ekf}\n", "lqg has its own"),
    ("sensors: {encoder_counts: -1}\n", "sensors.encoder_counts"),
    ("sensors: {strain_std: .nan}\n", "sensors.strain_std"),
    ("sensors: {disturbance_noise: -1}\n", "sensors.disturbance_noise"),
    ("sensors: {kind: camera}\n", "sensors.kind"),
])
def test_bad_sensors_are_refused_in_one_line(text, what):
    with pytest.raises(ValueError, match=what) as err:
        load_scenario(data=text)
    assert "\n" not in str(err.value)

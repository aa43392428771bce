"""The extended Kalman filter (drake_flex.compiled.ekf) is consistent: on a
5 s flex1 run (two modes) driven by a sampled PD law on the filter's own
estimate, with the torque noise the filter assumes and the lab sensors'
noise (a 4096-count encoder, a root strain gauge), its normalised
estimation error squared stays within the chi-square 99% bounds on at
least 95% of the samples; a filter told a hundredth of the torque noise
(an overconfident one) fails the same test, so the test can fail."""

import numpy as np
from pydrake.common import RandomDistribution, RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    Gain,
    LogVectorOutput,
    MatrixGain,
    RandomSource,
    ZeroOrderHold,
)
import pytest
from scipy.stats import chi2

from drake_flex.compiled.ekf import ExtendedKalmanFilter, nees
from drake_flex.models.sensing import measurement_std, sensor_matrix
from drake_flex.systems.plants import FlexibleLinkPlant
from drake_flex.systems.sensors import Sensors

H = 0.005  # the filter's and the law's period [s]
W = 1e-4  # the torque noise's intensity [(N m)^2 s]
COUNTS, STRAIN = 4096, 2e-6


def _run(duration: float = 5.0, seed: int = 3):
    """The run of the module doc: the NEES of each filter from its second
    sample on, the true states and their count."""
    plant = FlexibleLinkPlant(n_modes=2)
    model = plant.model
    n = 2 * model.n_q
    C = sensor_matrix(model)
    V = np.diag(measurement_std(model, COUNTS, STRAIN) ** 2)
    builder = DiagramBuilder()
    builder.AddSystem(plant)
    sensors = builder.AddSystem(Sensors(model, COUNTS, STRAIN, H, seed))
    builder.Connect(plant.GetOutputPort("state"), sensors.get_input_port())
    filters = {}
    for name, w in (("right", W), ("overconfident", W / 100)):
        ekf = builder.AddNamedSystem(name, ExtendedKalmanFilter(
            FlexibleLinkPlant(model=model), C, V, [w], H))
        builder.Connect(sensors.get_output_port(),
                        ekf.GetInputPort("measurement"))
        filters[name] = ekf
    # a PD law on the right filter's joint angle and rate, held over the
    # period (a digital law: its output does not feed through)
    pick = np.zeros((2, n))
    pick[0, 0], pick[1, model.n_q] = 1.0, 1.0
    joint = builder.AddSystem(MatrixGain(pick))
    builder.Connect(filters["right"].GetOutputPort("estimated_state"),
                    joint.get_input_port())
    law = builder.AddSystem(MatrixGain(-np.array([[4.0, 1.0]])))
    error = builder.AddSystem(Adder(2, 2))
    builder.Connect(joint.get_output_port(), error.get_input_port(0))
    offset = builder.AddSystem(ConstantVectorSource([-0.5, 0.0]))
    builder.Connect(offset.get_output_port(), error.get_input_port(1))
    builder.Connect(error.get_output_port(), law.get_input_port())
    held = builder.AddSystem(ZeroOrderHold(H, 1))
    builder.Connect(law.get_output_port(), held.get_input_port())
    for ekf in filters.values():
        builder.Connect(held.get_output_port(), ekf.GetInputPort("actuation"))
    noise = builder.AddSystem(RandomSource(RandomDistribution.kGaussian, 1, H))
    scale = builder.AddSystem(Gain(np.sqrt(W / H), 1))
    builder.Connect(noise.get_output_port(), scale.get_input_port())
    torque = builder.AddSystem(Adder(2, 1))
    builder.Connect(held.get_output_port(), torque.get_input_port(0))
    builder.Connect(scale.get_output_port(), torque.get_input_port(1))
    builder.Connect(torque.get_output_port(), plant.GetInputPort("actuation"))
    truth = LogVectorOutput(plant.GetOutputPort("state"), builder, H)
    logs = {name: (LogVectorOutput(f.GetOutputPort("estimated_state"),
                                   builder, H),
                   LogVectorOutput(f.GetOutputPort("covariance"), builder, H))
            for name, f in filters.items()}
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    noise.SetRandomContext(noise.GetMyMutableContextFromRoot(context),
                           RandomGenerator(seed))
    P0 = np.diag(np.full(n, 1e-6))
    start = np.random.default_rng(seed).multivariate_normal(np.zeros(n), P0)
    for f in filters.values():
        f.set_estimate(f.GetMyMutableContextFromRoot(context), start, P0)
    simulator.get_mutable_integrator().set_target_accuracy(1e-5)
    simulator.AdvanceTo(duration)
    x = truth.FindLog(context).data()
    out = {}
    for name, (est, cov) in logs.items():
        e = x - est.FindLog(context).data()
        out[name] = nees(e[:, 1:], cov.FindLog(context).data()[:, 1:])
    return out, x, n


def test_the_filter_is_consistent_and_an_overconfident_one_is_not():
    found, x, n = _run()
    low, high = chi2.ppf([0.005, 0.995], n)
    inside = {name: float(np.mean((v >= low) & (v <= high)))
              for name, v in found.items()}
    assert np.abs(x[0]).max() > 0.3  # the arm moved
    assert inside["right"] >= 0.95, inside
    assert np.mean(found["right"]) == pytest.approx(n, rel=0.2)
    assert inside["overconfident"] < 0.95, inside


def test_shapes_that_do_not_fit_the_model_are_one_line():
    plant = FlexibleLinkPlant(n_modes=2)
    with pytest.raises(ValueError, match="C must be k x 6") as err:
        ExtendedKalmanFilter(plant, np.eye(2, 5), np.eye(2), [1e-4], H)
    assert "\n" not in str(err.value)
    with pytest.raises(ValueError, match="period must be > 0"):
        ExtendedKalmanFilter(plant, np.eye(2, 6), np.eye(2), [1e-4], 0.0)


def test_a_scenario_reads_the_arm_through_the_filter():
    """``sensors.estimator: ekf`` on flex2 on geared motors at 1 kHz, its
    sensors exact and the plant's own model (no friction): the filter is
    the diagram's observer, and its estimate of y stays within 2e-5 rad
    and of ydot within 5e-4 rad/s of the arm's over a 1 s transient (the
    fixed-gain observer's test's bounds)."""
    from drake_flex.run import run
    from drake_flex.scenario.catalog import load_named
    from drake_flex.scenario.overrides import apply

    scenario = apply(load_named("flex2_geared_1khz"), {
        "sensors.kind": "measured", "sensors.estimator": "ekf",
        "sensors.encoder_counts": 0, "sensors.strain_std": 0.0,
        "actuators.motor.viscous_friction": 0.0, "duration": 1.0})
    result = run(scenario)
    assert isinstance(result.built.observer, ExtendedKalmanFilter)
    error = result.metrics["estimation_error"]
    assert max(error["y_max"]) < 2e-5
    assert max(error["ydot_max"]) < 5e-4

"""A prescribed joint motion (drake_flex.systems.prescribed): the torque
it reports, applied to the free arm, makes the free arm move so (the
free arm's forward dynamics is a separate path: the whole mass matrix
solved); the linear replay identification uses equals the nonlinear
system at a small motion; the scenario form runs."""

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial
import pytest

from drake_flex.base.tables import load_table
from drake_flex.identify import motion_replay
from drake_flex.models.params import FlexibleLinkParams
from drake_flex.models.sensing import gauge_angle_matrix
from drake_flex.scenario.catalog import load_named
from drake_flex.scenario.overrides import apply
from drake_flex.systems.plants import (
    FlexibleLinkPlant,
    RigidFlexibleTwoLinkPlant,
)
from drake_flex.systems.prescribed import PrescribedJointsArm

# the free arm integrates the motion open loop: its errors are the
# integrator's (a 0.1% error of the torque fails the test at this accuracy)
ACCURACY = 1e-8


def _motion(n: int) -> PiecewisePolynomial:
    """A smooth swing of every joint: 0.6 (1 - cos(pi t)) rad and its
    derivatives, sampled densely by a cubic spline."""
    t = np.linspace(0.0, 1.0, 201)
    q = np.vstack([0.6 * (1 - np.cos(np.pi * t)) * (1 + 0.3 * k)
                   for k in range(n)])
    return PiecewisePolynomial.CubicWithContinuousSecondDerivatives(
        t, q, np.zeros((n, 1)), np.zeros((n, 1)))


@pytest.mark.parametrize("plant", [
    FlexibleLinkPlant(FlexibleLinkParams(), 3),
    RigidFlexibleTwoLinkPlant(n_modes=2)], ids=["flex1", "flex2"])
def test_the_torque_a_motion_takes_moves_the_free_arm_so(plant):
    model = plant.model
    n, nq = model.n_u, model.n_q
    builder = DiagramBuilder()
    source = builder.AddSystem(TrajectorySource(
        _motion(n), output_derivative_order=2))
    arm = builder.AddSystem(PrescribedJointsArm(model))
    free = builder.AddSystem(plant)
    builder.Connect(source.get_output_port(), arm.get_input_port(0))
    builder.Connect(arm.GetOutputPort("actuation"),
                    free.GetInputPort("actuation"))
    prescribed = LogVectorOutput(arm.GetOutputPort("state"), builder, 0.01)
    moved = LogVectorOutput(free.GetOutputPort("state"), builder, 0.01)
    simulator = Simulator(builder.Build())
    simulator.get_mutable_integrator().set_target_accuracy(ACCURACY)
    simulator.AdvanceTo(1.0)
    context = simulator.get_context()
    a = prescribed.FindLog(context).data()
    b = moved.FindLog(context).data()
    swing = np.max(np.abs(a[:n]))
    bending = np.max(np.abs(a[n:nq]))
    assert swing > 0.5 and bending > 1e-4  # the motion bends the link
    assert np.max(np.abs(b[:nq] - a[:nq])) < 1e-6 * swing
    assert np.max(np.abs(b[n:nq] - a[n:nq])) < 1e-4 * bending


def test_the_linear_replay_is_the_system_at_a_small_motion():
    """The recorded hub angle scaled to 1% (centrifugal and geometric
    terms a ten-thousandth): the deflection alpha the linear replay gives
    and the system's, run by Drake's Simulator, agree to 1e-3 of its
    peak."""
    scenario = apply(load_named("rotflex_motion"), {"duration": 1.5})
    table = load_table(scenario.input.path(), ["theta_rad"], "t_s")
    t = table.time
    keep = t <= 1.5
    angles = 0.01 * table.signals(["theta_rad"])[:, keep]
    linear = motion_replay(scenario, t[keep] - t[0], angles)["alpha"]
    from drake_flex.diagram import make_plant
    from drake_flex.systems.recorded import recorded_source

    model = make_plant(scenario).model
    builder = DiagramBuilder()
    arm = builder.AddSystem(PrescribedJointsArm(model))
    source = builder.AddSystem(recorded_source(
        t[keep] - t[0], angles, "cubic", "joint_motion", derivatives=2))
    builder.Connect(source.get_output_port(), arm.get_input_port(0))
    log = LogVectorOutput(arm.GetOutputPort("state"), builder, 0.002)
    simulator = Simulator(builder.Build())
    simulator.get_mutable_integrator().set_target_accuracy(1e-9)
    simulator.AdvanceTo(float(t[keep][-1] - t[0]))
    x = log.FindLog(simulator.get_context()).data()
    alpha = gauge_angle_matrix(model)[0] @ x
    m = min(alpha.size, linear.size)
    peak = np.max(np.abs(linear))
    assert peak > 1e-4
    assert np.max(np.abs(alpha[:m] - linear[:m])) < 1e-3 * peak

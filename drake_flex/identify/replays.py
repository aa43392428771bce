"""A scenario's arm replayed from a recorded log (drake_flex.identify):
its hub angle theta and its root gauge's deflection angle alpha (as a lab
reads it, drake_flex.models.sensing.gauge_angle_matrix) at the record's
samples.

Two replays of the same arm (REPLAYS):

- ``nonlinear``: the arm and its actuators as the package simulates them,
  compiled (drake_flex.compiled.rollout: traced once, CasADi's fixed-step
  Runge-Kutta over the samples, the command held between them as the
  run's source holds it); tens of milliseconds per replay of the rotary
  link's record, the cost of the linear one.
- ``linear``: the same arm linearised at rest by Drake's ``Linearize``,
  replayed exactly for the hold (drake_flex.analysis.replay_fit); its
  small-motion model, which leaves out the centrifugal and Coriolis
  terms a swinging link feels.

The command is the scenario's ``input.column`` (rows per joint, as
recorded: ``input.offset`` is added): torques, or voltages through a
voltage drive, held zero-order; with ``input.kind`` motion, the joints'
recorded angles, played through a cubic spline with continuous second
derivatives (drake_flex.systems.recorded's ``cubic`` hold) into the arm
with its joints prescribed (drake_flex.systems.prescribed).
"""

from __future__ import annotations

import numpy as np

from drake_flex.analysis.replay_fit import linear_replay
from drake_flex.models.sensing import gauge_angle_matrix

REPLAYS = ("nonlinear", "linear")


def open_loop_arm(scenario):
    """The arm and its actuators with the command as the input: a Drake
    diagram (input ``command``, output the arm's ``state``) and the
    arm's model."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import PassThrough

    from drake_flex.diagram import make_plant

    plant = make_plant(scenario)
    n = plant.model.n_u
    builder = DiagramBuilder()
    builder.AddSystem(plant)
    command = builder.AddNamedSystem("command", PassThrough(n))
    builder.ExportInput(command.get_input_port(), "command")
    torque = command.get_output_port()
    if scenario.actuators.kind == "dc_motor":
        from drake_flex.systems.motor import add_motor_drive

        motors = add_motor_drive(builder, plant,
                                 scenario.actuators.per_joint(n),
                                 scenario.actuators.drive, torque)
        torque = motors.GetOutputPort("actuation")
    builder.Connect(torque, plant.GetInputPort("actuation"))
    builder.ExportOutput(plant.GetOutputPort("state"), "state")
    return builder.Build(), plant.model


def replay(scenario, t: np.ndarray, command: np.ndarray,
           how: str = "nonlinear") -> dict:
    """{theta, alpha} of the scenario's arm replayed ``how`` (REPLAYS,
    module doc) from ``command`` at the samples ``t``."""
    if how not in REPLAYS:
        raise ValueError(f"a replay is one of {', '.join(REPLAYS)}, got "
                         f"{how!r:.20}")
    offset = scenario.input.offset
    command = np.atleast_2d(command) + (np.asarray(offset, float)[:, None]
                                        if offset else 0.0)
    if scenario.input.kind == "motion":
        if how == "linear":
            return motion_replay(scenario, t, command)
        return _motion_rollout(scenario, t, command)
    if how == "nonlinear":
        return _command_rollout(scenario, t, command)
    from pydrake.systems.primitives import Linearize

    diagram, model = open_loop_arm(scenario)
    context = diagram.CreateDefaultContext()
    diagram.get_input_port(0).FixValue(context, np.zeros(model.n_u))
    linear = Linearize(diagram, context)
    C = np.vstack([np.eye(2 * model.n_q)[0], gauge_angle_matrix(model)[0]])
    x = linear_replay(linear.A(), linear.B(), C @ linear.C(), t, command)
    return {"theta": x[0], "alpha": x[1]}


def _command_rollout(scenario, t: np.ndarray, command: np.ndarray) -> dict:
    from drake_flex.compiled.rollout import Rollout, hold_pieces

    diagram, model = open_loop_arm(scenario)
    state = Rollout(diagram).outputs(t, hold_pieces(t, command, "zoh"))
    return {"theta": state[0], "alpha": gauge_angle_matrix(model)[0] @ state}


def _motion_rollout(scenario, t: np.ndarray, angles: np.ndarray) -> dict:
    from drake_flex.compiled.rollout import Rollout, spline_pieces
    from drake_flex.diagram import make_plant
    from drake_flex.systems.prescribed import PrescribedJointsArm
    from drake_flex.systems.recorded import motion_at_samples

    arm = PrescribedJointsArm(make_plant(scenario).model)
    rollout = Rollout(arm, arm.GetOutputPort("state").get_index())
    state = rollout.outputs(t, spline_pieces(t, motion_at_samples(t,
                                                                  angles)))
    return {"theta": angles[0],
            "alpha": gauge_angle_matrix(arm.model)[0] @ state}


def motion_replay(scenario, t: np.ndarray, angles: np.ndarray) -> dict:
    """{theta, alpha}: the arm linearised at rest with its joints on the
    recorded ``angles`` (rows per joint) at ``t``, through a cubic spline
    with continuous second derivatives (drake_flex.systems.recorded's
    ``cubic`` hold, as a run plays them; drake_flex.systems.prescribed);
    exact for the spline, whose acceleration is piecewise linear."""
    from drake_flex.systems.recorded import motion_at_samples

    model, linear = _prescribed_linear(scenario)
    angles = np.atleast_2d(angles)
    u = motion_at_samples(t, angles)
    g = gauge_angle_matrix(model)[:1]
    alpha = linear_replay(linear.A(), linear.B(), g @ linear.C(), t, u,
                          hold="foh")[0] + (g @ linear.D() @ u)[0]
    return {"theta": angles[0], "alpha": alpha}


def _prescribed_linear(scenario):
    """(model, Drake's linearisation at rest of the arm with its joints
    prescribed: input [q_j, qd_j, qdd_j], output the arm's state)."""
    from pydrake.systems.primitives import Linearize

    from drake_flex.diagram import make_plant
    from drake_flex.systems.prescribed import PrescribedJointsArm

    model = make_plant(scenario).model
    arm = PrescribedJointsArm(model)
    context = arm.CreateDefaultContext()
    arm.get_input_port(0).FixValue(context, np.zeros(3 * model.n_u))
    return model, Linearize(arm, context, arm.get_input_port(0).get_index(),
                            arm.GetOutputPort("state").get_index())


def clamped_modes(scenario, count: int = 3) -> list[tuple[float, float]]:
    """The first ``count`` modes of the scenario's arm with its joints
    held (its prescribed-motion system linearised at rest by Drake): the
    frequencies [Hz] and damping ratios a record's hub-to-deflection
    transfer shows (drake_flex.analysis.modal_estimate)."""
    poles = np.linalg.eigvals(_prescribed_linear(scenario)[1].A())
    poles = sorted((p for p in poles if p.imag > 0), key=abs)[:count]
    return [(float(abs(p) / (2 * np.pi)), float(-p.real / abs(p)))
            for p in poles]


__all__ = ["REPLAYS", "clamped_modes", "motion_replay", "open_loop_arm",
           "replay"]

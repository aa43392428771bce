"""Fit a scenario's parameters to a recorded log.

The arm of ``scenario`` with its actuators, driven by the recorded
command (``input.column``: torques, or voltages through a voltage drive),
is linearised at rest by Drake's ``Linearize`` and replayed from the
record's command with the command held over each sample (the exact
zero-order-hold discretisation, drake_flex.analysis.replay_fit): the
model's hub angles and its gauges' deflection angles (as a lab reads
them, drake_flex.models.sensing.gauge_angle_matrix) at the record's
times. scipy's ``least_squares`` fits the named scenario keys to the
measured signals over the training window: residuals per signal divided
by the signal's spread there and multiplied by its weight, each
parameter as the logarithm of its ratio to its start (so parameters of
any scale, kept positive). Standard errors come from the Jacobian at the
optimum: cov = s^2 (J^T J)^-1 with s^2 the residuals' variance.

The linear replay is the arm's small-motion model; ``check_replay`` runs
the identified scenario through Drake's Simulator (the nonlinear arm)
so a user sees what the linearisation leaves out.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_flex.analysis.replay_fit import fit_percent, linear_replay
from drake_flex.base.tables import Table
from drake_flex.models.sensing import gauge_angle_matrix
from drake_flex.scenario.overrides import apply

# the signals a fit can compare: the first joint's angle, the first
# flexible link's deflection as its root gauge reads it
SIGNALS = ("theta", "alpha")
# keys of any sign, fitted by steps (the others by their logarithm)
SIGNED = ("input.offset",)


@dataclasses.dataclass
class FitResult:
    """What ``identify`` found (module doc)."""

    parameters: dict
    standard_errors: dict
    fit_percent: dict  # {"train": {signal: %}, "validate": {...}}
    converged: bool
    message: str
    scenario: object  # the scenario with the fitted values

    def summary(self) -> dict:
        return {"parameters": self.parameters,
                "standard_errors": self.standard_errors,
                "fit_percent": self.fit_percent,
                "converged": self.converged, "message": self.message}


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


def replay(scenario, t: np.ndarray, command: np.ndarray) -> dict:
    """{theta, alpha} of the linearised arm replayed from ``command``
    (rows per joint, as recorded: the scenario's ``input.offset`` is
    added) held at the samples ``t`` (module doc); with
    ``input.kind`` motion, ``command`` is the joints' recorded angles
    (``motion_replay``)."""
    from pydrake.systems.primitives import Linearize

    offset = scenario.input.offset
    command = np.atleast_2d(command) + (np.asarray(offset, float)[:, None]
                                        if offset else 0.0)
    if scenario.input.kind == "motion":
        return motion_replay(scenario, t, command)
    diagram, model = open_loop_arm(scenario)
    context = diagram.CreateDefaultContext()
    diagram.get_input_port(0).FixValue(context, np.zeros(model.n_u))
    linear = Linearize(diagram, context)
    C = np.vstack([np.eye(2 * model.n_q)[0], gauge_angle_matrix(model)[0]])
    x = linear_replay(linear.A(), linear.B(), C @ linear.C(), t,
                      np.atleast_2d(command))
    return {"theta": x[0], "alpha": x[1]}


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


def _window(t: np.ndarray, window) -> np.ndarray:
    inside = (t >= window[0]) & (t <= window[1])
    if inside.sum() < 10:
        raise ValueError(f"the window {window[0]:g}..{window[1]:g} s holds "
                         f"fewer than 10 of the record's samples")
    return inside


def identify(scenario, table: Table, measured: dict, keys: list[str],
             train, validate, weights: dict | None = None,
             max_evaluations: int = 200) -> FitResult:
    """Fit ``keys`` (dotted scenario keys of positive numbers, each a
    scalar or a one-entry list) so that the replay of ``scenario``'s
    ``input.column`` from ``table`` matches ``measured`` ({signal of
    SIGNALS: column of ``table``}) over ``train`` (t0, t1); the fits over
    both windows. A fit that does not converge says so and keeps its
    best point."""
    from scipy.optimize import least_squares

    t = table.time - table.time[0]
    command = table.signals(scenario.input.column)
    weights = weights or {}
    inside = _window(t, train)
    spread = {s: np.std(table.columns[c][inside]) or 1.0
              for s, c in measured.items()}
    start = {k: _scalar(scenario, k) for k in keys}
    # a signed key moves by steps of 1% of the command's spread
    unit = 0.01 * (float(np.std(command[:, inside])) or 1.0)

    def value(k, v):
        return start[k] + unit * v if k in SIGNED else start[k] * np.exp(v)

    def with_values(x):
        values = {k: float(value(k, v)) for k, v in zip(keys, x,
                                                         strict=True)}
        return apply(scenario, {k: _as_key_value(scenario, k, v)
                                for k, v in values.items()}), values

    def residuals(x):
        trial, _ = with_values(x)
        model = replay(trial, t, command)
        return np.concatenate([
            weights.get(s, 1.0) * (model[s][inside]
                                   - table.columns[c][inside]) / spread[s]
            for s, c in measured.items()])

    _check_sensitive(keys, residuals)
    found = least_squares(residuals, np.zeros(len(keys)), method="trf",
                          diff_step=1e-4, max_nfev=max_evaluations,
                          x_scale=1.0)
    best, values = with_values(found.x)
    J, r = found.jac, found.fun
    dof = max(r.size - len(keys), 1)
    try:
        cov = np.linalg.inv(J.T @ J) * float(r @ r) / dof
        se_log = np.sqrt(np.maximum(np.diag(cov), 0.0))
    except np.linalg.LinAlgError:
        se_log = np.full(len(keys), np.inf)
    errors = {k: (unit if k in SIGNED else values[k]) * float(s)
              for k, s in zip(keys, se_log, strict=True)}
    model = replay(best, t, command)
    fits = {}
    for name, window in (("train", train), ("validate", validate)):
        w = _window(t, window)
        fits[name] = {s: fit_percent(table.columns[c][w], model[s][w])
                      for s, c in measured.items()}
    return FitResult(values, errors, fits, bool(found.status > 0),
                     str(found.message), best)


def _check_sensitive(keys, residuals) -> None:
    """ValueError naming a key the fitted signals do not depend on (a
    motor's key where the joints' motion is prescribed): its column of
    the Jacobian would be zero and the fit singular."""
    base = residuals(np.zeros(len(keys)))
    for i, key in enumerate(keys):
        step = np.zeros(len(keys))
        step[i] = 0.01
        if np.array_equal(residuals(step), base):
            raise ValueError(f"{key[:60]}: the fitted signals do not "
                             "depend on it (with this input)")


def clamped_modes(scenario, count: int = 3) -> list[tuple[float, float]]:
    """The first ``count`` modes of the scenario's arm with its joints
    held (its prescribed-motion system linearised at rest by Drake): the
    frequencies [Hz] and damping ratios a record's hub-to-deflection
    transfer shows (drake_flex.analysis.modal_estimate)."""
    poles = np.linalg.eigvals(_prescribed_linear(scenario)[1].A())
    poles = sorted((p for p in poles if p.imag > 0), key=abs)[:count]
    return [(float(abs(p) / (2 * np.pi)), float(-p.real / abs(p)))
            for p in poles]


def _at(scenario, key: str):
    obj = scenario
    for part in key.split("."):
        if not hasattr(obj, part) or part.startswith("_"):
            raise ValueError(f"{key[:60]}: no such scenario key")
        obj = getattr(obj, part)
    return obj


def _scalar(scenario, key: str) -> float:
    """The number at ``key`` (a one-entry list read as its entry; an
    empty offset as 0)."""
    obj = _at(scenario, key)
    if key in SIGNED:
        return float(obj[0]) if obj else 0.0
    value = obj[0] if isinstance(obj, list) else obj
    if not isinstance(value, (int, float)) or isinstance(value, bool) \
            or not value > 0:
        raise ValueError(f"{key}: a fitted key must hold a positive "
                         f"number, got {value!r:.40}")
    return float(value)


def _as_key_value(scenario, key: str, value: float):
    obj = _at(scenario, key)
    return [value] if isinstance(obj, list) else value


__all__ = ["SIGNALS", "SIGNED", "FitResult", "clamped_modes", "identify",
           "motion_replay", "open_loop_arm", "replay"]

"""A Scenario becomes a Drake Diagram with named systems and loggers.

    reference --> controller --> [saturation] --> (+ disturbance) --> plant
                      ^                                                 |
                      +------------------ state ------------------------+

Every signal the metrics and plots need is kept by a ``VectorLogSink``
(Drake's ``LogVectorOutput``), listed in ``BuiltDiagram.loggers`` by name.
"""

from __future__ import annotations

import copy
import dataclasses
from typing import TYPE_CHECKING

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, OutputPort
from pydrake.systems.primitives import (
    Adder,
    Demultiplexer,
    LogVectorOutput,
    MatrixGain,
    Saturation,
    VectorLogSink,
)

from drake_flex.diagram_reference import add_reference
from drake_flex.kinds import LawSystems
from drake_flex.scenario import Scenario
from drake_flex.systems.blocks import SecondOrderPrefilter, StepDisturbance

if TYPE_CHECKING:  # the filter's module is imported by the laws using it
    from drake_flex.systems.filters import DifferentiatingFilter


@dataclasses.dataclass
class BuiltDiagram:
    """The built diagram and handles to the systems a run needs."""

    diagram: Diagram
    plant: object
    controller: object
    prefilter: SecondOrderPrefilter | None
    loggers: dict[str, VectorLogSink]
    filter: DifferentiatingFilter | None = None
    observer: object = None  # drake_flex.systems.sensors.OutputObserver


def make_plant(scenario: Scenario):
    """The plant system the scenario selects (its parameters as the law
    needs them: the dynamic law's rigid design, thesis 4.4, controls the
    joint angle, y = q)."""
    arm, law = scenario.plant_kind(), scenario.law_kind()
    params = copy.deepcopy(scenario.plant_params())
    if law.adjust_plant is not None:
        params = law.adjust_plant(scenario.law_config(), params)
    params = scenario.actuators.with_rotors(params, arm.num_joints)
    plant = arm.make_plant(params, scenario.n_modes)
    change = scenario.payload_change
    if change.time is not None:  # kept by scalar conversion's copies
        plant.payload_change = (change.time, plant.model.with_payload(
            change.mass, change.inertia))
    return plant


def controller_model(scenario: Scenario, plant):
    """The model a model-based law uses: the plant's own object, or a copy
    with the scenario's deliberate payload error or fewer modes."""
    return scenario.model_error.model_for(plant.model)


def make_law(scenario: Scenario, plant) -> LawSystems:
    """The controller (and filter) of the scenario's law, using the
    plant's model or the deliberately wrong one of
    ``scenario.model_error``."""
    return scenario.law_kind().make(
        scenario.law_config(), plant, controller_model(scenario, plant),
        scenario)


def make_controller(scenario: Scenario, plant):
    """The controller system the scenario's law makes for ``plant``."""
    return make_law(scenario, plant).controller


def _joint_state(builder: DiagramBuilder, model, state: OutputPort,
                 scenario: Scenario):
    """The state a law reads at ``estimated_state``: the full ``state``
    (of ``model``), or for a law of ``state`` "joints" on a flexible arm
    [q_joints, qd_joints] (a MatrixGain)."""
    if model.n_q == model.n_u or scenario.law_kind().state == "full":
        return state
    n, nq = model.n_u, model.n_q
    P = np.zeros((2 * n, 2 * nq))
    P[:n, :n] = np.eye(n)
    P[n:, nq:nq + n] = np.eye(n)
    proj = builder.AddNamedSystem("joint_state", MatrixGain(P))
    builder.Connect(state, proj.get_input_port())
    return proj.get_output_port()


def _add_motors(builder: DiagramBuilder, scenario: Scenario, plant,
                command: OutputPort, loggers: dict) -> OutputPort:
    """The joints' DC motors between the law's ``command`` and the arm,
    their voltages and the command logged; the joint torques."""
    from drake_flex.systems.motor import add_motor_drive

    motors = add_motor_drive(builder, plant, scenario.actuators.per_joint(
        plant.model.n_u), scenario.actuators.drive, command)
    for name, port in (("voltage", motors.GetOutputPort("voltage")),
                       ("actuation_command", command)):
        loggers[name] = LogVectorOutput(port, builder, scenario.log_period)
    return motors.GetOutputPort("actuation")


def _connect_actuation(builder: DiagramBuilder, torque: OutputPort, plant,
                       loop_input: bool) -> None:
    """torque -> the plant's actuation; with ``loop_input`` through an
    adder whose other input and whose output the diagram exports."""
    if not loop_input:
        builder.Connect(torque, plant.GetInputPort("actuation"))
        return
    n = plant.model.n_u
    adder = builder.AddNamedSystem("loop_input", Adder(2, n))
    builder.Connect(torque, adder.get_input_port(0))
    builder.ExportInput(adder.get_input_port(1), "actuation_disturbance")
    builder.Connect(adder.get_output_port(), plant.GetInputPort("actuation"))
    builder.ExportOutput(adder.get_output_port(), "plant_input")


def _observer(builder: DiagramBuilder, scenario: Scenario, plant,
              sources: dict, loggers: dict):
    """With ``sensors.kind`` measured, the sensors and the observer on
    the law's model: its estimates replace the exact y, ydot and state
    in ``sources`` (and are logged); None otherwise."""
    if scenario.sensors.kind != "measured":
        return None
    from drake_flex.systems.sensors import add_sensors

    model = controller_model(scenario, plant)
    period = scenario.control.sample_period
    q = np.asarray(scenario.reference.target, float)
    estimator = _ekf(scenario, plant, model, q) \
        if scenario.sensors.estimator == "ekf" else None
    floor = (scenario.design.damping_floor
             if scenario.sensors.observer_damping == "floor" else None)
    observer = add_sensors(builder, plant, model, scenario.sensors, period,
                           q, estimator, floor)
    estimate = observer.GetOutputPort("controlled_output")
    sources["controlled_output"] = estimate
    sources["estimated_state"] = _joint_state(
        builder, model, observer.GetOutputPort("estimated_state"), scenario)
    loggers["estimated_output"] = LogVectorOutput(estimate, builder,
                                                  scenario.log_period)
    if observer.HasOutputPort("disturbance"):
        loggers["estimated_disturbance"] = LogVectorOutput(
            observer.GetOutputPort("disturbance"), builder,
            scenario.log_period)
    return observer


def _ekf(scenario: Scenario, plant, model, q: np.ndarray):
    """An extended Kalman filter on the law's ``model``
    (drake_flex.compiled.ekf) for the sensors of ``scenario``: the
    observer's ports, its ``controlled_output`` [S q, S v]."""
    from drake_flex.compiled.ekf import ExtendedKalmanFilter
    from drake_flex.models.sensing import measurement_std, sensor_matrix
    from drake_flex.systems.controllers.design_loop import (
        at_rest,
        linear_plant,
    )
    from drake_flex.systems.controllers.lqr import design_plant

    config = scenario.sensors
    std = measurement_std(model, config.encoder_counts, config.strain_std)
    S = linear_plant(model, at_rest(model, q))[2]  # y = S q
    zero = np.zeros_like(S)
    ekf = ExtendedKalmanFilter(
        design_plant(plant, model), sensor_matrix(model), np.diag(std**2),
        np.full(model.n_u, config.process_noise),
        scenario.control.sample_period,
        output_map=np.block([[S, zero], [zero, S]]))
    ekf.model = model  # the law's (linearize.observer_start reads it)
    return ekf


def build_diagram(scenario: Scenario, meshcat=None,
                  loop_input: bool = False) -> BuiltDiagram:
    """Wire plant, controller, reference, saturation and disturbance; with
    a ``meshcat`` instance, also an ``ArmVisualizer`` drawing the arm.
    ``loop_input``: a torque added at the plant's input is the diagram's
    input ``actuation_disturbance`` and the plant's input its output
    ``plant_input`` (the loop broken there, for its sensitivity)."""
    if scenario.input.file is not None and scenario.input.kind == "motion":
        from drake_flex.diagram_prescribed import build_prescribed

        diagram, arm, loggers = build_prescribed(scenario, make_plant,
                                                 meshcat)
        return BuiltDiagram(diagram, arm, arm, None, loggers)
    period = scenario.log_period
    builder = DiagramBuilder()
    loggers: dict[str, VectorLogSink] = {}
    plant = builder.AddNamedSystem("plant", make_plant(scenario))
    law = make_law(scenario, plant)
    controller = builder.AddNamedSystem("controller", law.controller)
    n = plant.model.n_u
    reference, prefilter = add_reference(builder, scenario, loggers, period,
                                         build_diagram)
    diff_filter = law.filter
    sources = {
        "reference": reference,
        "estimated_state": _joint_state(builder, plant.model,
                                        plant.GetOutputPort("state"),
                                        scenario),
        "controlled_output": plant.GetOutputPort("controlled_output"),
        "yddot": plant.GetOutputPort("controlled_acceleration"),
    }
    observer = _observer(builder, scenario, plant, sources, loggers)
    if diff_filter is not None:
        builder.AddNamedSystem("differentiating_filter", diff_filter)
        split = builder.AddNamedSystem("output_split", Demultiplexer([n, n]))
        builder.Connect(sources["controlled_output"], split.get_input_port())
        builder.Connect(split.get_output_port(0),
                        diff_filter.GetInputPort("y"))
        sources["estimate"] = diff_filter.GetOutputPort("estimate")
        sources["yddot"] = diff_filter.GetOutputPort("yddot_hat")
        loggers["estimate"] = LogVectorOutput(
            diff_filter.GetOutputPort("estimate"), builder, period
        )
    for i in range(controller.num_input_ports()):
        port = controller.get_input_port(i)
        if port.get_name() not in sources:
            raise ValueError(
                f"the {scenario.controller} controller's input "
                f"{port.get_name()!r} is none of the signals a diagram "
                f"offers ({', '.join(sources)})")
        builder.Connect(sources[port.get_name()], port)

    torque = controller.GetOutputPort("actuation")
    if scenario.saturation.enabled:
        limit = np.asarray(scenario.saturation.limit, float)
        saturation = builder.AddNamedSystem(
            "saturation", Saturation(-limit, limit)
        )
        builder.Connect(torque, saturation.get_input_port())
        torque = saturation.get_output_port()
    if observer is not None:  # the torque the law commands
        builder.Connect(torque, observer.GetInputPort("actuation"))
    if scenario.actuators.kind == "dc_motor":
        torque = _add_motors(builder, scenario, plant, torque, loggers)

    if any(scenario.disturbance.torque):
        disturbance = builder.AddSystem(
            StepDisturbance(
                scenario.disturbance.torque, scenario.disturbance.start_time
            )
        )
        adder = builder.AddNamedSystem("actuation_adder", Adder(2, n))
        builder.Connect(torque, adder.get_input_port(0))
        builder.Connect(
            disturbance.get_output_port(), adder.get_input_port(1)
        )
        _connect_actuation(builder, adder.get_output_port(), plant,
                           loop_input)
        loggers["disturbance"] = LogVectorOutput(
            disturbance.get_output_port(), builder, period
        )
    else:
        _connect_actuation(builder, torque, plant, loop_input)

    loggers["torque"] = LogVectorOutput(torque, builder, period)
    if controller.HasOutputPort("solve_time"):  # one sample per solve
        loggers["solve_time"] = LogVectorOutput(
            controller.GetOutputPort("solve_time"), builder,
            controller.period)
    loggers["reference"] = LogVectorOutput(reference, builder, period)
    for name in ("state", "controlled_output", "tip_position", "tip_angle"):
        loggers[name] = LogVectorOutput(
            plant.GetOutputPort(name), builder, period
        )
    for name, logger in loggers.items():
        logger.set_name(f"log_{name}")
    if meshcat is not None:
        from drake_flex.systems.visualization import ArmVisualizer

        visualizer = builder.AddNamedSystem(
            "visualizer", ArmVisualizer(meshcat, plant.model))
        builder.Connect(plant.GetOutputPort("state"),
                        visualizer.get_input_port())
    diagram = builder.Build()
    diagram.set_name(f"{scenario.plant}_{scenario.law_label()}")
    return BuiltDiagram(diagram, plant, controller, prefilter, loggers,
                        diff_filter, observer)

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

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, OutputPort
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    Demultiplexer,
    LogVectorOutput,
    MatrixGain,
    Saturation,
    VectorLogSink,
)

from drake_flex.blocks import (
    SecondOrderPrefilter,
    SineReference,
    StepDisturbance,
    StepReference,
)
from drake_flex.controllers import (
    ComputedTorqueController,
    DynamicController,
    LocalizationController,
    PdController,
)
from drake_flex.filters import DifferentiatingFilter
from drake_flex.plants import (
    FlexibleLinkPlant,
    RigidFlexibleTwoLinkPlant,
    RigidTwoLinkPlant,
)
from drake_flex.scenario import Scenario


@dataclasses.dataclass
class BuiltDiagram:
    """The built diagram and handles to the systems a run needs."""

    diagram: Diagram
    plant: object
    controller: object
    prefilter: SecondOrderPrefilter | None
    loggers: dict[str, VectorLogSink]
    filter: DifferentiatingFilter | None = None


def make_plant(scenario: Scenario):
    """The plant system the scenario selects.

    For ``rigid-dynamic`` (thesis 4.4) the controlled output is the joint
    angle, y = q: the plant's alpha is set to 0.
    """
    params = copy.deepcopy(scenario.plant_params())
    if scenario.controller == "rigid-dynamic":
        params.alpha = 0.0 if scenario.plant == "flex1" else [0.0, 0.0]
    if scenario.plant == "rigid2":
        return RigidTwoLinkPlant(params)
    Plant = {"flex1": FlexibleLinkPlant,
             "flex2": RigidFlexibleTwoLinkPlant}.get(scenario.plant)
    if Plant is not None:
        plant = Plant(params, scenario.n_modes)
        change = scenario.payload_change
        if change.time is not None:  # kept by scalar conversion's copies
            plant.payload_change = (change.time, plant.model.with_payload(
                change.mass, change.inertia))
        return plant
    raise ValueError(f"unknown plant {scenario.plant!r}")


def controller_model(scenario: Scenario, plant):
    """The model a model-based law uses: the plant's own object, or a copy
    with the scenario's deliberate payload error or fewer modes."""
    err = scenario.model_error
    if not hasattr(plant.model, "link") or (
            err.payload_mass_scale == 1.0 and err.payload_inertia_scale == 1.0
            and err.n_modes in (None, plant.model.n_modes)):
        return plant.model
    params = copy.deepcopy(plant.model.params)
    params.beam.payload_mass *= err.payload_mass_scale
    params.beam.payload_inertia *= err.payload_inertia_scale
    n_modes = plant.model.n_modes if err.n_modes is None else err.n_modes
    return type(plant.model)(params, n_modes)


def make_controller(scenario: Scenario, plant):
    """The controller system the scenario selects, using the plant's model
    (or the deliberately wrong one of ``scenario.model_error``)."""
    if scenario.controller == "pd":
        cfg = scenario.pd
        gravity_model = plant.model if cfg.gravity_compensation else None
        return PdController(
            kp=cfg.kp, kd=cfg.kd, gravity_model=gravity_model,
            num_joints=plant.model.n_u,
        )
    if scenario.controller == "ct":
        return ComputedTorqueController(
            controller_model(scenario, plant), kp=scenario.ct.kp,
            kd=scenario.ct.kd,
        )
    if scenario.controller == "loc":
        cfg = scenario.loc
        return LocalizationController(
            plant.model, K=cfg.K, Td=cfg.Td, xi=cfg.xi,
            accordance=cfg.accordance,
        )
    if scenario.controller in ("dynamic", "rigid-dynamic"):
        cfg = scenario.dynamic
        mu, K0, filter_mu = cfg.mu, cfg.K0, cfg.filter_mu
        if scenario.controller == "rigid-dynamic":
            # designed on the rigid model: deflections frozen (delta = 0),
            # K0 = B_rigid^-1 = the joint block of M at the zero
            # configuration (for flex2 this is rigid2 with the same masses),
            # and the rigid arm's filter rule
            n = plant.model.n_u
            K0 = np.asarray(plant.model.mass_matrix(
                np.zeros(plant.model.n_q)), float)[:n, :n]
            mu, filter_mu = cfg.rigid_design_mu()
        model = controller_model(scenario, plant)
        gravity_model = (model if cfg.gravity_compensation
                         and scenario.plant_params().gravity else None)
        return DynamicController(
            K1=cfg.K1, mu=mu, D1=cfg.D1, D0=cfg.D0, K0=K0,
            model=model, nominal_q=cfg.nominal_q, Td=cfg.Td,
            xi=cfg.xi, b1=cfg.b1, b0=cfg.b0, check_fast=scenario.controller
            == "dynamic", filter_mu=filter_mu, filter_d=cfg.filter_d,
            acceleration=cfg.acceleration, gravity_model=gravity_model,
        )
    raise ValueError(f"unknown controller {scenario.controller!r}")


def _joint_state(builder: DiagramBuilder, plant, scenario: Scenario):
    """The state a joint-space law needs: the full state for rigid arms and
    model-based laws; [q_joints, qd_joints] (a MatrixGain) for PD on the
    hub angles of a flexible arm."""
    model = plant.model
    if model.n_q == model.n_u or scenario.controller != "pd":
        return plant.GetOutputPort("state")
    n, nq = model.n_u, model.n_q
    P = np.zeros((2 * n, 2 * nq))
    P[:n, :n] = np.eye(n)
    P[n:, nq:nq + n] = np.eye(n)
    proj = builder.AddNamedSystem("joint_state", MatrixGain(P))
    builder.Connect(plant.GetOutputPort("state"), proj.get_input_port(0))
    return proj.get_output_port(0)


def make_filter(scenario: Scenario, n: int,
                controller=None) -> DifferentiatingFilter | None:
    """The differentiating filter the controller needs, if any (for the
    dynamic controller, with the filter_mu of its design)."""
    if scenario.controller == "loc":
        return DifferentiatingFilter(n, scenario.loc.filter_mu,
                                     scenario.loc.filter_d)
    if (scenario.controller in ("dynamic", "rigid-dynamic")
            and scenario.dynamic.acceleration == "filter"):
        return DifferentiatingFilter(n, controller.design.filter_mu,
                                     scenario.dynamic.filter_d)
    return None


def _add_reference(
    builder: DiagramBuilder, scenario: Scenario, loggers: dict, period: float
) -> tuple[OutputPort, SecondOrderPrefilter | None]:
    ref = scenario.reference
    n = scenario.num_joints()
    if ref.kind == "sine":
        source = builder.AddSystem(SineReference(ref.amplitude, ref.frequency))
        return source.get_output_port(0), None
    if not ref.prefilter.enabled:
        source = builder.AddSystem(StepReference(ref.target))
        return source.get_output_port(0), None
    target = builder.AddNamedSystem(
        "target", ConstantVectorSource(np.asarray(ref.target, float))
    )
    prefilter = builder.AddNamedSystem(
        "prefilter",
        SecondOrderPrefilter(ref.prefilter.T, ref.prefilter.d, n),
    )
    builder.Connect(target.get_output_port(0), prefilter.get_input_port(0))
    loggers["command"] = LogVectorOutput(
        target.get_output_port(0), builder, period
    )
    return prefilter.get_output_port(0), prefilter


def build_diagram(scenario: Scenario, meshcat=None) -> BuiltDiagram:
    """Wire plant, controller, reference, saturation and disturbance; with
    a ``meshcat`` instance, also an ``ArmVisualizer`` drawing the arm."""
    period = scenario.log_period
    builder = DiagramBuilder()
    loggers: dict[str, VectorLogSink] = {}
    plant = builder.AddNamedSystem("plant", make_plant(scenario))
    controller = builder.AddNamedSystem(
        "controller", make_controller(scenario, plant)
    )
    n = plant.model.n_u
    reference, prefilter = _add_reference(builder, scenario, loggers, period)
    diff_filter = make_filter(scenario, n, controller)
    sources = {
        "reference": reference,
        "estimated_state": _joint_state(builder, plant, scenario),
        "controlled_output": plant.GetOutputPort("controlled_output"),
        "yddot": plant.GetOutputPort("controlled_acceleration"),
    }
    if diff_filter is not None:
        builder.AddNamedSystem("differentiating_filter", diff_filter)
        split = builder.AddNamedSystem("output_split", Demultiplexer([n, n]))
        builder.Connect(plant.GetOutputPort("controlled_output"),
                        split.get_input_port(0))
        builder.Connect(split.get_output_port(0),
                        diff_filter.GetInputPort("y"))
        sources["estimate"] = diff_filter.GetOutputPort("estimate")
        sources["yddot"] = diff_filter.GetOutputPort("yddot_hat")
        loggers["estimate"] = LogVectorOutput(
            diff_filter.GetOutputPort("estimate"), builder, period
        )
    for i in range(controller.num_input_ports()):
        port = controller.get_input_port(i)
        builder.Connect(sources[port.get_name()], port)

    torque = controller.GetOutputPort("actuation")
    if scenario.saturation.enabled:
        limit = np.asarray(scenario.saturation.limit, float)
        saturation = builder.AddNamedSystem(
            "saturation", Saturation(-limit, limit)
        )
        builder.Connect(torque, saturation.get_input_port(0))
        torque = saturation.get_output_port(0)

    if any(scenario.disturbance.torque):
        disturbance = builder.AddSystem(
            StepDisturbance(
                scenario.disturbance.torque, scenario.disturbance.start_time
            )
        )
        adder = builder.AddNamedSystem("actuation_adder", Adder(2, n))
        builder.Connect(torque, adder.get_input_port(0))
        builder.Connect(
            disturbance.get_output_port(0), adder.get_input_port(1)
        )
        builder.Connect(
            adder.get_output_port(0), plant.GetInputPort("actuation")
        )
        loggers["disturbance"] = LogVectorOutput(
            disturbance.get_output_port(0), builder, period
        )
    else:
        builder.Connect(torque, plant.GetInputPort("actuation"))

    loggers["torque"] = LogVectorOutput(torque, builder, period)
    loggers["reference"] = LogVectorOutput(reference, builder, period)
    for name in ("state", "controlled_output", "tip_position", "tip_angle"):
        loggers[name] = LogVectorOutput(
            plant.GetOutputPort(name), builder, period
        )
    for name, logger in loggers.items():
        logger.set_name(f"log_{name}")
    if meshcat is not None:
        from drake_flex.visualization import ArmVisualizer

        visualizer = builder.AddNamedSystem(
            "visualizer", ArmVisualizer(meshcat, plant.model))
        builder.Connect(plant.GetOutputPort("state"),
                        visualizer.get_input_port(0))
    diagram = builder.Build()
    diagram.set_name(f"{scenario.plant}_{scenario.controller}")
    return BuiltDiagram(diagram, plant, controller, prefilter, loggers,
                        diff_filter)

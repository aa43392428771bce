"""A scenario whose joints follow a recorded motion (``input.kind``
motion, ``controller: open_loop``) as a Drake Diagram:

    recorded angles (cubic hold, [q, q', q'']) --> PrescribedJointsArm

The arm's flexible coordinates answer the motion
(drake_flex.systems.prescribed); the torque the motion takes is logged as
``torque``, the motion as ``reference``, and the arm's outputs as a
plant's (``state``, ``controlled_output``, ``tip_position``,
``tip_angle``). The actuators are not between: the motion is given at the
joints (a motor's rotor inertia is in the logged torque).
"""

from __future__ import annotations

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from drake_flex.scenario import Scenario


def build_prescribed(scenario: Scenario, make_plant, meshcat=None):
    """The diagram of the module doc, its arm and its loggers by name
    (``make_plant``: drake_flex.diagram's, whose model the arm uses)."""
    from drake_flex.systems.prescribed import PrescribedJointsArm
    from drake_flex.systems.recorded import recorded_input

    builder = DiagramBuilder()
    model = make_plant(scenario).model
    arm = builder.AddNamedSystem("plant", PrescribedJointsArm(model))
    motion = builder.AddSystem(recorded_input(scenario.input,
                                              "joint_motion", derivatives=2))
    builder.Connect(motion.get_output_port(), arm.get_input_port(0))
    period = scenario.log_period
    loggers = {"reference": LogVectorOutput(motion.get_output_port(),
                                            builder, period),
               "torque": LogVectorOutput(arm.GetOutputPort("actuation"),
                                         builder, period)}
    for name in ("state", "controlled_output", "tip_position", "tip_angle"):
        loggers[name] = LogVectorOutput(arm.GetOutputPort(name), builder,
                                        period)
    for name, logger in loggers.items():
        logger.set_name(f"log_{name}")
    if meshcat is not None:
        from drake_flex.systems.visualization import ArmVisualizer

        visualizer = builder.AddNamedSystem("visualizer",
                                            ArmVisualizer(meshcat, model))
        builder.Connect(arm.GetOutputPort("state"),
                        visualizer.get_input_port())
    diagram = builder.Build()
    diagram.set_name(f"{scenario.plant}_prescribed_motion")
    return diagram, arm, loggers


__all__ = ["build_prescribed"]

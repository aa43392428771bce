"""The scenario's reference source in a diagram: a step, a sine, a
spin-up or a recorded table (input.kind reference), through the
second-order prefilter and the input shaper where the scenario asks for
them (drake_flex.diagram wires it to the law)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_flex.scenario import Scenario
from drake_flex.systems.blocks import (
    SecondOrderPrefilter,
    SineReference,
    SpinUpReference,
    StepReference,
)


def add_reference(
    builder: DiagramBuilder, scenario: Scenario, loggers: dict, period: float,
    build=None,
) -> tuple[OutputPort, SecondOrderPrefilter | None]:
    """The scenario's reference source in ``builder``: its ``reference``
    port and the prefilter (None without one; its command is logged in
    ``loggers`` every ``period`` s). ``build``: drake_flex.diagram's
    build_diagram, for an input shaper whose mode is the loop's own."""
    ref = scenario.reference
    n = scenario.num_joints()
    if scenario.input.file is not None and scenario.input.kind == "reference":
        from drake_flex.systems.recorded import recorded_input

        source = builder.AddSystem(recorded_input(
            scenario.input, "reference", derivatives=2))
        return source.get_output_port(), None
    if ref.kind == "sine":
        source = builder.AddSystem(SineReference(ref.amplitude, ref.frequency))
        return source.get_output_port(), None
    if ref.kind == "spin_up":
        source = builder.AddSystem(SpinUpReference(ref.spin_rate,
                                                   ref.spin_time, n))
        return source.get_output_port(), None
    shaped = _shaped_step(scenario, build)
    if not ref.prefilter.enabled and shaped is None:
        source = builder.AddSystem(StepReference(ref.target))
        return source.get_output_port(), None
    if not ref.prefilter.enabled:  # the staircase is the reference
        builder.AddSystem(shaped)
        loggers["command"] = LogVectorOutput(
            shaped.GetOutputPort("command"), builder, period)
        return shaped.GetOutputPort("reference"), None
    target = builder.AddNamedSystem(
        "target", shaped or
        ConstantVectorSource(np.asarray(ref.target, float)))
    prefilter = builder.AddNamedSystem(
        "prefilter",
        SecondOrderPrefilter(ref.prefilter.T, ref.prefilter.d, n),
    )
    command = target.GetOutputPort("command") if shaped else \
        target.get_output_port()
    builder.Connect(command, prefilter.get_input_port())
    loggers["command"] = LogVectorOutput(command, builder, period)
    return prefilter.get_output_port(), prefilter


def _shaped_step(scenario: Scenario, build):
    """The shaped step of ``reference.shaper`` (None without one), from
    the initial joint angles to the target; its mode, where the scenario
    leaves it null, is the closed loop's first flexible mode."""
    shaper = scenario.reference.shaper
    if shaper.kind == "none":
        return None
    from drake_flex.models.shaping import design
    from drake_flex.systems.shaped_reference import ShapedStepReference

    omega, zeta = shaper.frequency, shaper.damping
    if omega is None or zeta is None:
        from drake_flex.linearize import flexible_mode_of, unshaped

        plain = unshaped(scenario)
        if build is None:
            raise ValueError("reference.shaper needs its frequency and "
                             "damping, or the loop to find them in")
        found = flexible_mode_of(build(plain), plain)
        omega = found[0] if omega is None else omega
        zeta = found[1] if zeta is None else zeta
    n = scenario.num_joints()
    start = np.zeros(n)
    q0 = scenario.initial_condition.q
    start[:min(n, len(q0))] = q0[:n]
    return ShapedStepReference(
        scenario.reference.target,
        design(shaper.kind, omega, zeta, shaper.tolerance), start)

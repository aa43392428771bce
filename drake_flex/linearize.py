"""The built closed loop at its start and at its equilibrium, and Drake's
linearisation about either: what a run, the analysis and the diagram's
own construction share (the input shaper's default mode is the closed
loop's first flexible mode, drake_flex.diagram). It takes a
BuiltDiagram and builds none, so the diagram may use it."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np
from pydrake.forwarddiff import jacobian
from pydrake.systems.framework import (
    InputPortIndex,
    InputPortSelection,
    OutputPortIndex,
    OutputPortSelection,
)
from pydrake.systems.primitives import FirstOrderTaylorApproximation

from drake_flex.systems.linear import modes

if TYPE_CHECKING:
    from drake_flex.diagram import BuiltDiagram
    from drake_flex.scenario import Scenario


def initial_state(built: BuiltDiagram, scenario: Scenario) -> np.ndarray:
    """The diagram's continuous state at the start (``initialize``)."""
    context = built.diagram.CreateDefaultContext()
    initialize(built, scenario, context)
    return context.get_continuous_state_vector().CopyToVector()


def initialize(built: BuiltDiagram, scenario: Scenario, context) -> None:
    """Initial state: the scenario's q, v; prefilter and filter at rest at
    the initial output; the dynamic law at v = v' = 0."""
    plant = built.plant
    plant_context = plant.GetMyMutableContextFromRoot(context)
    ic = scenario.initial_condition
    nq = plant.model.n_q
    q0 = np.zeros(nq)
    v0 = np.zeros(nq)
    q0[: len(ic.q)] = ic.q
    v0[: len(ic.v)] = ic.v
    x0 = np.concatenate([q0, v0])
    flexible_part = getattr(plant, "flexible_part", None)
    if flexible_part is not None:  # the joints' motion is prescribed
        x0 = flexible_part(x0)
    plant_context.SetContinuousState(x0)
    if built.prefilter is not None:
        built.prefilter.set_initial_output(
            built.prefilter.GetMyMutableContextFromRoot(context),
            q0[: plant.model.n_u],
        )
    n = plant.model.n_u
    output = plant.GetOutputPort("controlled_output").Eval(plant_context)
    if built.filter is not None:
        built.filter.set_initial_output(
            built.filter.GetMyMutableContextFromRoot(context), output[:n])
    if built.observer is not None:  # the estimate starts at the arm's
        built.observer.set_estimate(  # joints, at rest, undeflected
            built.observer.GetMyMutableContextFromRoot(context),
            observer_start(built.observer.model, q0, v0))
    ctrl = built.controller
    state_at = getattr(ctrl, "state_at", None)
    if state_at is not None:  # v = v' = 0 in the law's own realization
        ctrl.set_law_state(ctrl.GetMyMutableContextFromRoot(context),
                           state_at(np.zeros(n), np.zeros(n), output[n:]))
    hold_outputs(built, context)


def observer_start(model, q0: np.ndarray, v0: np.ndarray) -> np.ndarray:
    """The observer's initial estimate on its ``model``: the arm's state
    where the model has the arm's coordinates, else its joints only."""
    nq, n = model.n_q, model.n_u
    if q0.size == nq:
        return np.concatenate([q0, v0])
    x = np.zeros(2 * nq)
    x[:n], x[nq:nq + n] = q0[:n], v0[:n]
    return x


def hold_outputs(built: BuiltDiagram, context) -> None:
    """A sampled law's held torque at its output for the state of
    ``context`` (drake_flex.systems.sampling.Sampling.hold_output)."""
    hold = getattr(built.controller, "hold_output", None)
    if hold is not None:
        hold(built.controller.GetMyMutableContextFromRoot(context))


def static_equilibrium(built: BuiltDiagram, target: np.ndarray):
    """(q, u) with y(q) = target and the beam at rest under gravity:
    Newton on [y(q) - target; K delta + G_delta(q)] = 0."""
    model = built.plant.model
    n, nq = model.n_u, model.n_q

    def residual(q):
        y = model.controlled_output(np.concatenate([q, 0.0 * q]))[:n]
        statics = (np.asarray(model.gravity(q))
                   + (model.elastic_forces(q) if nq > n else 0.0 * q))
        return np.concatenate([y - target, statics[n:]])

    q = np.zeros(nq)
    q[:n] = target
    for _ in range(50):
        r = np.asarray(residual(q), float)
        if np.max(np.abs(r)) < 1e-13:
            break
        q = q - np.linalg.solve(jacobian(residual, q), r)
    statics = np.asarray(model.gravity(q), float)
    if nq > n:
        statics = statics + model.elastic_forces(q)
    return q, statics[:n]


def set_equilibrium(built: BuiltDiagram, scenario: Scenario,
                    context) -> None:
    """The diagram's state at the step's target: the plant at its static
    equilibrium, filter and prefilter at rest there, the law holding the
    static torque."""
    plant, n = built.plant, built.plant.model.n_u
    target = np.asarray(scenario.reference.target, float)[:n]
    q, u = static_equilibrium(built, target)
    nq = plant.model.n_q
    plant.GetMyMutableContextFromRoot(context).SetContinuousState(
        np.concatenate([q, np.zeros(nq)]))
    if built.filter is not None:
        built.filter.set_initial_output(
            built.filter.GetMyMutableContextFromRoot(context), target)
    if built.prefilter is not None:
        built.prefilter.set_initial_output(
            built.prefilter.GetMyMutableContextFromRoot(context), target)
    ctrl = built.controller
    hold = getattr(ctrl, "hold_equilibrium", None)
    if hold is not None:  # a law with an observer: its estimate at rest
        hold(context, np.concatenate([q, np.zeros(nq)]))
    ctrl_context = ctrl.GetMyMutableContextFromRoot(context)
    if hasattr(ctrl, "K0") and hasattr(ctrl, "state_at"):
        # u = K0 v + (the law's gravity term) holds the static torque
        u0 = ctrl.actuation_value(ctrl_context, np.zeros(2 * n))
        v = np.linalg.solve(ctrl.K0, u - u0)
        ctrl.set_law_state(ctrl_context,
                           ctrl.state_at(v, np.zeros(n), np.zeros(n)))
    hold_outputs(built, context)


def check_about(scenario: Scenario, about: str) -> None:
    """``about`` is ``final`` (a step's equilibrium) or ``start``."""
    if about not in ("final", "start"):
        raise ValueError(f"about must be final or start, got {about!r}")
    if about == "final" and scenario.reference.kind != "step":
        raise ValueError("about=final needs a step reference (a sine has "
                         "no final equilibrium); use about=start")


def linearize_built(built: BuiltDiagram, scenario: Scenario,
                    about: str = "final", loop_input: bool = False):
    """Drake's LinearSystem of the built diagram about ``final`` or
    ``start`` (drake_flex.analysis.closed_loop.linearize_closed_loop, which
    builds it; ``loop_input``: from the exported torque to the plant's
    input)."""
    check_about(scenario, about)
    context = built.diagram.CreateDefaultContext()
    if context.num_discrete_state_groups() and \
            context.num_continuous_states():
        raise ValueError(
            f"the {scenario.law_label()} loop samples its law (discrete "
            "states beside the arm's continuous ones): Drake linearises "
            "continuous or discrete systems, not both; analyse a sampled "
            "loop by its one-period map (control.sample_period's design "
            "report)")
    if loop_input:
        built.diagram.get_input_port(0).FixValue(
            context, np.zeros(built.plant.model.n_u))
    initialize(built, scenario, context)
    if about == "final":
        set_equilibrium(built, scenario, context)
        xdot = built.diagram.EvalTimeDerivatives(context).CopyToVector()
        if np.max(np.abs(xdot)) > 1e-6:
            raise ValueError(
                "the law does not hold the step's target at rest (state "
                f"derivatives up to {np.max(np.abs(xdot)):.3g}): linearise "
                "about the start instead")
    ports = ((InputPortIndex(0), OutputPortIndex(0)) if loop_input else
             (InputPortSelection.kNoInput, OutputPortSelection.kNoOutput))
    linear = FirstOrderTaylorApproximation(built.diagram, context, *ports)
    return linear


def first_flexible_pole(linear, model) -> complex:
    """The pole (upper half-plane) of the linearised closed loop
    ``linear`` nearest ``model``'s first hub-free natural frequency."""
    if model.n_q == model.n_u:
        raise ValueError("reference.shaper needs a flexible arm's mode, or "
                         "its frequency and damping")
    omega_1 = modes(model).free[0]
    poles = np.linalg.eigvals(linear.A())
    pairs = poles[poles.imag > 1e-9]
    if pairs.size == 0:
        raise ValueError("the closed loop has no oscillatory mode to "
                         "shape; give reference.shaper.frequency")
    return complex(pairs[np.argmin(np.abs(np.abs(pairs) - omega_1))])


def unshaped(scenario: Scenario) -> Scenario:
    """``scenario`` with its shaper off."""
    reference = dataclasses.replace(
        scenario.reference,
        shaper=dataclasses.replace(scenario.reference.shaper, kind="none"))
    return dataclasses.replace(scenario, reference=reference)


def flexible_mode_of(built: BuiltDiagram,
                     scenario: Scenario) -> tuple[float, float]:
    """(omega_n [rad/s], zeta) of the built (unshaped) loop's pole pair
    nearest the arm's first hub-free natural frequency, about the step's
    target."""
    pole = first_flexible_pole(linearize_built(built, scenario, "final"),
                               built.plant.model)
    return float(abs(pole)), float(-pole.real / abs(pole))

"""A scenario's closed loop linearised by Drake, and its reference model.

``linearize_closed_loop`` takes the whole diagram of a scenario (plant,
controller, filter, prefilter) to Drake's ``FirstOrderTaylorApproximation``
about its final equilibrium (the output at the step's target, the beam at
its static deflection, the controller holding the static torque) or about
the initial state. ``closed_loop_poles`` splits the poles into

- slow: for each pole of the target (the reference model of the dynamic
  and localization laws, the error dynamics of computed torque), the
  nearest one left (for the dynamic controller the slow subsystem 4.48,
  which D0 = 0 makes the reference model),
- fast: the fast subsystem 4.38 and the filter, at least a tenth of the
  fast time scale sqrt(K1) / mu,
- internal: the rest (the zero dynamics, the prefilter),

beside the reference model's own poles. A double pole (xi = 1) splits as
the square root of a perturbation, so the slow poles are compared with
the reference model through their characteristic polynomial.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from pydrake.forwarddiff import jacobian
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import (
    DiagramBuilder,
    InputPortIndex,
    InputPortSelection,
    OutputPortIndex,
    OutputPortSelection,
)
from pydrake.systems.primitives import (
    FirstOrderTaylorApproximation,
    LinearSystem,
    TrajectorySource,
)
from pydrake.trajectories import PiecewisePolynomial

from drake_flex.diagram import BuiltDiagram, build_diagram
from drake_flex.scenario import Scenario

FAST_FRACTION = 0.1


@dataclasses.dataclass
class ClosedLoopPoles:
    """The closed loop's poles [1/s], split (see the module docstring)."""

    poles: np.ndarray
    slow: np.ndarray
    fast: np.ndarray
    internal: np.ndarray
    reference: np.ndarray
    about: str
    built: BuiltDiagram | None = None

    @property
    def stable(self) -> bool:
        return bool(np.max(self.poles.real) < 0.0)

    def slow_polynomial_error(self) -> float:
        """Largest relative difference between the coefficients of the slow
        poles' characteristic polynomial and the reference model's."""
        ours = np.real(np.poly(self.slow))
        ref = np.real(np.poly(self.reference))
        if not self.reference.size:
            return math.nan
        return float(np.max(np.abs(ours - ref) / np.abs(ref)))

    def slow_pole_error(self) -> float:
        """Largest relative distance of a slow pole from the reference
        model's pole (sensitive as sqrt for a double pole)."""
        if not self.reference.size:
            return math.nan
        ref = self.reference[0]
        return float(np.max(np.abs(self.slow - ref)) / abs(ref))


def target_poles(scenario: Scenario, n: int) -> np.ndarray:
    """The poles a law is designed to give its output (its kind's
    ``target_poles``: the reference model of dynamic and loc, the error
    dynamics s^2 + kd s + kp of ct); none for a law without (PD)."""
    kind = scenario.law_kind()
    if kind.target_poles is None:
        return np.array([], complex)
    return np.asarray(kind.target_poles(scenario.law_config(), n), complex)


def _static_equilibrium(built: BuiltDiagram, target: np.ndarray):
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


def _set_equilibrium(built: BuiltDiagram, scenario: Scenario,
                     context) -> None:
    plant, n = built.plant, built.plant.model.n_u
    target = np.asarray(scenario.reference.target, float)[:n]
    q, u = _static_equilibrium(built, target)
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
    if ctrl_context.num_continuous_states() == 2 * n and hasattr(ctrl, "K0"):
        # u = K0 v + (the law's gravity term) holds the static torque
        ctrl_context.SetContinuousState(np.zeros(2 * n))
        u0 = ctrl.GetOutputPort("actuation").Eval(ctrl_context)
        v = np.linalg.solve(ctrl.K0, u - u0)
        ctrl_context.SetContinuousState(
            ctrl.state_at(v, np.zeros(n), np.zeros(n)))


def linearize_closed_loop(scenario: Scenario, about: str = "final",
                          loop_input: bool = False):
    """(LinearSystem, BuiltDiagram) of the scenario's whole diagram,
    linearised by Drake about ``final`` (the step's equilibrium) or
    ``start`` (the initial state). ``loop_input``: with the loop broken at
    the plant's input (``build_diagram``'s exported torque), as the
    system from that torque to the plant's input (the input
    sensitivity)."""
    from drake_flex.run import initialize

    if about not in ("final", "start"):
        raise ValueError(f"about must be final or start, got {about!r}")
    if about == "final" and scenario.reference.kind != "step":
        raise ValueError("about=final needs a step reference (a sine has "
                         "no final equilibrium); use about=start")
    built = build_diagram(scenario, loop_input=loop_input)
    context = built.diagram.CreateDefaultContext()
    if loop_input:
        built.diagram.get_input_port(0).FixValue(
            context, np.zeros(built.plant.model.n_u))
    initialize(built, scenario, context)
    if about == "final":
        _set_equilibrium(built, scenario, context)
        xdot = built.diagram.EvalTimeDerivatives(context).CopyToVector()
        if np.max(np.abs(xdot)) > 1e-6:
            raise ValueError(
                "the law does not hold the step's target at rest (state "
                f"derivatives up to {np.max(np.abs(xdot)):.3g}): linearise "
                "about the start instead")
    ports = ((InputPortIndex(0), OutputPortIndex(0)) if loop_input else
             (InputPortSelection.kNoInput, OutputPortSelection.kNoOutput))
    linear = FirstOrderTaylorApproximation(built.diagram, context, *ports)
    return linear, built


def closed_loop_poles(scenario: Scenario,
                      about: str = "final") -> ClosedLoopPoles:
    """The linearised closed loop's poles, split into slow, fast and
    internal beside the reference model's."""
    linear, built = linearize_closed_loop(scenario, about)
    poles = np.linalg.eigvals(linear.A())
    n = built.plant.model.n_u
    reference = target_poles(scenario, n)
    slow = np.array([], complex)
    rest = poles
    if reference.size:  # each target pole takes the nearest one left
        free = list(range(poles.size))
        take = []
        for p in reference:
            k = min(free, key=lambda i: abs(poles[i] - p))
            free.remove(k)
            take.append(k)
        slow, rest = poles[take], poles[free]
    ctrl = built.controller
    if hasattr(ctrl, "mu") and hasattr(ctrl, "K1"):
        fast_scale = FAST_FRACTION * math.sqrt(float(np.min(ctrl.K1))) \
            / ctrl.mu
    else:
        fast_scale = math.inf
    fast = rest[np.abs(rest) >= fast_scale]
    internal = rest[np.abs(rest) < fast_scale]

    def by_size(p):
        return p[np.argsort(np.abs(p))]

    return ClosedLoopPoles(by_size(poles), by_size(slow), by_size(fast),
                           by_size(internal), reference, about, built)


def reference_model_response(t: np.ndarray, r: np.ndarray, rdot: np.ndarray,
                             y0: float, ydot0: float, Td: float = 1.0,
                             xi: float = 1.0, b1: float = 2.0,
                             b0: float = 1.0,
                             accuracy: float = 1e-10) -> np.ndarray:
    """y_m(t) of Td^2 y'' + 2 xi Td y' + y = b1 r' + b0 r (3.30) driven by
    the sampled r, r' (first-order hold) from y_m(0) = y0, y_m'(0) = ydot0:
    Drake's LinearSystem under the Simulator, sampled at ``t``."""
    A = np.array([[0.0, 1.0], [-1.0 / Td**2, -2.0 * xi / Td]])
    B = np.array([[0.0, 0.0], [b0 / Td**2, b1 / Td**2]])
    builder = DiagramBuilder()
    source = builder.AddSystem(TrajectorySource(
        PiecewisePolynomial.FirstOrderHold(t, np.vstack([r, rdot]))))
    model = builder.AddSystem(LinearSystem(A, B, np.eye(2),
                                           np.zeros((2, 2))))
    builder.Connect(source.get_output_port(0), model.get_input_port(0))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    model.GetMyMutableContextFromRoot(context).SetContinuousState(
        [y0, ydot0])
    integrator = simulator.get_mutable_integrator()
    integrator.set_target_accuracy(accuracy)
    out = np.empty(t.size)
    out[0] = y0
    for k in range(1, t.size):
        simulator.AdvanceTo(t[k])
        out[k] = model.GetMyContextFromRoot(
            context).get_continuous_state_vector()[0]
    return out


def reference_model_deviation(result, after: float = 0.5) -> list[float]:
    """Per output, max |y - y_m| after ``after`` seconds of a dynamic
    controller's run (y_m from the run's own r, r' and initial output)."""
    cfg = result.scenario.dynamic
    t, y = result.signals["controlled_output"]
    n = y.shape[0] // 2
    t_ref, ref = result.signals["reference"]
    k = min(t.size, t_ref.size)
    out = []
    for i in range(n):
        y_m = reference_model_response(
            t[:k], ref[i, :k], ref[n + i, :k], y[i, 0], y[n + i, 0],
            cfg.Td, cfg.xi, cfg.b1, cfg.b0)
        late = t[:k] >= after
        out.append(float(np.max(np.abs(y[i, :k][late] - y_m[late]))))
    return out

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
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import (
    DiagramBuilder,
)
from pydrake.systems.primitives import (
    LinearSystem,
    TrajectorySource,
)
from pydrake.trajectories import PiecewisePolynomial

from drake_flex.diagram import BuiltDiagram, build_diagram
from drake_flex.linearize import check_about, linearize_built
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


def linearize_closed_loop(scenario: Scenario, about: str = "final",
                          loop_input: bool = False):
    """(LinearSystem, BuiltDiagram) of the scenario's whole diagram,
    linearised by Drake about ``final`` (the step's equilibrium) or
    ``start`` (the initial state). ``loop_input``: with the loop broken at
    the plant's input (``build_diagram``'s exported torque), as the
    system from that torque to the plant's input (the input
    sensitivity)."""
    check_about(scenario, about)
    built = build_diagram(scenario, loop_input=loop_input)
    return linearize_built(built, scenario, about, loop_input), built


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

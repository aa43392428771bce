"""Linear-quadratic regulation of an arm about its target, from Drake's
``Linearize`` and ``LinearQuadraticRegulator``.

About the target configuration (joints at r, the beam in its static
equilibrium delta_eq, at rest, u0 the torques that hold it), the model is
x' = A dx + B du. The regulator minimises the integral of dx^T Q dx +
du^T R du, Q = diag(q_joint per joint, q_deflection per mode, q_rate per
rate), and the law is

    u = u0 - K (x - x_ref),  x_ref = [r, delta_eq, rdot, 0],

with r, rdot from the ``reference`` input ([r, rdot, rddot]), so that a
prefiltered step is followed, not only regulated. The design may use a
model other than the plant's (``model_error``).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.systems.controllers import LinearQuadraticRegulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    AffineSystem,
    DiscreteTimeDelay,
    Multiplexer,
    ZeroOrderHold,
)

from drake_flex.systems.linear import PlantLinearization, linearize_plant


@dataclasses.dataclass
class LqrDesign:
    """The regulator: K (n_u x 2 n_q), the Riccati solution S, the
    linearisation it was designed on, Q and R."""

    K: np.ndarray
    S: np.ndarray
    linear: PlantLinearization
    Q: np.ndarray
    R: np.ndarray

    @property
    def closed_loop_poles(self) -> np.ndarray:
        """eig(A - B K) of the design's linear model."""
        return np.linalg.eigvals(self.linear.A - self.linear.B @ self.K)


def weights(model, q_joint, q_deflection: float, q_rate: float,
            r) -> tuple[np.ndarray, np.ndarray]:
    """Q over [joints, modes, their rates] and R over the torques."""
    n, m = model.n_u, model.n_q - model.n_u
    q = np.concatenate([np.broadcast_to(np.asarray(q_joint, float), n),
                        np.full(m, float(q_deflection)),
                        np.full(model.n_q, float(q_rate))])
    return np.diag(q), np.diag(np.broadcast_to(np.asarray(r, float), n))


def design_plant(plant, model):
    """A plant integrating ``model`` (the law's, possibly wrong): the plant
    itself when the model is its own."""
    if model is plant.model:
        return plant
    return type(plant)(model=model)


def design_lqr(plant, model, target, Q: np.ndarray,
               R: np.ndarray) -> LqrDesign:
    """Drake's LQR on the linearisation of ``model``'s plant about
    ``target`` (the joints; the beam at its static equilibrium)."""
    linear = linearize_plant(design_plant(plant, model), target)
    try:
        K, S = LinearQuadraticRegulator(linear.A, linear.B, Q, R)
    except RuntimeError as err:  # Drake's Riccati solver gave up
        span = max(np.max(np.diag(Q)), np.max(np.diag(R))) / max(
            min(np.min(np.diag(Q)), np.min(np.diag(R))), 1e-300)
        raise ValueError(
            f"lqr: no regulator at these weights (they span {span:.1g}; "
            f"Drake: {str(err).splitlines()[0][:80]}): keep the weights "
            "within a few decades of each other") from None
    return LqrDesign(np.asarray(K), np.asarray(S), linear, Q, R)


def reference_selection(n_u: int, n_q: int) -> np.ndarray:
    """The matrix taking [r, rdot, rddot] to [r, 0, rdot, 0] (the joints'
    entries of the state)."""
    sel = np.zeros((2 * n_q, 3 * n_u))
    sel[:n_u, :n_u] = np.eye(n_u)
    sel[n_q:n_q + n_u, n_u:2 * n_u] = np.eye(n_u)
    return sel


def hold(builder: DiagramBuilder, port, sample_period: float | None,
         delay_periods: int = 0):
    """``port`` sampled and held every ``sample_period`` s (Drake's
    ``ZeroOrderHold``) and ``delay_periods`` samples late (its
    ``DiscreteTimeDelay``); ``port`` itself when continuous."""
    from drake_flex.systems.sampling import check_sampling

    h, d = check_sampling("lqr", sample_period, delay_periods)
    if h is None:
        return port
    size = port.size()
    held = builder.AddNamedSystem("hold", ZeroOrderHold(h, size))
    builder.Connect(port, held.get_input_port())
    if not d:
        return held.get_output_port()
    late = builder.AddNamedSystem("delay", DiscreteTimeDelay(h, d, size))
    builder.Connect(held.get_output_port(), late.get_input_port())
    return late.get_output_port()


def state_feedback(design: LqrDesign, name: str = "lqr",
                   sample_period: float | None = None,
                   delay_periods: int = 0):
    """The law as a Diagram of Drake primitives: inputs
    ``estimated_state`` (the state, or its estimate) and ``reference``,
    output ``actuation`` = u0 - K (x - x_ref). With a ``sample_period``
    h the torque is sampled and held by Drake's ``ZeroOrderHold`` (the
    continuous design's gain, emulated), ``delay_periods`` samples late
    by its ``DiscreteTimeDelay``."""
    lin, K = design.linear, design.K
    n_u, n_x = K.shape
    n_q = n_x // 2
    x_eq = np.concatenate([lin.q, np.zeros(n_q)])
    x_eq[:n_u] = 0.0  # the joints' part comes from the reference
    builder = DiagramBuilder()
    stack = builder.AddNamedSystem("stack", Multiplexer([n_x, 3 * n_u]))
    D = np.hstack([-K, K @ reference_selection(n_u, n_q)])
    law = builder.AddNamedSystem("gain", AffineSystem(
        np.zeros((0, 0)), np.zeros((0, n_x + 3 * n_u)), np.zeros(0),
        np.zeros((n_u, 0)), D, lin.u0 + K @ x_eq))
    builder.Connect(stack.get_output_port(), law.get_input_port())
    builder.ExportInput(stack.get_input_port(0), "estimated_state")
    builder.ExportInput(stack.get_input_port(1), "reference")
    builder.ExportOutput(hold(builder, law.get_output_port(), sample_period,
                              delay_periods), "actuation")
    diagram = builder.Build()
    diagram.set_name(name)
    diagram.regulator = design
    return diagram

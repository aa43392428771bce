"""LQG: the LQR law (drake_flex.systems.controllers.lqr) on the state estimated
by a steady-state Kalman filter from what a real arm measures: hub encoders
(the joint angles) and a strain gauge at the root of each flexible link,
each with white noise (a seeded, sampled Gaussian; ``SampledNoise``).

Sensors: y = C_m x + v with the encoders' rows e_j and the gauge's row
eps(0) = (h / 2) w''(0) = (h / 2) Phi''(0)^T delta / l^2 (h the link's
thickness). Noise of standard deviation sigma sampled every ``period``
seconds is white noise of intensity V = sigma^2 period. The process
noise is a torque disturbance of intensity ``process_noise`` per joint,
W = B diag(process_noise) B^T (plus 1e-9 of the identity to keep the
Riccati equation regular). Drake's ``SteadyStateKalmanFilter(A, C, W, V)``
gives L; the observer, linear about the target (x_eq, u0), is

    xhat' = A (xhat - x_eq) + B (u - u0) + L (y - C_m xhat),

starting from the arm's initial state at rest. Sampled every h s
(``sample_period``), the observer is its exact zero-order-hold
discretisation (a discrete ``AffineSystem``: e^(A_o h), Gamma B_o,
Gamma f_o, drake_flex.systems.sampling), reading the sensors and the
torque the law computes at each sample, and the torque is held (the
continuous design emulated; with ``delay_periods`` the applied torque
lags the one the observer reads).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.math import ContinuousAlgebraicRiccatiEquation
from pydrake.systems.estimators import SteadyStateKalmanFilter
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (
    Adder,
    AffineSystem,
    MatrixGain,
    Multiplexer,
)

from drake_flex.models.sensing import sensor_matrix
from drake_flex.systems.controllers.lqr import LqrDesign, hold, state_feedback
from drake_flex.systems.sampling import check_sampling, zoh_gamma


class SampledNoise(LeafSystem):
    """Gaussian white noise of standard deviation ``std`` (per entry),
    held for ``period`` seconds: sample k is drawn from numpy's generator
    seeded with (seed, k), so a run repeats exactly (output ``noise``)."""

    def __init__(self, std, period: float, seed: int = 0) -> None:
        super().__init__()
        self.std = np.asarray(std, float).copy()
        self.period, self.seed = float(period), int(seed)
        self.index = self.DeclareDiscreteState(self.sample(0))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("noise", self.index)

    def sample(self, k: int) -> np.ndarray:
        generator = np.random.default_rng((self.seed, k))
        return self.std * generator.standard_normal(self.std.size)

    def _update(self, context, discrete_state) -> None:
        k = int(round(context.get_time() / self.period)) + 1
        discrete_state.set_value(self.index, self.sample(k))


@dataclasses.dataclass
class LqgDesign:
    """The sensor matrix C_m, the noise intensities, the Kalman gain L
    and the steady-state error covariance P (the filter's Riccati
    equation by Drake's ContinuousAlgebraicRiccatiEquation), beside the
    regulator."""

    lqr: LqrDesign
    C: np.ndarray
    std: np.ndarray
    period: float
    W: np.ndarray
    V: np.ndarray
    L: np.ndarray
    P: np.ndarray


def design_lqg(lqr: LqrDesign, model, encoder_std: float,
               strain_std: float, period: float,
               process_noise: float) -> LqgDesign:
    """The Kalman filter for ``model``'s sensors about the LQR's target."""
    A, B = lqr.linear.A, lqr.linear.B
    C = sensor_matrix(model)
    std = np.concatenate([np.full(model.n_u, encoder_std),
                          np.full(C.shape[0] - model.n_u, strain_std)])
    V = np.diag(std**2 * period)
    W = B @ np.diag(np.full(model.n_u, process_noise)) @ B.T \
        + 1e-9 * np.eye(A.shape[0])
    try:
        L = np.asarray(SteadyStateKalmanFilter(A, C, W, V))
        P = ContinuousAlgebraicRiccatiEquation(A.T, C.T, W, V)  # the dual
    except RuntimeError as err:  # Drake's Riccati solver gave up
        raise ValueError(
            f"lqg: no steady-state Kalman filter at process_noise "
            f"{process_noise:.3g} (Drake: {str(err).splitlines()[0][:80]}): "
            "use a physical process_noise") from None
    return LqgDesign(lqr, C, std, period, W, V, L, P)


def lqg_controller(design: LqgDesign, x0, seed: int = 0,
                   noise: bool = True, sample_period: float | None = None,
                   delay_periods: int = 0):
    """The law with its sensors as one Diagram: inputs ``estimated_state``
    (the true state, which only the sensors read) and ``reference``;
    outputs ``actuation``, ``state_estimate`` and ``measurement``. Without
    ``noise`` the sensors read exactly (the same filter). Its
    ``hold_equilibrium(context, x)`` puts the filter's estimate at the
    plant's state x (for a linearisation about a rest)."""
    lin = design.lqr.linear
    A, B, C, L = lin.A, lin.B, design.C, design.L
    n_x, n_u = B.shape
    x_eq = np.concatenate([lin.q, np.zeros(n_x // 2)])
    builder = DiagramBuilder()
    sense = builder.AddNamedSystem("sensors", MatrixGain(C))
    measured = sense
    if noise:
        source = builder.AddNamedSystem(
            "sensor_noise", SampledNoise(design.std, design.period, seed))
        measured = builder.AddNamedSystem("measured", Adder(2, C.shape[0]))
        builder.Connect(sense.get_output_port(), measured.get_input_port(0))
        builder.Connect(source.get_output_port(),
                        measured.get_input_port(1))
    inputs = builder.AddNamedSystem("observer_inputs",
                                    Multiplexer([n_u, C.shape[0]]))
    h, delay_periods = check_sampling("lqg", sample_period, delay_periods)
    A_o, B_o = A - L @ C, np.hstack([B, L])
    f_o = -A @ x_eq - B @ lin.u0
    if h is not None:  # exact zero-order-hold discretisation (module doc)
        gamma = zoh_gamma(A_o, h)
        A_o, B_o, f_o = np.eye(n_x) + gamma @ A_o, gamma @ B_o, gamma @ f_o
    observer = builder.AddNamedSystem("kalman_filter", AffineSystem(
        A_o, B_o, f_o, np.eye(n_x), np.zeros((n_x, n_u + C.shape[0])),
        np.zeros(n_x), 0.0 if h is None else h))
    observer.configure_default_state(np.asarray(x0, float))
    law = builder.AddNamedSystem("lqr", state_feedback(design.lqr))
    builder.Connect(measured.get_output_port(), inputs.get_input_port(1))
    builder.Connect(inputs.get_output_port(), observer.get_input_port())
    builder.Connect(observer.get_output_port(),
                    law.GetInputPort("estimated_state"))
    builder.Connect(law.GetOutputPort("actuation"),
                    inputs.get_input_port(0))
    builder.ExportInput(sense.get_input_port(), "estimated_state")
    builder.ExportInput(law.GetInputPort("reference"), "reference")
    builder.ExportOutput(hold(builder, law.GetOutputPort("actuation"), h,
                              delay_periods), "actuation")
    builder.ExportOutput(observer.get_output_port(), "state_estimate")
    builder.ExportOutput(measured.get_output_port(), "measurement")
    diagram = builder.Build()
    diagram.set_name("lqg")
    diagram.regulator = design

    def hold_equilibrium(context, x) -> None:
        observer_context = observer.GetMyMutableContextFromRoot(context)
        if h is None:
            observer_context.SetContinuousState(np.asarray(x, float))
        else:
            observer_context.SetDiscreteState(np.asarray(x, float))

    diagram.hold_equilibrium = hold_equilibrium
    return diagram


__all__ = ["LqgDesign", "SampledNoise", "design_lqg",
           "lqg_controller", "sensor_matrix"]

"""A lab arm's sensors and the estimate of the redefined output a law
reads from them (drake_flex.models.sensing for what the sensors read).

    arm state --> Sensors --> measurement --> OutputObserver --> [y, ydot]
                                               ^ torque           x_hat

``Sensors`` reads the arm's state as the encoders (quantised) and the
root strain gauges (with seeded white noise, a new draw every period)
give it. ``OutputObserver`` is a discrete model-based observer on the
law's own model, run at the law's sample period h (Franklin and Powell's
current estimator, with the model's nonlinear dynamics f in its
prediction), its state the arm's x and a torque d at each joint that the
law's torque u does not account for (a disturbance, friction the model
lacks), held from sample to sample:

    x_hat[k|k-1] = x_hat[k-1|k-1] + Gamma f(x_hat[k-1|k-1], u[k-1] + d)
    d_hat[k|k-1] = d_hat[k-1|k-1]
    [x_hat, d_hat][k|k] = [x_hat, d_hat][k|k-1] + M (m[k] - C_m x_hat[k|k-1])

u[k-1] is the torque the law held over the last period, m[k] the
measurement at the sample, Gamma = int_0^h e^(A s) ds of the model
linearised at rest at the target (drake_flex.systems.sampling: the
prediction is the exact zero-order-hold step of the linearised arm, with
the nonlinearity evaluated at the sample). M is the steady-state Kalman
gain of that discretised model, augmented with d, with the sensors' noise
(variance std^2 per sample), a process noise of torque held over each
period with intensity ``process_noise`` per joint and a random walk of d
with intensity ``disturbance_noise`` per joint (0: no d, a constant
unmodelled torque then biases the estimated rate, and the law's output
by A1 / A0 times that bias). The estimate at sample k uses
m[k], so a law of the same period reads it in the same sample (its
outputs depend on the observer's inputs; a law reading them must hold
its own output, i.e. be sampled). Outputs ``controlled_output`` =
[S q_hat, S v_hat] (y = S q, the law's redefined output),
``estimated_state`` x_hat[k|k] and ``disturbance`` d_hat[k|k].
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import DiscreteAlgebraicRiccatiEquation
from pydrake.systems.framework import LeafSystem, ValueProducer

from drake_flex.models.sensing import (
    encoder_resolution,
    measurement_std,
    quantise,
    sensor_matrix,
)
from drake_flex.systems.controllers.design_loop import (
    at_rest,
    is_flexible,
    linear_plant,
    with_damping,
)
from drake_flex.systems.sampling import check_sampling, zoh_gamma


class Sensors(LeafSystem):
    """Input ``state`` (the arm's [q, v]); output ``measurement``: the
    joint angles read by encoders of ``counts`` counts per revolution (0:
    exact), then each flexible link's root strain plus Gaussian noise of
    ``strain_std``, drawn for sample k = floor(t / period) from numpy's
    generator seeded with (seed, k) (so a run repeats exactly)."""

    def __init__(self, model, counts: int, strain_std: float,
                 period: float, seed: int = 0) -> None:
        super().__init__()
        self.C = sensor_matrix(model)
        self.n = model.n_u
        self.resolution = encoder_resolution(int(counts))
        self.strain_std, self.period = float(strain_std), float(period)
        self.seed = int(seed)
        self._drawn = (-1, np.zeros(self.C.shape[0] - self.n))
        self.DeclareVectorInputPort("state", self.C.shape[1])
        self.DeclareVectorOutputPort("measurement", self.C.shape[0],
                                     self._measure)

    def noise(self, k: int) -> np.ndarray:
        """The gauges' noise of sample k."""
        if self._drawn[0] != k:
            rng = np.random.default_rng((self.seed, k))
            self._drawn = (k, self.strain_std * rng.standard_normal(
                self.C.shape[0] - self.n))
        return self._drawn[1]

    def _measure(self, context, output) -> None:
        m = self.C @ self.get_input_port().Eval(context)
        m[:self.n] = quantise(m[:self.n], self.resolution)
        if self.strain_std > 0.0 and m.size > self.n:
            k = int(math.floor(context.get_time() / self.period + 1e-6))
            m[self.n:] += self.noise(k)
        output.SetFromVector(m)


def observer_model(model, floor: float):
    """The model an observer at a period predicts with: the law's, every
    bending mode damped at the design's damping floor. An observer that
    assumes the thesis's beam damping on a beam at the floor mispredicts
    the bending modes it estimates, and its loop can be unstable there
    (flex2 on geared motors at 1 kHz, tests/test_observed_loop.py)."""
    return with_damping(model, floor) if is_flexible(model) else model


def observer_gain(model, q, std: np.ndarray, period: float,
                  process_noise: float, disturbance_noise: float = 0.0):
    """(Phi, Gamma, C_m, S, M) of the model linearised at rest at q and
    discretised at the period (Phi = I + Gamma A), its sensors, its output
    map and the steady-state Kalman gain of the current estimator (module
    doc), on [x, d] when ``disturbance_noise`` > 0 (else on x): M = P C^T
    (C P C^T + R)^-1, P the prior covariance from Drake's
    DiscreteAlgebraicRiccatiEquation (the filter's dual form)."""
    A, B, S = linear_plant(model, at_rest(model, q))
    C = sensor_matrix(model)
    gamma = zoh_gamma(A, period)
    Phi = np.eye(A.shape[0]) + gamma @ A
    R = np.diag(np.asarray(std, float)**2)
    GB = gamma @ B
    n = model.n_u
    Q = GB @ np.diag(np.full(n, process_noise / period)) @ GB.T
    Phi_a, C_a = Phi, C
    if disturbance_noise > 0.0:  # d[k+1] = d[k] + a step of the walk
        N = A.shape[0]
        Phi_a = np.block([[Phi, GB], [np.zeros((n, N)), np.eye(n)]])
        C_a = np.hstack([C, np.zeros((C.shape[0], n))])
        Q = np.block([[Q, np.zeros((N, n))], [np.zeros((n, N)), np.diag(
            np.full(n, disturbance_noise * period))]])
    Q = 0.5 * (Q + Q.T) + 1e-14 * np.eye(Q.shape[0])
    P = DiscreteAlgebraicRiccatiEquation(Phi_a.T, C_a.T, Q, R)
    M = P @ C_a.T @ np.linalg.inv(C_a @ P @ C_a.T + R)
    return Phi, gamma, C, S, M


class OutputObserver(LeafSystem):
    """The observer of the module doc on ``model``. Inputs
    ``measurement`` and ``actuation``; outputs ``controlled_output``,
    ``estimated_state`` and ``disturbance``. ``set_estimate(context, x)``
    starts it at x (and no disturbance).

    Args:
        model: the law's model (its forward_dynamics and mode shapes).
        q: the joint angles it is linearised at (at rest).
        counts, strain_std: the sensors (drake_flex.models.sensing).
        period: its sample period [s], the law's.
        process_noise: the torque noise intensity [(N m)^2 s] per joint.
        disturbance_noise: the disturbance's random walk intensity
            [(N m)^2 / s] per joint (0: no disturbance estimated).
    """

    def __init__(self, model, q, counts: int, strain_std: float,
                 period: float, process_noise: float,
                 disturbance_noise: float = 0.0) -> None:
        super().__init__()
        period, _ = check_sampling("OutputObserver", period, 0)
        std = measurement_std(model, counts, strain_std)
        _, self.gamma, self.C, self.S, self.M = observer_gain(
            model, q, std, period, process_noise, disturbance_noise)
        self.model, self.period = model, period
        nq, n = model.n_q, model.n_u
        self.n_d = n if disturbance_noise > 0.0 else 0
        ports = (self.DeclareVectorInputPort("measurement",
                                             self.C.shape[0]),
                 self.DeclareVectorInputPort("actuation", n))
        size = 2 * nq + self.n_d
        self._x = self.DeclareDiscreteState(size)
        # one step per sample, whichever of the outputs and the update
        # asks first
        self._posterior = self.DeclareCacheEntry(
            "posterior", ValueProducer(
                allocate=AbstractValue.Make(np.zeros(size)).Clone,
                calc=lambda c, value: value.set_value(self._step(c))),
            {self.xd_ticket(), *(port.ticket() for port in ports)})
        ticket = {self._posterior.ticket()}
        self.DeclareVectorOutputPort(
            "controlled_output", 2 * n, lambda c, out: out.SetFromVector(
                self._output(self.estimate(c))),
            prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort(
            "estimated_state", 2 * nq, lambda c, out: out.SetFromVector(
                self.estimate(c)[:2 * nq]), prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort(
            "disturbance", n, lambda c, out: out.SetFromVector(
                self._disturbance(self.estimate(c))),
            prerequisites_of_calc=ticket)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)

    def estimate(self, context) -> np.ndarray:
        """[x_hat, d_hat][k|k] (module doc), computed once per sample (a
        cache entry)."""
        return self._posterior.Eval(context)

    def _step(self, context) -> np.ndarray:
        """[x_hat, d_hat][k|k] from their values at k-1 (the state), the
        torque held over the last period and the measurement m[k] (module
        doc)."""
        nq = self.model.n_q
        z = context.get_discrete_state(self._x).CopyToVector()
        x, d = z[:2 * nq], z[2 * nq:]
        u = self.get_input_port(1).Eval(context)
        qdd = self.model.forward_dynamics(
            x[:nq], x[nq:], u + d if self.n_d else u)
        prior = x + self.gamma @ np.concatenate([x[nq:], qdd])
        m = self.get_input_port(0).Eval(context)
        return np.concatenate([prior, d]) + self.M @ (m - self.C @ prior)

    def _output(self, x) -> np.ndarray:
        nq = self.model.n_q
        return np.concatenate([self.S @ x[:nq], self.S @ x[nq:2 * nq]])

    def _disturbance(self, z) -> np.ndarray:
        return z[2 * self.model.n_q:] if self.n_d else np.zeros(
            self.model.n_u)

    def _update(self, context, discrete_state) -> None:
        discrete_state.set_value(self._x, self.estimate(context))

    def set_estimate(self, context, x) -> None:
        """Start at x with no disturbance: the estimate one period before
        t = 0, which the first sample carries to t = 0 (``context`` is
        this system's)."""
        context.SetDiscreteState(self._x, np.concatenate(
            [np.asarray(x, float), np.zeros(self.n_d)]))


def add_sensors(builder, plant, model, config, period: float, q,
                estimator=None, damping_floor: float | None = None):
    """Sensors on ``plant``'s state read by ``estimator`` (a system with
    a ``measurement`` input; None: an OutputObserver on ``model``, the
    law's, linearised at joint angles q, its bending modes damped at
    ``damping_floor`` when given: observer_model), sampled
    every ``period`` s; the estimator, added as "observer" (its
    ``actuation`` left to connect). ``config``: the scenario's sensors
    section."""
    sensors = builder.AddNamedSystem("sensors", Sensors(
        plant.model, config.encoder_counts, config.strain_std, period,
        config.seed))
    if estimator is None:
        if damping_floor is not None:
            model = observer_model(model, damping_floor)
        estimator = OutputObserver(
            model, q, config.encoder_counts, config.strain_std, period,
            config.process_noise, config.disturbance_noise)
    observer = builder.AddNamedSystem("observer", estimator)
    builder.Connect(plant.GetOutputPort("state"), sensors.get_input_port())
    builder.Connect(sensors.get_output_port(),
                    observer.GetInputPort("measurement"))
    return observer


__all__ = ["OutputObserver", "Sensors", "add_sensors", "observer_gain",
           "observer_model"]

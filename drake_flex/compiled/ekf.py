"""An extended Kalman filter on a system's own nonlinear model, sampled:
the estimate of a continuous system's state from sampled measurements
m = C x + v, a block any law can read.

The model is the system itself (any Drake system with continuous state
and one input u, scalar-convertible: a plant, possibly with a
deliberately wrong model), traced once and discretised over the period h
with u held (drake_flex.compiled.rollout: CasADi's Runge-Kutta steps,
its Jacobians by algorithmic differentiation):

    x[k+1] = F(x[k], u[k] + w[k]),   w[k] ~ N(0, W / h)  (held torque noise
                                      of intensity W, as a real noise
                                      source sampled at h gives it)
    m[k]   = C x[k] + v[k],          v[k] ~ N(0, V)

Each sample k, with u[k-1] the input held over the last period and m[k]
the measurement at the sample (a current estimator: a law of the same
period reads the estimate that uses m[k]):

    x-  = F(x[k-1|k-1], u[k-1]),     A = dF/dx, G = dF/du there
    P-  = A P[k-1|k-1] A^T + G (W / h) G^T
    K   = P- C^T (C P- C^T + V)^-1
    x[k|k] = x- + K (m[k] - C x-)
    P[k|k] = (I - K C) P- (I - K C)^T + K V K^T   (Joseph's form)

Inputs ``measurement`` (m) and ``actuation`` (u); outputs
``estimated_state`` x[k|k], ``covariance`` P[k|k] (row by row) and
``controlled_output`` S_out x[k|k] (a law's output map, for a law that
reads [y, ydot]). Its consistency is checked by the normalised
estimation error squared against its chi-square bounds
(tests/test_ekf.py).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from drake_flex.compiled.rollout import Rollout

# the variance of each state's start when none is given: a run that starts
# at rest where the estimate starts knows it to about 1e-4 (rad, rad/s)
START_COVARIANCE = 1e-8


class ExtendedKalmanFilter(LeafSystem):
    """The filter of the module doc.

    Args:
        system: the model (continuous state, one input u, e.g. a plant).
        C: the measurement matrix (measurements x states).
        V: the measurement noise's covariance per sample.
        W: the input noise's intensity per input [u^2 s] (a vector).
        period: the sample period h [s].
        output_map: S_out of ``controlled_output`` (None: the identity).
        substeps: Runge-Kutta steps per period (None: from the model's
            Jacobian at rest, drake_flex.compiled.rollout).
    """

    def __init__(self, system, C, V, W, period: float,
                 output_map=None, substeps: int | None = None) -> None:
        super().__init__()
        if not period > 0.0:
            raise ValueError(f"ExtendedKalmanFilter: the period must be > 0,"
                             f" got {period!r:.20}")
        rollout = Rollout(system)
        n, m = rollout.n, rollout.m
        self.C = np.atleast_2d(np.asarray(C, float))
        self.V = np.atleast_2d(np.asarray(V, float))
        self.W = np.broadcast_to(np.asarray(W, float), (m,)).copy()
        if self.C.shape[1] != n or self.V.shape != (self.C.shape[0],) * 2:
            raise ValueError(f"ExtendedKalmanFilter: C must be k x {n} and "
                             f"V k x k, got {self.C.shape} and "
                             f"{self.V.shape}")
        self.S_out = np.eye(n) if output_map is None else np.atleast_2d(
            np.asarray(output_map, float))
        self.n, self.period = n, float(period)
        if substeps is None:
            substeps = rollout.substeps_for(period, rollout.x0,
                                            np.zeros(m))
        self.substeps = substeps
        self._F = rollout.discrete(period, substeps)
        ports = (self.DeclareVectorInputPort("measurement", self.C.shape[0]),
                 self.DeclareVectorInputPort("actuation", m))
        self._z = self.DeclareDiscreteState(n + n * n)
        deps = {self.xd_ticket(), *(p.ticket() for p in ports)}
        # one step per sample, whichever of the outputs and the update
        # asks first: [x[k|k], P[k|k] row by row]
        self._posterior = self.DeclareCacheEntry(
            "posterior", ValueProducer(
                allocate=AbstractValue.Make(np.zeros(n + n * n)).Clone,
                calc=lambda c, value: value.set_value(np.concatenate(
                    [v.ravel() for v in self._step_at(c)]))), deps)
        ticket = {self._posterior.ticket()}
        self.DeclareVectorOutputPort(
            "estimated_state", n, lambda c, out: out.SetFromVector(
                self.estimate(c)[0]), prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort(
            "covariance", n * n, lambda c, out: out.SetFromVector(
                self._posterior.Eval(c)[n:]), prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort(
            "controlled_output", self.S_out.shape[0],
            lambda c, out: out.SetFromVector(self.S_out @ self.estimate(c)[0]),
            prerequisites_of_calc=ticket)
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0,
                                                self._update)

    def step(self, x: np.ndarray, P: np.ndarray, u: np.ndarray,
             m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(x[k|k], P[k|k]) from (x, P)[k-1|k-1], u[k-1] and m[k]
        (module doc)."""
        prior, A, G = (np.array(v, float) for v in self._F(x, u))
        prior = prior.ravel()
        P_prior = A @ P @ A.T + G @ np.diag(self.W / self.period) @ G.T
        C, V = self.C, self.V
        innovation = C @ P_prior @ C.T + V
        K = np.linalg.solve(innovation.T, C @ P_prior.T).T
        x_new = prior + K @ (m - C @ prior)
        I_KC = np.eye(self.n) - K @ C
        P_new = I_KC @ P_prior @ I_KC.T + K @ V @ K.T
        return x_new, 0.5 * (P_new + P_new.T)

    def _step_at(self, context) -> tuple[np.ndarray, np.ndarray]:
        z = context.get_discrete_state(self._z).CopyToVector()
        x, P = z[:self.n], z[self.n:].reshape(self.n, self.n)
        return self.step(x, P, self.get_input_port(1).Eval(context),
                         self.get_input_port(0).Eval(context))

    def estimate(self, context) -> tuple[np.ndarray, np.ndarray]:
        """(x[k|k], P[k|k]) at a sample from the state and the inputs
        (computed once per sample: a cache entry)."""
        z = self._posterior.Eval(context)
        return z[:self.n], z[self.n:].reshape(self.n, self.n)

    def _update(self, context, discrete_state) -> None:
        discrete_state.set_value(self._z, self._posterior.Eval(context))

    def set_estimate(self, context, x, P=None) -> None:
        """Start at (x, P): the estimate one period before t = 0, which
        the first sample carries to t = 0 (``context`` is this
        system's); P None: START_COVARIANCE on each state."""
        P = np.eye(self.n) * START_COVARIANCE if P is None else P
        P = np.asarray(P, float).reshape(self.n, self.n)
        context.SetDiscreteState(self._z, np.concatenate(
            [np.asarray(x, float), P.ravel()]))


def nees(error: np.ndarray, P: np.ndarray) -> np.ndarray:
    """The normalised estimation error squared e_k^T P_k^-1 e_k of each
    column e_k of ``error`` (n x K) and its covariance P[:, :, k] (n x n
    x K, or K rows of n*n): chi-square with n degrees of freedom for a
    consistent filter."""
    n, k = error.shape
    P = np.asarray(P, float).reshape(n, n, k) if P.ndim == 3 else \
        np.asarray(P, float).T.reshape(k, n, n).transpose(1, 2, 0)
    return np.array([error[:, i] @ np.linalg.solve(P[:, :, i], error[:, i])
                     for i in range(k)])


__all__ = ["ExtendedKalmanFilter", "nees"]

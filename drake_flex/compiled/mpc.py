"""Nonlinear model-predictive control of a continuous system by direct
multiple shooting over its compiled model, sampled: a digital law any
diagram can hold.

The model is the system itself (any Drake system with continuous state
and one input u: a plant, or a plant with a deliberately wrong model),
traced once and discretised over the period h with u held
(drake_flex.compiled.rollout: CasADi's Runge-Kutta steps, x[k+1] =
F(x[k], u[k])). Each sample, from the state x^ it reads, the law solves

    min  sum_k=0..N-1 h [(x_k - x_r)^T Q (x_k - x_r) + (u_k - u_r)^T R
         (u_k - u_r)] + (x_N - x_r)^T P (x_N - x_r) + penalty(s)
    s.t. x_0 = x^,  x_k+1 = F(x_k, u_k),  u_min <= u_k <= u_max,
         g_min - s_k <= G x_k <= g_max + s_k,  s_k >= 0   (k = 1..N)

over the states x_0..x_N and inputs u_0..u_N-1 (multiple shooting: each
x_k a variable, the dynamics equality constraints), and applies u_0 until
the next sample. x_r = x_target + E (r - r_target) (the ``reference`` input
r through the map E), u_r = u_target. P solves the discrete Riccati equation of
the model linearised at (x_target, u_target) with the weights h Q and h
R (Drake's DiscreteTimeLinearQuadraticRegulator), so where no constraint
is active the law about the target is that regulator, whatever the
horizon (tests/test_mpc.py checks it on a linear model against the
regulator of the exact zero-order-hold discretisation). The state
constraints (a joint's range, a tip's deflection: the rows G) are soft,
their violation s priced by an exact penalty (``slack_weight`` per unit of
the bound, linear and quadratic), so a state that already violates them
still gives a solvable problem; the torque bounds are hard.

The problem is solved by Gauss-Newton sequential quadratic programming:
the dynamics linearised about the last solution shifted by one sample
(the shooting points x_k, so a gap between F(x_k, u_k) and x_k+1 closes
in the step), the states eliminated (condensed: x = M u + v), one dense
quadratic program in the inputs and the slacks per iteration (CasADi's
``conic``, DAQP's active-set method by default), ``iterations`` per
sample: 1 is the real-time iteration, the last sample's solution its warm
start. The state constraints hold at ``points`` evenly spaced times of
each period, so the motion between samples keeps them too; ``margin``
tightens them for what is left (at 4 points, flex1's tip passed its
bound between the points by 0.1% of it).

With ``delay_periods`` d the input computed at a sample is applied d
samples later (a computation delay): the law starts its prediction from
x^ carried d samples forward by the model under the inputs already
committed. Each solve's wall-clock time and whether a quadratic program
failed (1) are the ``solve_time`` output, held to the next sample (for
the solve-time metrics).
"""

from __future__ import annotations

import time

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_flex.compiled.mpc_problem import QP_SOLVERS, ShootingProblem
from drake_flex.compiled.rollout import Rollout

# h rho per Runge-Kutta step of the prediction: the classical fourth
# order's error per step on the fastest mode, |e^z - R(z)| ~ |z|^5 / 120,
# is 2e-5 at |z| = 0.3 (8 steps per period on flex1 with two modes at
# 100 Hz, whose solve is 2.5 times cheaper than at the rollout's 0.1)
STEP_BOUND = 0.3


class ModelPredictiveController(LeafSystem):
    """The law of the module doc.

    Args:
        system: the model (continuous state x, one input u).
        period: the sample period h [s].
        horizon: N, the samples predicted.
        Q, R: the stage weights on the state and the input (per second).
        x_target, u_target: the point the terminal cost is designed at
            (an equilibrium: F(x_target, u_target) = x_target).
        reference_map: E (n x r), x_r = x_target + E (r - r_target);
            None: no ``reference`` input, x_r = x_target.
        reference_target: r_target, the reference at x_target (None:
            zero).
        u_min, u_max: the input's hard bounds (None: unbounded).
        G, g_min, g_max: the soft state constraints' rows and bounds
            (None: none; +-inf where a row has one side only).
        margin: each state bound tightened by this fraction of its size
            (the motion between the points, the model's error).
        slack_weight: rho / max(diag Q h), rho the price of a state
            constraint's violation s per sample, rho (s / b + (s / b)^2),
            b the row's bound.
        iterations: Gauss-Newton iterations per sample (1: real-time
            iteration).
        qp_solver: one of QP_SOLVERS.
        delay_periods: samples between a solve and its input's use.
        points: the times per period the state constraints hold at
            (h/p, 2h/p, ..., h: between the samples too).
        substeps: Runge-Kutta steps per period (None: from the model's
            Jacobian at the target, drake_flex.compiled.rollout).
        compiled: the prediction's steps and Jacobians compiled to C
            (drake_flex.compiled.native, cached; 18 times faster on flex2
            than CasADi's virtual machine, which runs them when there is
            no compiler: ``problem.note`` says why).
    """

    def __init__(self, system, period: float, horizon: int, Q, R,
                 x_target, u_target, reference_map=None,
                 reference_target=None, u_min=None, u_max=None, G=None,
                 g_min=None, g_max=None, margin: float = 0.0,
                 slack_weight: float = 1e4, iterations: int = 1,
                 qp_solver: str = "daqp", delay_periods: int = 0,
                 points: int = 4, substeps: int | None = None,
                 compiled: bool = False) -> None:
        super().__init__()
        rollout = Rollout(system)
        n, m = rollout.n, rollout.m
        self.n, self.m, self.N = n, m, int(horizon)
        self.period = float(period)
        self.delay = int(delay_periods)
        self.x_target = np.asarray(x_target, float).reshape(n)
        self.u_target = np.asarray(u_target, float).reshape(m)
        self.E = None if reference_map is None else np.atleast_2d(
            np.asarray(reference_map, float))
        self.r_target = None if self.E is None else (
            np.zeros(self.E.shape[1]) if reference_target is None else
            np.asarray(reference_target, float).reshape(self.E.shape[1]))
        if substeps is None:
            substeps = rollout.substeps_for(period, self.x_target,
                                            self.u_target, STEP_BOUND)
        self.substeps = substeps
        self._F1 = rollout.discrete(period, substeps)
        self.problem = ShootingProblem(
            rollout.discrete(period, substeps, points), self._F1, horizon,
            np.atleast_2d(np.asarray(Q, float)) * self.period,
            np.atleast_2d(np.asarray(R, float)) * self.period,
            self.x_target, self.u_target, u_min, u_max, G, g_min, g_max,
            margin, slack_weight, iterations, qp_solver, compiled)
        self.K, self.P = self.problem.K, self.problem.P

        ports = [self.DeclareVectorInputPort("estimated_state", n)]
        if self.E is not None:
            ports.append(self.DeclareVectorInputPort("reference",
                                                     self.E.shape[1]))
        size = self.problem.size
        # the held inputs (now, then the d committed ones), the last
        # solution (the warm start) and the last solve's time
        self._held = self.DeclareDiscreteState(
            np.tile(self.u_target, self.delay + 1))
        self._warm = self.DeclareDiscreteState(size)
        # [the last solve's time (NaN before the first), whether it
        # failed, solved once]
        self._time = self.DeclareDiscreteState(np.array([np.nan, 0, 0]))
        self.DeclareVectorOutputPort(
            "actuation", m, lambda c, out: out.SetFromVector(
                c.get_discrete_state(self._held).get_value()[:m]),
            prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort(
            "solve_time", 2, lambda c, out: out.SetFromVector(
                c.get_discrete_state(self._time).get_value()[:2]),
            prerequisites_of_calc={self.xd_ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(self.period, 0.0,
                                                    self._update)

    def target(self, context) -> np.ndarray:
        """x_r at ``context``'s reference."""
        if self.E is None:
            return self.x_target
        return self.x_target + self.E @ (self.get_input_port(1).Eval(context)
                                         - self.r_target)

    # the system --------------------------------------------------------

    def _update(self, context, state) -> None:
        m, d = self.m, self.delay
        x_hat = self.get_input_port(0).Eval(context)
        held = context.get_discrete_state(self._held).CopyToVector()
        committed = held.reshape(d + 1, m)
        for j in range(d):  # x^ carried over the committed inputs
            x_hat = np.array(self._F1(x_hat, committed[j + 1])[0]).ravel()
        warm = context.get_discrete_state(self._warm).CopyToVector()
        solved = context.get_discrete_state(self._time).get_value()[2]
        problem = self.problem
        X, U = problem.shifted(*problem.unpack(warm)) if solved else \
            problem.initial_guess(x_hat)
        start = time.perf_counter()
        X, U, ok = problem.solve(x_hat, self.target(context), X, U)
        spent = time.perf_counter() - start
        z = problem.pack(X, U)
        u = U[:, 0]
        new_held = np.concatenate([committed[1:].ravel(), u]) if d else u
        state.get_mutable_discrete_state(self._held).SetFromVector(new_held)
        state.get_mutable_discrete_state(self._warm).SetFromVector(z)
        state.get_mutable_discrete_state(self._time).SetFromVector(
            [spent, 0.0 if ok else 1.0, 1.0])


__all__ = ["QP_SOLVERS", "ModelPredictiveController"]

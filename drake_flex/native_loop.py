"""The native loop as Drake systems (drake_flex.fastpath): ``NativeLoop``,
a VectorSystem whose derivatives are the generated C function, and
``NativeSampledLoop``, whose periodic update integrates the loop in C
(dopri5.c) and keeps the log grid's states; ``StepLog`` and ``hermite``
keep and interpolate the steps of a run under Drake's integrator."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import (
    EventStatus,
    LeafSystem,
    VectorSystem,
)


class StepLog:
    """The (t, x) of every step, in numpy blocks: 8 (n + 1) bytes a step
    (Drake's dense output keeps a cubic polynomial per step and entry)."""

    def __init__(self, n: int, block: int = 4096) -> None:
        self._n, self._block = n, block
        self._t: list[np.ndarray] = []
        self._x: list[np.ndarray] = []
        self._k = block  # entries used in the last block

    def add(self, t: float, x: np.ndarray) -> None:
        if self._k == self._block:
            self._t.append(np.empty(self._block))
            self._x.append(np.empty((self._block, self._n)))
            self._k = 0
        self._t[-1][self._k] = t
        self._x[-1][self._k] = x
        self._k += 1

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """(times[k], states[k, n]) of the steps so far."""
        if not self._t:
            return np.empty(0), np.empty((0, self._n))
        cut = len(self._t) - 1
        t = np.concatenate(self._t[:cut] + [self._t[-1][:self._k]])
        x = np.concatenate(self._x[:cut] + [self._x[-1][:self._k]])
        return t, x


def hermite(knots: np.ndarray, states: np.ndarray, rhs_at,
            times: np.ndarray) -> np.ndarray:
    """states[k, n] at ``times`` by the cubic Hermite interpolant through
    the integrator's step ends ``knots`` (with x' = rhs_at(knots, states)),
    the scheme of Drake's HermitianDenseOutput."""
    knots, keep = np.unique(knots[::-1], return_index=True)  # last wins
    states = np.ascontiguousarray(states[::-1][keep])
    slopes = rhs_at(knots, states)
    i = np.clip(np.searchsorted(knots, times, side="right") - 1, 0,
                max(knots.size - 2, 0))
    if knots.size == 1:
        return np.repeat(states, times.size, axis=0)
    h = (knots[i + 1] - knots[i])[:, None]
    s = (times - knots[i])[:, None] / h
    return ((2 * s**3 - 3 * s**2 + 1) * states[i]
            + (s**3 - 2 * s**2 + s) * h * slopes[i]
            + (-2 * s**3 + 3 * s**2) * states[i + 1]
            + (s**3 - s**2) * h * slopes[i + 1])


class NativeLoop(VectorSystem):
    """The closed loop as one system: continuous state x (the original
    diagram's), x' from the compiled C function and its parameter vector
    p; no ports. It is the root system of a native run (a Diagram around
    it would add its own cost to every derivative evaluation)."""

    def __init__(self, module, p: np.ndarray, name: str,
                 uses_time: bool) -> None:
        VectorSystem.__init__(self, 0, 0, False)
        self.DeclareContinuousState(module.n)
        self.set_name(name)
        self._rhs, self._p = module.rhs, p
        if not uses_time:  # an autonomous loop: skip reading the time
            self.DoCalcVectorTimeDerivatives = self._autonomous

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        """x' = f(t, x) (for other integrators)."""
        out = np.empty(self.num_continuous_states())
        self._rhs(t, np.ascontiguousarray(x, float), self._p, out)
        return out

    def DoCalcVectorTimeDerivatives(self, context, u, x, xdot) -> None:
        self._rhs(context.get_time(), x, self._p, xdot)

    def _autonomous(self, context, u, x, xdot) -> None:
        self._rhs(0.0, x, self._p, xdot)


class NativeSampledLoop(LeafSystem):
    """The closed loop as a discrete-time system that integrates itself:
    every ``period`` seconds its update carries x from the update's time
    to the next by Dormand-Prince 5(4) in C (drake_flex/dopri5.c:
    scipy's RK45, rtol = atol = ``accuracy``, steps of at most
    ``max_step``, each checked against the divergence limits), the way
    MultibodyPlant's discrete mode steps its own dynamics. The steps run
    free of the updates (the integrator's state is carried over), so the
    trajectory does not depend on ``period``.

    Discrete state 0 is x now (the original diagram's continuous state,
    in its order), discrete state 1 the integrator's own (dopri5.c's w);
    output ``state`` is x. The log grid's states come from the
    integrator's dense output (``begin``, ``samples``); they, the
    counters and ``stop`` are kept on the system, outside the context,
    like a log: one run at a time per system. It is the root system of a
    run, like NativeLoop."""

    _CODES = {2: "the step size fell below its minimum",
              3: "the derivatives are not finite (the step size fell "
                 "below its minimum)",
              4: "it needed more than max_steps = {budget:.3g} step "
                 "attempts by t = {t:.4g} s: the loop is too stiff for an "
                 "explicit method at this accuracy (raise max_steps, "
                 "loosen simulator_config.accuracy, or use a slower "
                 "filter or acceleration: exact)"}

    def __init__(self, module, p: np.ndarray, name: str, period: float,
                 accuracy: float, max_step: float,
                 max_steps: float = 1e9) -> None:
        LeafSystem.__init__(self)
        self.set_name(name)
        self._n = n = module.n
        self._x_index = self.DeclareDiscreteState(n)
        self._w_index = self.DeclareDiscreteState(module.w_size)
        self.DeclareStateOutputPort("state", self._x_index)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self._advance, self._p, self._period = module.advance, p, period
        self._opts = np.array([accuracy, accuracy, min(max_step, period),
                               np.inf, max_steps])
        self.limits = np.full(n, np.inf)
        self.begin(np.empty(0))

    def set_state(self, context, x0: np.ndarray) -> None:
        """x0 at the context's time; the integrator starts afresh."""
        x0 = np.asarray(x0, float)
        context.SetDiscreteState(self._x_index, x0)
        w = np.zeros(context.get_discrete_state(self._w_index).size())
        w[0] = w[1] = context.get_time()  # t_old, t; h = 0: not started
        w[3 + self._n:3 + 2 * self._n] = x0  # y (dopri5.c's layout)
        context.SetDiscreteState(self._w_index, w)

    def state(self, context) -> np.ndarray:
        """x now."""
        return context.get_discrete_state(self._x_index).CopyToVector()

    def begin(self, times: np.ndarray) -> None:
        """Keep the states at ``times`` (ascending; the last is the run's
        final time: steps end exactly there) and reset the counters."""
        self._grid = times
        self._samples = np.zeros((times.size, self._n))
        self._stats = np.zeros(4)  # evaluations, steps, rejected, next
        self._opts[3] = times[-1] if times.size else np.inf
        self._last = None  # the last update's (t, x)
        self._updates = 0
        self.stop = None

    def _update(self, context, discrete_state):
        if self.stop is not None:
            return EventStatus.DidNothing()
        t_to = context.get_time() + self._period
        w = discrete_state.get_mutable_vector(self._w_index) \
            .get_mutable_value()
        x = discrete_state.get_mutable_vector(self._x_index) \
            .get_mutable_value()
        status = self._advance(t_to, w, self._p, self._opts, self.limits,
                               self._grid, self._samples, self._stats, x)
        self._updates += 1
        if status == 0:
            self._last = (t_to, x.copy())
        else:  # stopped at w's time, x there
            why = self._CODES.get(status)
            if why is not None:
                why = why.format(budget=self._opts[4], t=float(w[1]))
            self.stop = (float(w[1]), x.copy(), why)
        return EventStatus.Succeeded()

    def samples(self) -> tuple[np.ndarray, np.ndarray]:
        """(times[k], states[k, n]) kept so far: the grid's times passed,
        then the last update's end (or where the integration stopped)."""
        k = int(self._stats[3])
        times, states = self._grid[:k], self._samples[:k]
        end = self.stop[:2] if self.stop else self._last
        if end is not None and (k == 0 or end[0] > times[-1]):
            times = np.append(times, end[0])
            states = np.vstack([states, end[1]])
        return times, states

    def statistics(self) -> dict:
        evaluations, steps, rejected, _ = self._stats
        return {"scheme": "dopri5 (native)",
                "num_steps_taken": int(steps),
                "num_step_rejections": int(rejected),
                "num_derivative_evaluations": int(evaluations),
                "num_updates": self._updates}


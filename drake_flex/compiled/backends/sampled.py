"""A compiled loop stepped by Drake's Simulator (drake_flex.compiled.backends):
``SampledLoop``, whose periodic discrete update carries the state from
one update's time to the next with the backend's own integrator."""

from __future__ import annotations

import abc

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_flex.base import interrupts
from drake_flex.compiled.backends.loop import Loop, Stop

# simulated time between two updates of the native loop, which checks
# its limits on every step in C: the period only sets how often Python
# runs between them (the progress bar, Ctrl-C), and at 0.1 s its 100
# updates were a tenth of a short rigid run (the casadi backend's chunk,
# whose limits are checked on the log grid after it, is its own PERIOD)
UPDATE_PERIOD = 0.5


class _Stepper(LeafSystem):
    """Discrete state 0 is x (the original diagram's continuous state,
    in its order), state 1 the backend integrator's own state vector
    (dopri5.c's w; empty for a backend that restarts each update);
    output ``state`` is x. Every ``period`` seconds its update calls
    ``step(t_from, t_to, x, w)`` of the loop that owns it."""

    def __init__(self, loop: SampledLoop, n: int, w_size: int,
                 period: float, name: str) -> None:
        LeafSystem.__init__(self)
        self.set_name(name)
        self.x_index = self.DeclareDiscreteState(n)
        self.w_index = self.DeclareDiscreteState(max(w_size, 1))
        self.DeclareStateOutputPort("state", self.x_index)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self._loop, self._period = loop, period

    def _update(self, context, discrete_state):
        t = context.get_time()
        x = discrete_state.get_mutable_vector(self.x_index) \
            .get_mutable_value()
        w = discrete_state.get_mutable_vector(self.w_index) \
            .get_mutable_value()
        t_to = min(t + self._period, self._loop.times[-1])
        if t_to <= t:  # at the run's end: nothing to carry over
            return EventStatus.DidNothing()
        self._loop.step(t, t_to, x, w)
        return EventStatus.Succeeded()


class SampledLoop(Loop):
    """A loop integrated by its backend in the updates of a Drake system
    that Drake's Simulator steps (every ``period`` s). A subclass
    implements ``step``, which advances x (and its integrator state w)
    in place, keeps the log grid's states with ``keep`` and calls
    ``stopped`` when it cannot go on; and ``start`` (w for x0 at t0)."""

    def __init__(self, n: int, w_size: int, period: float,
                 name: str) -> None:
        self.n = n
        self.system = _Stepper(self, n, w_size, period, name)
        self.simulator = Simulator(self.system)
        self.context = self.simulator.get_mutable_context()
        self._stop: Stop | None = None
        self._end: tuple[float, np.ndarray] | None = None
        self.updates = 0
        self.simulator.set_monitor(self._monitor)

    def prepare(self, times, limits, names) -> None:
        super().prepare(times, limits, names)
        self.samples = np.zeros((self.times.size, self.n))
        self.next = 0  # the next grid index to keep
        self._stop, self._end, self.updates = None, None, 0

    def set_state(self, x0: np.ndarray) -> None:
        x0 = self.loop_state(x0)
        context = self.context
        context.SetTime(0.0)
        context.SetDiscreteState(self.system.x_index, x0)
        w = context.get_discrete_state(self.system.w_index)
        context.SetDiscreteState(self.system.w_index,
                                 self.start(0.0, x0, w.size()))

    def start(self, t0: float, x0: np.ndarray, w_size: int) -> np.ndarray:
        """The integrator's state vector for x0 at t0 (unused: zeros)."""
        return np.zeros(w_size)

    @abc.abstractmethod
    def step(self, t_from: float, t_to: float, x: np.ndarray,
             w: np.ndarray) -> None:
        """Advance x (and w) from t_from to t_to in place."""

    def keep(self, values: np.ndarray, count: int) -> None:
        """The states at the next ``count`` grid times."""
        self.samples[self.next:self.next + count] = values
        self.next += count

    def reached(self, t: float, x: np.ndarray) -> None:
        self._end = (t, x.copy())
        self.updates += 1

    def stopped(self, t: float, x: np.ndarray, reason: str) -> None:
        self._stop = Stop(float(t), reason)
        self._end = (float(t), x.copy())
        self.updates += 1

    def _monitor(self, root_context):
        interrupts.check()  # a signal a library swallowed
        self.tick(root_context.get_time())
        if self._stop is None:
            return EventStatus.Succeeded()
        return EventStatus.ReachedTermination(self.system, self._stop.reason)

    def advance(self, t_end: float) -> Stop | None:
        if self.updates == 0:
            self.simulator.Initialize()
        self.simulator.AdvanceTo(t_end)
        return self._stop

    def kept(self) -> tuple[np.ndarray, np.ndarray]:
        """(times[k], states[k, n]) kept so far: the grid's times passed,
        then the last update's end (or where the integration stopped)."""
        k = self.next
        times, states = self.times[:k], self.samples[:k]
        if self._end is not None and (k == 0 or self._end[0] > times[-1]):
            times = np.append(times, self._end[0])
            states = np.vstack([states, self._end[1]])
        return times, states

    def states_at(self, times: np.ndarray, interpolate) -> np.ndarray:
        """states[k, n] at ``times``: the kept states where ``times`` is
        the log grid (the usual case), else ``interpolate(knots, states,
        times)`` between the kept ones (a run that stopped between two
        logged samples)."""
        knots, states = self.kept()
        k = times.size
        if k <= knots.size and np.array_equal(knots[:k], times):
            return states[:k]
        return interpolate(knots, states, times)

"""The compiled loop as ``run()`` sees it (drake_flex.fastpath)."""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.systems.framework import System

from drake_flex.native_loop import StepLog, hermite


@dataclasses.dataclass
class FastDiagram:
    """The compiled loop: the root system to simulate, the system holding
    the state (the original diagram's, in its order), the backend's name,
    who integrates (``drake`` or ``dopri5``) and what evaluates the
    logged signals.

    A run sets its initial state with ``set_state``, calls
    ``begin(simulator, times)`` after ``simulator.Initialize()`` (``times``:
    the log grid), ``watch(limits)`` for its monitor's per-step check,
    ``stopped()`` when that check fails, and ``collect(simulator, times)``
    at the end."""

    diagram: System
    system: System
    backend: str
    signal_sizes: dict[str, int]
    _signals: object  # (times[k], states[k, n]) -> values[k, m]
    # native only: f(t, x) at many points, the state's first entry out of
    # its limit (or not finite) or -1, and the steps' (t, x) seen by watch
    _rhs_at: object = None
    _first_violation: object = None
    _steps: StepLog | None = None
    integrator: str = "drake"

    def set_state(self, root_context, x0: np.ndarray) -> None:
        """The loop's state x0 (the original diagram's continuous state)."""
        context = self.system.GetMyMutableContextFromRoot(root_context)
        if self.integrator == "dopri5":
            self.system.set_state(context, x0)
        else:
            context.SetContinuousState(x0)

    def begin(self, simulator, times: np.ndarray) -> None:
        if self.integrator == "dopri5":
            self.system.begin(np.ascontiguousarray(times, float))
        elif self.backend == "symbolic":  # Drake's dense output
            simulator.get_mutable_integrator().StartDenseIntegration()

    def watch(self, limits: np.ndarray):
        """For the native backend, a per-step check for the simulator's
        monitor: it says whether every state entry is finite and within
        ``limits`` (Drake's integrator: it also keeps the step's (t, x));
        None for symbolic."""
        if self.integrator == "dopri5":
            system = self.system
            system.limits = np.ascontiguousarray(limits, float)
            return lambda root_context: system.stop is None
        if self.backend == "symbolic":
            return None
        self._steps = steps = StepLog(self.system.num_continuous_states())
        add, violation = steps.add, self._first_violation

        def check(root_context) -> bool:
            x = root_context.get_continuous_state_vector().value()
            add(root_context.get_time(), x)
            return violation(x, limits) < 0

        return check

    def state(self, root_context) -> np.ndarray:
        """The loop's state now (the original diagram's order)."""
        context = self.system.GetMyContextFromRoot(root_context)
        if self.integrator == "dopri5":
            return self.system.state(context)
        return context.get_continuous_state_vector().CopyToVector()

    def stopped(self):
        """For a loop that integrates itself and stopped: (time, state,
        why or None when the state left its limits); else None."""
        return self.system.stop if self.integrator == "dopri5" else None

    def integrator_statistics(self) -> dict | None:
        """The C integrator's counters (None for Drake's integrator: its
        own statistics apply)."""
        if self.integrator != "dopri5":
            return None
        return self.system.statistics()

    def collect(self, simulator, times: np.ndarray) -> dict:
        """Signals name -> (times, values) at ``times`` (within the run):
        the state between steps is the cubic Hermite interpolant of the
        steps' ends and derivatives, Drake's dense output's scheme; a loop
        integrating itself has its states at ``times`` from its own dense
        output."""
        times = np.ascontiguousarray(times, float)
        if self.integrator == "dopri5":
            knots, states = self.system.samples()
            k = times.size
            if k <= knots.size and np.array_equal(knots[:k], times):
                states = states[:k]  # the log grid itself (the usual case)
            else:
                states = hermite(knots, states, self._rhs_at, times)
        elif self.backend == "symbolic":
            trajectory = simulator.get_mutable_integrator() \
                .StopDenseIntegration()
            n = self.system.num_continuous_states()
            states = trajectory.vector_values(times)[:n].T
        else:
            knots, states = self._steps.arrays()
            states = hermite(knots, states, self._rhs_at, times)
        values = self._signals(times, np.ascontiguousarray(states))
        out, row = {}, 0
        for name, size in self.signal_sizes.items():
            out[name] = (times.copy(), values[:, row:row + size].T.copy())
            row += size
        return out

"""The native backend (drake_flex.compiled.backends): the traced loop written as
C (drake_flex.compiled.codegen, every distinct subexpression once), built by the
machine's C compiler into a plain shared library (drake_flex.compiled.native)
and called through ctypes.

- ``dopri5`` (the default): the library's Dormand-Prince 5(4)
  (drake_flex/dopri5.c: scipy's RK45, rtol = atol = accuracy, steps of at
  most max_step_size, each checked against the divergence limits) runs
  inside the periodic discrete update of one Drake system
  (drake_flex.compiled.backends.sampled, every UPDATE_PERIOD s or max_step_size
  if longer), so no Python runs between two updates.
  The steps run free of the updates (the integrator's state is carried
  over in the Context), so the trajectory does not depend on the period.
- ``drake``: Drake's Simulator integrates a VectorSystem whose
  derivatives are the C function (one Python callback per evaluation);
  the steps' states are kept and the log grid's interpolated as Drake's
  dense output would (cubic Hermite).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus, VectorSystem

from drake_flex.compiled import codegen, native
from drake_flex.compiled.backends.loop import (
    Loop,
    SimulatorLoop,
    Stop,
    over_budget,
    signal_table,
    too_stiff,
    violation,
)
from drake_flex.compiled.backends.sampled import UPDATE_PERIOD, SampledLoop
from drake_flex.compiled.backends.steps import StepLog, hermite
from drake_flex.compiled.tracing import Trace

_CODES = {2: "the step size fell below its minimum",
          3: "the derivatives are not finite (the step size fell below "
             "its minimum)",
          4: "it needed more than max_steps = {budget:.3g} step attempts "
             "by t = {t:.4g} s: the loop is too stiff for an explicit "
             "method at this accuracy (raise max_steps, loosen "
             "simulator_config.accuracy, or use a slower filter or "
             "acceleration: none)"}


def native_loop(traced: Trace, name: str, integrator: str = "dopri5",
                accuracy: float = 1e-6, max_step_size: float = 0.01,
                max_steps: float = 1e9) -> Loop:
    """The traced loop built as C, integrated by ``integrator`` (module
    doc); native.CompileError when it cannot be built here."""
    graph, f_nodes, signal_nodes = traced.graph
    source, p = codegen.graph_source(graph, {"rhs": f_nodes,
                                             "signals": signal_nodes})
    lib = native.build(source, len(traced.x), len(signal_nodes), len(p))
    p = np.array(p, float)
    if integrator == "dopri5":
        loop = Dopri5Loop(lib, p, traced.signal_sizes, name, accuracy,
                          max_step_size, max_steps)
    elif integrator == "drake":
        loop = DrakeLoop(lib, p, traced.signal_sizes, name, max_steps)
    else:
        raise ValueError(f"the native backend's integrator must be dopri5 "
                         f"or drake, got {integrator!r}")
    loop.trace = traced  # its state is the trace's (error coordinates)
    return loop


class _Signals:
    """Evaluates the library's signals and derivatives at many samples."""

    backend = "native"

    def _init_signals(self, lib: native.Library, p: np.ndarray,
                      sizes: dict[str, int]) -> None:
        self.lib, self.p, self.sizes = lib, p, sizes
        self._fast_rhs = lib.fast_rhs(p)

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        """x' = f(t, x) (for other integrators)."""
        out = np.empty(self.lib.n)
        self._fast_rhs(t, np.ascontiguousarray(x, float), out)
        return out

    def rhs_at(self, times: np.ndarray, states: np.ndarray) -> np.ndarray:
        out = np.empty((times.size, self.lib.n))
        self.lib.rhs_at(np.ascontiguousarray(times, float),
                        np.ascontiguousarray(states, float), self.p, out)
        return out

    def signal_values(self, times: np.ndarray,
                      states: np.ndarray) -> dict:
        values = np.empty((self.lib.m, times.size))
        self.lib.signals(times, np.ascontiguousarray(states, float),
                         self.p, values)
        return signal_table(self.sizes, times, values)


class Dopri5Loop(_Signals, SampledLoop):
    """The loop integrating itself in C in a Drake system's updates."""

    def __init__(self, lib: native.Library, p: np.ndarray,
                 sizes: dict[str, int], name: str, accuracy: float,
                 max_step: float, max_steps: float = 1e9) -> None:
        self._init_signals(lib, p, sizes)
        SampledLoop.__init__(self, lib.n, lib.w_size,
                             max(max_step, UPDATE_PERIOD), name)
        self._opts = np.array([accuracy, accuracy, max_step, np.inf,
                               max_steps])
        self._stats = np.zeros(4)  # evaluations, steps, rejected, next

    def prepare(self, times, limits, names) -> None:
        super().prepare(times, limits, names)
        self._opts[3] = self.times[-1]  # steps end exactly there
        self._stats[:] = 0.0
        self._advance = self.lib.fast_advance(
            self.p, self._opts, self.limits, self.times, self.samples,
            self._stats)

    def advance(self, t_end: float) -> Stop | None:
        if self.updates == 0:  # the start: can the budget do this run?
            t0 = self.context.get_time()
            x0 = self.context.get_discrete_state(self.system.x_index) \
                .CopyToVector()
            why = too_stiff(self.derivatives, t0, x0, t_end,
                            self._opts[4])
            if why is not None:
                self.stopped(t0, x0, why)
                return self._stop
        return super().advance(t_end)

    def start(self, t0: float, x0: np.ndarray, w_size: int) -> np.ndarray:
        w = np.zeros(w_size)
        w[0] = w[1] = t0  # t_old, t; h = 0: not started
        w[3 + self.n:3 + 2 * self.n] = x0  # y (dopri5.c's layout)
        return w

    def step(self, t_from, t_to, x, w) -> None:
        status = self._advance(t_to, w, x)
        self.next = int(self._stats[3])
        if status == 0:
            self.reached(t_to, x)
            return
        t = float(w[1])  # stopped at w's time, x there
        why = _CODES.get(status)
        if why is None:
            reason = violation(x, self.limits, self.names) or \
                "the state left its divergence limits"
        else:
            reason = "the integrator failed: " + why.format(
                budget=self._opts[4], t=t)
        self.stopped(t, x, reason)

    def collect(self, times: np.ndarray) -> dict:
        times = np.ascontiguousarray(times, float)
        states = self.states_at(times, lambda knots, states, at: hermite(
            knots, states, self.rhs_at, at))
        return self.signal_values(times, states)

    def statistics(self) -> dict:
        evaluations, steps, rejected, _ = self._stats
        return {"scheme": "dopri5 (native)",
                "num_steps_taken": int(steps),
                "num_step_rejections": int(rejected),
                "num_derivative_evaluations": int(evaluations),
                "num_updates": self.updates}


class _Derivatives(VectorSystem):
    """x' from the C function; continuous state x, no ports. The root
    system of the run (a Diagram around it would add its own cost to
    every derivative evaluation)."""

    def __init__(self, lib: native.Library, p: np.ndarray,
                 name: str) -> None:
        VectorSystem.__init__(self, 0, 0, False)
        self.DeclareContinuousState(lib.n)
        self.set_name(name)
        self._rhs = lib.fast_rhs(p)

    def DoCalcVectorTimeDerivatives(self, context, u, x, xdot) -> None:
        self._rhs(context.get_time(), x, xdot)


class DrakeLoop(_Signals, SimulatorLoop):
    """The C derivatives integrated by Drake's Simulator (its
    SimulatorConfig applies), each step's state kept by the monitor,
    which also holds the work budget ``max_steps`` (steps taken)."""

    def __init__(self, lib: native.Library, p: np.ndarray,
                 sizes: dict[str, int], name: str,
                 max_steps: float = 1e9) -> None:
        self.max_steps = max_steps
        self._init_signals(lib, p, sizes)
        self.system = _Derivatives(lib, p, name)
        self.simulator = Simulator(self.system)
        self.context = self.simulator.get_mutable_context()
        self._stop: Stop | None = None

    def prepare(self, times, limits, names) -> None:
        super().prepare(times, limits, names)
        self._steps = steps = StepLog(self.lib.n)
        self._stop = None
        add, first, lim = steps.add, self.lib.first_violation, self.limits
        succeeded = EventStatus.Succeeded()

        def monitor(root_context):
            x = root_context.get_continuous_state_vector().value()
            t = root_context.get_time()
            add(t, x)
            self.tick(t)
            if first(np.ascontiguousarray(x), lim) < 0:
                why = over_budget(len(steps), self.max_steps, t)
                if why is None:
                    return succeeded
            else:
                why = violation(x, lim, names)
            self._stop = Stop(t, why)
            return EventStatus.ReachedTermination(self.system,
                                                  self._stop.reason)

        self.simulator.set_monitor(monitor)

    def collect(self, times: np.ndarray) -> dict:
        times = np.ascontiguousarray(times, float)
        knots, states = self._steps.arrays()
        return self.signal_values(times, hermite(knots, states,
                                                 self.rhs_at, times))

    def statistics(self) -> dict:
        return {key.removeprefix("integrator_"): value for key, value in
                self.simulator.get_integrator().GetStatisticsSummary()}

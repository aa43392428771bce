"""The fast path: a built diagram compiled so that no Python model code
runs inside the integrator.

The whole closed loop is converted to ``Expression`` (every system here is
a scalar-generic TemplateSystem), and its time derivatives and logged
signals are traced once (``trace``). Values the models mark with
``linalg.shared`` (the Schur complement and right-hand side of a
mass-matrix solve, used several times) become variables w computed once
per evaluation, in levels: a level reads the state and earlier levels.
Two backends evaluate the trace:

- ``native`` (the default): the trace written as C (drake_flex.codegen,
  every distinct subexpression once) in a CPython extension built by the
  machine's C compiler and cached on disk (drake_flex.native), called by
  one ``NativeLoop`` VectorSystem; most of an evaluation's cost is
  pydrake's Python callback.
- ``symbolic``: Drake's own ``SymbolicVectorSystem`` (C++, no compiler
  needed; about 5x slower per evaluation on flex2 + dynamic in
  benchmarks/bench.py, as Drake walks the Expression trees and calls
  ``pow`` for every factor of a product)::

    x --> [stage 1: w1(t, x)] --> [stage 2: w2(t, x, w1)] --> ...
    ^                                                          |
    +--- [compiled: x' = f(t, x, w), output x] <-------- all w -+

  ``compiled`` outputs its state only, so the loop through the stages is
  no algebraic loop.

A native loop is integrated by itself by default (``integrator``
"dopri5"): the module's Dormand-Prince 5(4) in C (drake_flex/dopri5.c)
runs inside the periodic discrete update of one ``NativeSampledLoop``,
so no Python runs between two updates; with "drake" the Simulator's
integrator calls the C function through one ``NativeLoop`` VectorSystem
(the symbolic backend always runs so).

None has loggers inside (a periodic logger bounds the integrator's
step): a native loop integrating itself keeps the log grid's states
from its dense output, a native run under Drake's integrator each step's
state (the monitor's ``watch``), a symbolic run the integrator's dense
output, and ``collect`` evaluates the signals on the log period's grid
afterwards. The state
vector and its order are the original diagram's, so initial conditions,
the divergence monitor and the logs carry over unchanged.

pydrake 1.51 trap: a stateless ``SymbolicVectorSystem`` inside a diagram
with continuous state fails ``dynamics_.size() > 0`` when the derivatives
are evaluated, so every symbolic stage carries one dummy state z' = 0
(after the compiled system's states in the diagram's state vector).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.symbolic import Expression, MakeVectorVariable, Variable
from pydrake.systems.framework import (
    Diagram,
    DiagramBuilder,
    EventStatus,
    LeafSystem,
    System,
    VectorSystem,
)
from pydrake.systems.primitives import (
    Multiplexer,
    SymbolicVectorSystem,
    VectorLogSink,
)

from drake_flex import codegen, linalg, native

BACKENDS = ("native", "symbolic")
# who integrates a native loop: Drake's Simulator, or the loop itself in C
INTEGRATORS = ("dopri5", "drake")


class _Shared:
    """Replaces shared values by fresh variables, each with its level:
    1 + the highest level of the shared variables it reads (0: state)."""

    def __init__(self) -> None:
        self.level_of: dict = {}  # variable id -> level
        self.levels: list[tuple[list[Variable], list[Expression]]] = []
        self.seen: dict = {}  # the same values computed again (e.g. a
        # controller holding the plant's own model): the same variables

    def __call__(self, values: np.ndarray):
        key = tuple(str(e) for e in values.flat)
        if key in self.seen:
            return self.seen[key]
        level = 0
        for e in values.flat:
            if not isinstance(e, Expression):
                return None
            for v in e.GetVariables():
                level = max(level, self.level_of.get(v.get_id(), 0))
        if level == len(self.levels):
            self.levels.append(([], []))
        names, exprs = self.levels[level]
        new = MakeVectorVariable(values.size, f"w{level}_{len(names)}_")
        names += list(new)
        exprs += list(values.flat)
        self.level_of.update({v.get_id(): level + 1 for v in new})
        out = np.array([Expression(v) for v in new]).reshape(values.shape)
        self.seen[key] = out
        return out


@dataclasses.dataclass
class Trace:
    """The closed loop traced once: x' = f(t, x, w) with the shared
    values w in levels, and each logged signal's expressions."""

    t: Variable
    x: list[Variable]
    f: list[Expression]
    levels: list[tuple[list[Variable], list[Expression]]]
    signals: dict[str, list[Expression]]

    @property
    def stacked_signals(self) -> list[Expression]:
        """Every logged signal's expressions, in ``signals``' order."""
        return [e for v in self.signals.values() for e in v]

    @property
    def signal_sizes(self) -> dict[str, int]:
        return {name: len(v) for name, v in self.signals.items()}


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


def _expressions(values) -> list[Expression]:
    return [v if isinstance(v, Expression) else Expression(float(v))
            for v in np.asarray(values).flat]


def trace(diagram: Diagram, loggers: dict[str, VectorLogSink]) -> Trace:
    """Trace the closed ``diagram`` (no free inputs) symbolically: its
    derivatives and the signals of ``loggers`` (by name). Raises
    RuntimeError when a system of the diagram has no symbolic form."""
    sym = diagram.ToSymbolic()
    context = sym.CreateDefaultContext()
    n = context.num_continuous_states()
    if context.num_discrete_state_groups() or context.num_abstract_states():
        raise RuntimeError("the fast path needs a diagram with continuous "
                           "state only")
    x = list(MakeVectorVariable(n, "x"))
    t = Variable("t")
    context.SetTime(Expression(t))
    context.SetContinuousState([Expression(v) for v in x])
    share = _Shared()
    linalg._share = share
    try:
        f = _expressions(sym.EvalTimeDerivatives(context).CopyToVector())
        logged = {}
        for name, logger in loggers.items():
            sink = sym.GetSubsystemByName(logger.get_name())
            logged[name] = _expressions(sink.get_input_port().Eval(
                sink.GetMyContextFromRoot(context)))
    finally:
        linalg._share = None
    return Trace(t, x, f, share.levels, logged)


def compile_diagram(diagram: Diagram, loggers: dict[str, VectorLogSink],
                    backend: str = "native", integrator: str = "drake",
                    accuracy: float = 1e-6,
                    max_step_size: float = 0.01,
                    max_steps: float = 1e9) -> FastDiagram:
    """The closed ``diagram``'s fast equivalent computing the signals of
    ``loggers``, by ``backend`` (see the module doc). With the native
    backend, ``integrator`` "dopri5" makes the loop integrate itself
    (NativeSampledLoop, updates every ``max_step_size`` s, tolerances
    ``accuracy``, at most ``max_steps`` step attempts); "drake" leaves it
    to the Simulator's integrator (the
    symbolic backend always does). Raises RuntimeError when a system has
    no symbolic form, and native.CompileError (a RuntimeError) when the
    native module cannot be built here."""
    if backend not in BACKENDS:
        raise ValueError(f"fast path backend must be one of "
                         f"{', '.join(BACKENDS)}, got {backend!r}")
    if integrator not in INTEGRATORS:
        raise ValueError(f"fast path integrator must be one of "
                         f"{', '.join(INTEGRATORS)}, got {integrator!r}")
    traced = trace(diagram, loggers)
    name = f"{diagram.get_name()}_compiled"
    if backend == "native":
        return _native(traced, name, integrator, accuracy, max_step_size,
                       max_steps)
    return _symbolic(traced, name)


def _native(traced: Trace, name: str, integrator: str, accuracy: float,
            max_step_size: float, max_steps: float = 1e9) -> FastDiagram:
    signals = traced.stacked_signals
    source, p = codegen.c_source(traced.t, traced.x, traced.levels,
                                 {"rhs": traced.f, "signals": signals})
    n, m = len(traced.x), len(signals)
    module = native.build(source, n, m, len(p))
    p = np.array(p, float)
    t_id = traced.t.get_id()
    uses_time = any(v.get_id() == t_id for e in traced.f + [
        e for _, exprs in traced.levels for e in exprs]
        for v in e.GetVariables())
    if integrator == "dopri5":
        loop = NativeSampledLoop(module, p, name, max_step_size, accuracy,
                                 max_step_size, max_steps)
    else:
        loop = NativeLoop(module, p, name, uses_time)

    def batched(fn, size):
        def evaluate(times, states):
            values = np.empty((times.size, size))
            fn(times, states, p, values)
            return values
        return evaluate

    return FastDiagram(loop, loop, "native", traced.signal_sizes,
                       batched(module.signals, m), batched(module.rhs_at, n),
                       module.first_violation, integrator=integrator)


def _symbolic(traced: Trace, name: str) -> FastDiagram:
    t, x, levels = traced.t, traced.x, traced.levels
    builder = DiagramBuilder()
    w_all = [v for names, _ in levels for v in names]
    system = builder.AddNamedSystem("compiled", SymbolicVectorSystem(
        time=t, state=x, input=w_all, dynamics=traced.f,
        output=[Expression(v) for v in x]))
    sources = _add_stages(builder, traced, system.get_output_port(),
                          dummy_state=True)
    if w_all:
        _connect_stacked(builder, sources[1:], system.get_input_port(),
                         "shared_values")
    fast = builder.Build()
    fast.set_name(name)
    # the signals by a separate diagram (no states to integrate): the
    # state enters as a fixed input
    probe_builder = DiagramBuilder()
    state_in = probe_builder.AddNamedSystem(
        "state", Multiplexer([len(x)]))
    probe_builder.ExportInput(state_in.get_input_port(0), "x")
    sources = _add_stages(probe_builder, traced, state_in.get_output_port(0),
                          dummy_state=False)
    signals = traced.stacked_signals
    probe = probe_builder.AddNamedSystem("signal_map", SymbolicVectorSystem(
        time=t, input=x + w_all, output=_expressions(signals)))
    _connect_stacked(probe_builder, sources, probe.get_input_port(),
                     "signal_inputs")
    probe_builder.ExportOutput(probe.get_output_port(), "signals")
    probe_diagram = probe_builder.Build()
    probe_context = probe_diagram.CreateDefaultContext()
    state_port = probe_diagram.get_input_port(0)
    signal_port = probe_diagram.get_output_port(0)

    def evaluate(times, states):
        values = np.empty((times.size, len(signals)))
        for k, tk in enumerate(times):
            probe_context.SetTime(tk)
            state_port.FixValue(probe_context, states[k])
            values[k] = signal_port.Eval(probe_context)
        return values

    return FastDiagram(fast, system, "symbolic", traced.signal_sizes,
                       evaluate)


def _add_stages(builder: DiagramBuilder, traced: Trace, state_port,
                dummy_state: bool) -> list:
    """One SymbolicVectorSystem per level of shared values, each fed the
    state and the earlier levels; returns the ports [x, w1, w2, ...].
    In a diagram that is integrated each stage needs its dummy state
    (see the module doc)."""
    t, x, levels = traced.t, traced.x, traced.levels
    sources = [state_port]
    for level, (_, exprs) in enumerate(levels):
        inputs = x + [v for names, _ in levels[:level] for v in names]
        stage = builder.AddNamedSystem(
            f"shared_{level + 1}",
            SymbolicVectorSystem(
                time=t, state=[Variable(f"s{level}_z")], input=inputs,
                dynamics=[Expression(0.0)], output=_expressions(exprs))
            if dummy_state else
            SymbolicVectorSystem(time=t, input=inputs,
                                 output=_expressions(exprs)))
        _connect_stacked(builder, sources, stage.get_input_port(),
                         f"shared_{level + 1}_inputs")
        sources.append(stage.get_output_port())
    return sources


def _connect_stacked(builder: DiagramBuilder, ports, to, name: str) -> None:
    """Connect the stacked ``ports`` to the input ``to`` (a Multiplexer
    when there is more than one)."""
    if len(ports) == 1:
        builder.Connect(ports[0], to)
        return
    mux = builder.AddNamedSystem(name, Multiplexer([p.size() for p in ports]))
    for i, port in enumerate(ports):
        builder.Connect(port, mux.get_input_port(i))
    builder.Connect(mux.get_output_port(0), to)

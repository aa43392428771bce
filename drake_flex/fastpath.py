"""The fast path: a built diagram compiled into Drake's C++ symbolic
systems, so that no Python runs inside the integrator.

The whole closed loop is converted to ``Expression`` (every system here is
a scalar-generic TemplateSystem), and its time derivatives and logged
signals are traced once. Drake evaluates Expression trees without common
subexpressions, so a value the models mark with ``linalg.shared`` (the
Schur complement and right-hand side of a mass-matrix solve, used several
times) becomes a variable w computed once per evaluation by a stage of its
own; a stage may read the state and earlier stages' values::

    x --> [stage 1: w1(t, x)] --> [stage 2: w2(t, x, w1)] --> ...
    ^                                                          |
    +--- [compiled: x' = f(t, x, w), output x] <-------- all w -+
    [signal_map: signals(t, x, w)]       (read by ``sample_signals``)

``compiled`` outputs its state only, so the loop through the stages is no
algebraic loop. There are no loggers in the compiled diagram (a periodic
logger bounds the integrator's step): a run keeps the integrator's dense
output and ``sample_signals`` evaluates the signals on the log period's
grid afterwards.
The compiled system's state vector and its order are the original
diagram's, so initial conditions, the divergence monitor and the logs
carry over unchanged.

pydrake 1.51 trap: a stateless ``SymbolicVectorSystem`` inside a diagram
with continuous state fails ``dynamics_.size() > 0`` when the derivatives
are evaluated, so every stage carries one dummy state z' = 0 (after the
compiled system's states in the diagram's state vector).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.symbolic import Expression, MakeVectorVariable, Variable
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    Multiplexer,
    SymbolicVectorSystem,
    VectorLogSink,
)

from drake_flex import linalg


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
class FastDiagram:
    """The compiled diagram, its stateful system, the system computing
    the logged signals and their names and sizes."""

    diagram: Diagram
    system: SymbolicVectorSystem
    signal_map: SymbolicVectorSystem
    signal_sizes: dict[str, int]

    def sample_signals(self, trajectory, times: np.ndarray) -> dict:
        """Signals name -> (times, values) at ``times`` from the dense
        output ``trajectory`` of the diagram's continuous state."""
        context = self.diagram.CreateDefaultContext()
        probe = self.signal_map.GetMyContextFromRoot(context)
        port = self.signal_map.get_output_port()
        states = trajectory.vector_values(times)
        values = np.empty((port.size(), times.size))
        for k, t in enumerate(times):
            context.SetTime(t)
            context.SetContinuousState(states[:, k])
            values[:, k] = port.Eval(probe)
        out, row = {}, 0
        for name, size in self.signal_sizes.items():
            out[name] = (times.copy(), values[row:row + size])
            row += size
        return out


def _expressions(values) -> list[Expression]:
    return [v if isinstance(v, Expression) else Expression(float(v))
            for v in np.asarray(values).flat]


def _stage(name: str, t: Variable, inputs, outputs) -> SymbolicVectorSystem:
    """A feedthrough stage, with its dummy state (see the module doc)."""
    return SymbolicVectorSystem(time=t, state=[Variable(f"{name}_z")],
                                input=inputs, dynamics=[Expression(0.0)],
                                output=_expressions(outputs))


def compile_diagram(diagram: Diagram, loggers: dict[str, VectorLogSink]
                    ) -> FastDiagram:
    """Trace the closed ``diagram`` (no free inputs) symbolically and build
    its C++ equivalent, computing the signals of ``loggers`` (by name).
    Raises RuntimeError when a system of the diagram has no symbolic
    form."""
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

    builder = DiagramBuilder()
    w_all = [v for names, _ in share.levels for v in names]
    system = builder.AddNamedSystem("compiled", SymbolicVectorSystem(
        time=t, state=x, input=w_all, dynamics=f,
        output=[Expression(v) for v in x]))
    sources = [system.get_output_port()]  # x, w1, w2, ... as ports
    for level, (_, exprs) in enumerate(share.levels):
        stage = builder.AddNamedSystem(
            f"shared_{level + 1}",
            _stage(f"s{level}", t, x + [v for nm, _ in share.levels[:level]
                                        for v in nm], exprs))
        _connect_stacked(builder, sources, stage.get_input_port(),
                         f"shared_{level + 1}_inputs")
        sources.append(stage.get_output_port())
    if w_all:
        _connect_stacked(builder, sources[1:], system.get_input_port(),
                         "shared_values")
    signals = [e for v in logged.values() for e in v]
    probe = builder.AddNamedSystem(
        "signal_map", _stage("signals", t, x + w_all, signals))
    _connect_stacked(builder, sources, probe.get_input_port(),
                     "signal_inputs")
    fast = builder.Build()
    fast.set_name(f"{diagram.get_name()}_compiled")
    return FastDiagram(fast, system, probe,
                       {name: len(v) for name, v in logged.items()})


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

"""The closed loop traced once (drake_flex.compiled.backends): the diagram
converted to ``Expression``, its time derivatives and logged signals, with the
values the models mark with ``linalg.shared`` replaced by variables w in
levels (a level reads the state and earlier levels), and the state
entries that track an input in error coordinates
(drake_flex.compiled.error_coordinates)."""

from __future__ import annotations

import contextlib
import dataclasses
import functools

import numpy as np
from pydrake.symbolic import Expression, MakeVectorVariable, Variable
from pydrake.systems.framework import (
    Diagram,
)
from pydrake.systems.primitives import (
    VectorLogSink,
)

from drake_flex.base import linalg
from drake_flex.compiled import error_coordinates
from drake_flex.compiled.expression_graph import Graph


class SharedValues:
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
    # k -> y_k: entry k of x is the error y_k - (the diagram's entry k)
    errors: dict[int, Expression] = dataclasses.field(default_factory=dict)

    def loop_state(self, x0: np.ndarray, t0: float = 0.0) -> np.ndarray:
        """The diagram's continuous state x0 (at t0) as the loop
        integrates it: entry k of ``errors`` as y_k(x0) - x0[k]."""
        z = np.array(x0, float)
        if self.errors:
            env = {v: float(x0[i]) for i, v in enumerate(self.x)
                   if i not in self.errors}
            env[self.t] = float(t0)
            for k, y in self.errors.items():
                z[k] = y.Evaluate(env) - z[k]
        return z

    @property
    def stacked_signals(self) -> list[Expression]:
        """Every logged signal's expressions, in ``signals``' order."""
        return [e for v in self.signals.values() for e in v]

    @property
    def signal_sizes(self) -> dict[str, int]:
        return {name: len(v) for name, v in self.signals.items()}

    @functools.cached_property
    def graph(self) -> tuple[Graph, list[int], list[int]]:
        """(graph, the derivatives' nodes, the stacked signals' nodes):
        the trace as one drake_flex.compiled.expression_graph, built on first
        use and shared by the backends' writers."""
        graph = Graph(self.t, self.x, self.levels)
        return (graph, [graph.add(e) for e in self.f],
                [graph.add(e) for e in self.stacked_signals])


def expressions(values) -> list[Expression]:
    return [v if isinstance(v, Expression) else Expression(float(v))
            for v in np.asarray(values).flat]


def symbolic_context(diagram: Diagram):
    """(sym, context, t, x): ``diagram`` converted to Expression and its
    default context at the time variable t with the continuous state the
    variables x."""
    sym = diagram.ToSymbolic()
    context = sym.CreateDefaultContext()
    x = list(MakeVectorVariable(context.num_continuous_states(), "x"))
    t = Variable("t")
    context.SetTime(Expression(t))
    context.SetContinuousState([Expression(v) for v in x])
    return sym, context, t, x


@contextlib.contextmanager
def tracing(share: SharedValues):
    """Evaluate a symbolic context with the models' shared values
    replaced by ``share``'s variables. numpy's object loops report the
    floating-point flags Drake's symbolic code leaves set (no float is
    computed here): not warnings."""
    with linalg.sharing(share), np.errstate(invalid="ignore",
                                            divide="ignore"):
        yield


def trace(diagram: Diagram, loggers: dict[str, VectorLogSink],
          errors: bool = True) -> Trace:
    """Trace the closed ``diagram`` (no free inputs) symbolically: its
    derivatives and the signals of ``loggers`` (by name), with the state
    entries that track an input in error coordinates (``errors`` False:
    every entry as the diagram has it). Raises RuntimeError when a
    system of the diagram has no symbolic form."""
    plain = diagram.CreateDefaultContext()  # refused before converting
    if plain.num_discrete_state_groups() or plain.num_abstract_states():
        raise RuntimeError("the fast path needs a diagram with continuous "
                           "state only")
    sym, context, t, x = symbolic_context(diagram)
    share = SharedValues()
    with tracing(share):
        f = expressions(sym.EvalTimeDerivatives(context).CopyToVector())
        logged = {}
        for name, logger in loggers.items():
            sink = sym.GetSubsystemByName(logger.get_name())
            logged[name] = expressions(sink.get_input_port().Eval(
                sink.GetMyContextFromRoot(context)))
    if not errors:
        return Trace(t, x, f, share.levels, logged)
    with np.errstate(invalid="ignore", divide="ignore"):  # as above
        tracks = error_coordinates.tracked(sym, x, t)
    return Trace(t, *error_coordinates.transform(
        t, x, f, share.levels, logged, tracks))


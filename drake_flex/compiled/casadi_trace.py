"""The traced closed loop (drake_flex.compiled.tracing) as CasADi SX
expressions: the nodes of the trace's graph
(drake_flex.compiled.expression_graph, each distinct subtree once) in
order, one SX node each. The shared values w of the trace's levels are
SX subexpressions of the state, so CasADi's algorithmic differentiation
sees through them and the Jacobian of x' = f(t, x) is exact.
"""

from __future__ import annotations

import dataclasses

import casadi as ca

from drake_flex.compiled.expression_graph import BINARY, UNARY, Graph
from drake_flex.compiled.tracing import Trace

# the C math functions by the same names in CasADi (pow is its power)
_FUNCTIONS = {name: getattr(ca, name) for name in UNARY.values()}
_FUNCTIONS.update({name: ca.power if name == "pow" else getattr(ca, name)
                   for name in BINARY.values()})
_RELATIONS = {
    "==": lambda a, b: a == b, "!=": lambda a, b: a != b,
    "<": lambda a, b: a < b, "<=": lambda a, b: a <= b,
    ">": lambda a, b: a > b, ">=": lambda a, b: a >= b,
}


def sx_nodes(graph: Graph, t: ca.SX, x: ca.SX,
             data: dict | None = None) -> list:
    """Every node of ``graph`` as SX of (t, x), in the graph's order; the
    numbers of ``data`` (node index -> SX, a parameter) as given."""
    values: list = []
    data = data or {}

    def formula(f: tuple):
        op = f[0]
        if op in ("true", "false"):
            return ca.SX(1 if op == "true" else 0)
        if op == "isnan":
            return values[f[1]] != values[f[1]]
        if op == "not":
            return ca.logic_not(formula(f[1]))
        if op in ("and", "or"):
            join = ca.logic_and if op == "and" else ca.logic_or
            out = formula(f[1])
            for part in f[2:]:
                out = join(out, formula(part))
            return out
        return _RELATIONS[op](values[f[1]], values[f[2]])

    for node in graph.nodes:
        op, args = node[0], node[1:]
        if op == "x":
            value = x[args[0]]
        elif op == "t":
            value = t
        elif op == "c":
            value = data.get(len(values))
            if value is None:
                value = ca.SX(args[0])
        elif op in ("+", "*"):
            value = values[args[0]]
            for a in args[1:]:
                value = value + values[a] if op == "+" else value * values[a]
        elif op == "/":
            value = values[args[0]] / values[args[1]]
        elif op == "?":
            value = ca.if_else(formula(args[0]), values[args[1]],
                               values[args[2]])
        else:
            value = _FUNCTIONS[op](*(values[a] for a in args))
        values.append(value)
    return values


@dataclasses.dataclass
class SXLoop:
    """x' = f(t, x, p) and the stacked logged signals s(t, x, p) as SX,
    p the trace's numbers that are data (drake_flex.compiled.expression_graph.
    split_numbers; empty unless asked for)."""

    t: ca.SX
    x: ca.SX
    p: ca.SX
    f: ca.SX
    signals: ca.SX
    uses_time: bool


def sx_loop(traced: Trace, slots: dict | None = None) -> SXLoop:
    """The trace's derivatives and signals as SX of (t, x, p), with the
    numbers of ``slots`` (node index -> slot of p) read from p."""
    t = ca.SX.sym("t")
    x = ca.SX.sym("x", len(traced.x))
    slots = slots or {}
    p = ca.SX.sym("p", max(slots.values(), default=-1) + 1)
    graph, f_nodes, signal_nodes = traced.graph
    values = sx_nodes(graph, t, x, {i: p[k] for i, k in slots.items()})
    f = ca.vertcat(*[values[i] for i in f_nodes])
    signals = ca.vertcat(*[values[i] for i in signal_nodes])
    uses_time = bool(ca.depends_on(ca.vertcat(f, signals), t))
    return SXLoop(t, x, p, f, signals, uses_time)

"""The traced closed loop (drake_flex.tracing) as CasADi SX expressions.

Drake's ``Expression`` trees are walked once (``Expression.Unapply``),
each distinct subtree becoming one SX node (hash-consing on the node's
kind and its children), like drake_flex.codegen does for C. The shared
values w of the trace's levels become SX subexpressions of the state, so
CasADi's algorithmic differentiation sees through them and the
Jacobian of x' = f(t, x) is exact.
"""

from __future__ import annotations

import dataclasses

import casadi as ca
from pydrake.symbolic import (
    Expression,
    ExpressionKind,
    Formula,
    FormulaKind,
    Variable,
)

from drake_flex.codegen import BINARY, UNARY
from drake_flex.tracing import Trace

# codegen's C functions by the same names in CasADi (pow is its power)
_UNARY = {kind: getattr(ca, name) for kind, name in UNARY.items()}
_BINARY = {kind: ca.power if name == "pow" else getattr(ca, name)
           for kind, name in BINARY.items()}
_BINARY[ExpressionKind.Div] = lambda a, b: a / b
_RELATION = {
    FormulaKind.Eq: lambda a, b: a == b, FormulaKind.Neq: lambda a, b: a != b,
    FormulaKind.Lt: lambda a, b: a < b, FormulaKind.Leq: lambda a, b: a <= b,
    FormulaKind.Gt: lambda a, b: a > b, FormulaKind.Geq: lambda a, b: a >= b,
}


class _Walker:
    """SX for Drake expressions, one node per distinct subtree."""

    def __init__(self, names: dict) -> None:
        self.names = names  # variable id -> SX
        self.memo: dict[tuple, int] = {}
        self.nodes: list = []

    def _node(self, key: tuple, make) -> int:
        index = self.memo.get(key)
        if index is None:
            index = len(self.nodes)
            self.nodes.append(make())
            self.memo[key] = index
        return index

    def __call__(self, e) -> ca.SX:
        return self.nodes[self._index(e)]

    def _index(self, e) -> int:
        if isinstance(e, Variable):
            e = Expression(e)
        if not isinstance(e, Expression):
            value = float(e)
            return self._node(("c", value), lambda: ca.SX(value))
        kind = e.get_kind()
        if kind == ExpressionKind.Constant:
            value = e.Evaluate()
            return self._node(("c", value), lambda: ca.SX(value))
        if kind == ExpressionKind.Var:
            var = next(iter(e.GetVariables()))
            if var.get_id() not in self.names:
                raise RuntimeError(f"casadi: the variable {var} is not an "
                                   "input")
            return self._node(("v", var.get_id()),
                              lambda: self.names[var.get_id()])
        _, args = e.Unapply()
        if kind == ExpressionKind.IfThenElse:
            cond = self.formula(args[0])
            a, b = (self._index(x) for x in args[1:])
            return self._node(("?", len(self.nodes)), lambda: ca.if_else(
                cond, self.nodes[a], self.nodes[b]))
        children = tuple(self._index(a) for a in args)
        values = [self.nodes[i] for i in children]
        return self._node((kind,) + children, lambda: _apply(kind, values))

    def formula(self, f: Formula):
        kind = f.get_kind()
        if kind == FormulaKind.True_:
            return ca.SX(1)
        if kind == FormulaKind.False_:
            return ca.SX(0)
        _, args = f.Unapply()
        if kind in _RELATION:
            a, b = (self(x) for x in args)
            return _RELATION[kind](a, b)
        if kind == FormulaKind.Not:
            return ca.logic_not(self.formula(args[0]))
        if kind in (FormulaKind.And, FormulaKind.Or):
            parts = [self.formula(a) for a in args]
            out = parts[0]
            for part in parts[1:]:
                out = (ca.logic_and(out, part) if kind == FormulaKind.And
                       else ca.logic_or(out, part))
            return out
        raise RuntimeError(f"casadi: no SX for the formula kind {kind}")


def _apply(kind, values: list) -> ca.SX:
    if kind == ExpressionKind.Add:
        out = values[0]
        for v in values[1:]:
            out = out + v
        return out
    if kind == ExpressionKind.Mul:
        out = values[0]
        for v in values[1:]:
            out = out * v
        return out
    if kind in _UNARY:
        return _UNARY[kind](values[0])
    if kind in _BINARY:
        return _BINARY[kind](values[0], values[1])
    raise RuntimeError(f"casadi: no SX for the expression kind {kind}")


@dataclasses.dataclass
class SXLoop:
    """x' = f(t, x) and the stacked logged signals s(t, x) as SX."""

    t: ca.SX
    x: ca.SX
    f: ca.SX
    signals: ca.SX
    uses_time: bool


def sx_loop(traced: Trace) -> SXLoop:
    """The trace's derivatives and signals as SX of (t, x)."""
    t = ca.SX.sym("t")
    x = ca.SX.sym("x", len(traced.x))
    names = {v.get_id(): x[i] for i, v in enumerate(traced.x)}
    names[traced.t.get_id()] = t
    walk = _Walker(names)
    for variables, exprs in traced.levels:
        for v, e in zip(variables, exprs, strict=True):
            names[v.get_id()] = walk(e)
    f = ca.vertcat(*[walk(e) for e in traced.f])
    signals = ca.vertcat(*[walk(e) for e in traced.stacked_signals])
    uses_time = bool(ca.depends_on(ca.vertcat(f, signals), t))
    return SXLoop(t, x, f, signals, uses_time)

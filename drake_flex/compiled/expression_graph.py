"""Drake symbolic expressions as one graph of distinct nodes, for the
writers of C (drake_flex.compiled.codegen) and of CasADi SX
(drake_flex.compiled.casadi_trace).

Drake evaluates an ``Expression`` by walking its tree, and a subtree used
twice is walked twice. ``Graph`` walks each expression once
(``Expression.Unapply``) and keeps one node per distinct subtree
(hash-consing on the node's kind and its children's nodes), children
before parents, so a writer emits the nodes in order, each once. A trace's
graph (``Trace.graph``) is built once per run and serves both writers.

Nodes are tuples: ``("x", i)`` input i, ``("t",)`` the time, ``("c",
value)`` a number, ``(op, child, ...)`` for op in ``+``, ``*``, ``/``,
``pow`` and the C math functions of UNARY and BINARY, and ``("?", cond,
a, b)`` with cond a formula: ``(relation, a, b)`` for relation in
``RELATIONS``, ``("isnan", a)``, ``("not", f)``, ``("and", f, ...)``,
``("or", f, ...)``, ``("true",)``, ``("false",)``.
"""

from __future__ import annotations

import math

from pydrake.symbolic import (
    Expression,
    ExpressionKind,
    Formula,
    FormulaKind,
    Variable,
)

# Drake expression kinds -> the C math functions (CasADi has the same
# names; codegen writes them, casadi_trace calls them)
UNARY = {
    ExpressionKind.Sin: "sin", ExpressionKind.Cos: "cos",
    ExpressionKind.Tan: "tan", ExpressionKind.Asin: "asin",
    ExpressionKind.Acos: "acos", ExpressionKind.Atan: "atan",
    ExpressionKind.Sinh: "sinh", ExpressionKind.Cosh: "cosh",
    ExpressionKind.Tanh: "tanh", ExpressionKind.Exp: "exp",
    ExpressionKind.Log: "log", ExpressionKind.Sqrt: "sqrt",
    ExpressionKind.Abs: "fabs", ExpressionKind.Ceil: "ceil",
    ExpressionKind.Floor: "floor",
}
BINARY = {
    ExpressionKind.Atan2: "atan2", ExpressionKind.Min: "fmin",
    ExpressionKind.Max: "fmax", ExpressionKind.Pow: "pow",
}
_OPS = {ExpressionKind.Add: "+", ExpressionKind.Mul: "*",
        ExpressionKind.Div: "/", **UNARY, **BINARY}
RELATIONS = {
    FormulaKind.Eq: "==", FormulaKind.Neq: "!=", FormulaKind.Lt: "<",
    FormulaKind.Leq: "<=", FormulaKind.Gt: ">", FormulaKind.Geq: ">=",
}


def is_structure(value: float) -> bool:
    """Whether a number is the expressions' structure (written into them)
    rather than data (read from a parameter vector, so that loops that
    differ only in their data share one compiled form): non-finite values
    and integers up to 16 in magnitude."""
    return not math.isfinite(value) or (value == int(value)
                                        and abs(value) <= 16.0)


def split_numbers(graph: Graph) -> tuple[tuple, list[float], dict]:
    """(key, data, slots): the graph's nodes with each number that is data
    replaced by its slot (the key of its structure), the data by slot,
    and node index -> slot. An exponent stays a number."""
    nodes = graph.nodes
    exponents = {n[2] for n in nodes if n[0] == "pow" and
                 nodes[n[2]][0] == "c"}
    slot_of: dict[float, int] = {}
    key, slots = [], {}
    for i, node in enumerate(nodes):
        if node[0] == "c" and i not in exponents and \
                not is_structure(node[1]):
            slots[i] = slot_of.setdefault(node[1], len(slot_of))
            key.append(("p", slots[i]))
        else:
            key.append(node)
    return tuple(key), list(slot_of), slots


class Graph:
    """The distinct nodes of a set of expressions in the variables
    ``inputs`` (``("x", i)``) and ``t`` (``("t",)``; None: no time)."""

    def __init__(self, t: Variable | None, inputs: list[Variable],
                 stages: list = ()) -> None:
        """``stages``: (variables, expressions) bound in order, each
        variable standing for its expression (a trace's shared values;
        a later stage may read the variables of earlier ones)."""
        self.nodes: list[tuple] = []
        self._index: dict[tuple, int] = {}
        self._names = {v.get_id(): self._node(("x", i))
                       for i, v in enumerate(inputs)}
        if t is not None:
            self._names[t.get_id()] = self._node(("t",))
        for variables, exprs in stages:
            for v, e in zip(variables, exprs, strict=True):
                self.bind(v, e)

    def _node(self, node: tuple) -> int:
        index = self._index.get(node)
        if index is None:
            index = self._index[node] = len(self.nodes)
            self.nodes.append(node)
        return index

    def bind(self, variable: Variable, e) -> None:
        """``variable`` stands for ``e`` (a shared value of a trace)."""
        self._names[variable.get_id()] = self.add(e)

    def add(self, e) -> int:
        """The node of the expression ``e`` (added with its subtrees)."""
        if isinstance(e, Variable):
            e = Expression(e)
        if not isinstance(e, Expression):
            return self._node(("c", float(e)))
        kind = e.get_kind()
        _, args = e.Unapply()  # a constant's value, a variable, children
        if kind == ExpressionKind.Constant:
            return self._node(("c", float(args[0])))
        if kind == ExpressionKind.Var:
            var = args[0]
            try:
                return self._names[var.get_id()]
            except KeyError:
                raise RuntimeError(
                    f"the variable {var} is not an input") from None
        if kind == ExpressionKind.IfThenElse:
            cond = self.formula(args[0])
            return self._node(("?", cond, self.add(args[1]),
                               self.add(args[2])))
        op = _OPS.get(kind)
        if op is None:
            raise RuntimeError(f"no node for the expression kind {kind}")
        return self._node((op,) + tuple(self.add(a) for a in args))

    def formula(self, f: Formula) -> tuple:
        kind = f.get_kind()
        if kind == FormulaKind.True_:
            return ("true",)
        if kind == FormulaKind.False_:
            return ("false",)
        _, args = f.Unapply()
        if kind in RELATIONS:
            return (RELATIONS[kind], self.add(args[0]), self.add(args[1]))
        if kind == FormulaKind.Isnan:
            return ("isnan", self.add(args[0]))
        if kind == FormulaKind.Not:
            return ("not", self.formula(args[0]))
        if kind in (FormulaKind.And, FormulaKind.Or):
            op = "and" if kind == FormulaKind.And else "or"
            return (op,) + tuple(self.formula(a) for a in args)
        raise RuntimeError(f"no node for the formula kind {kind}")

    def needed(self, outputs: list[int]) -> list[int]:
        """The nodes ``outputs`` depend on (themselves included), in
        order: children before parents."""
        seen = set()
        stack = list(outputs)
        while stack:
            i = stack.pop()
            if i in seen:
                continue
            seen.add(i)
            stack.extend(children(self.nodes[i]))
        return sorted(seen)


def children(node: tuple) -> list[int]:
    """The nodes a node reads (for ``?``, those of its formula too)."""
    op = node[0]
    if op in ("x", "t", "c"):
        return []
    if op == "?":
        return _formula_nodes(node[1]) + [node[2], node[3]]
    return list(node[1:])


def _formula_nodes(f: tuple) -> list[int]:
    op = f[0]
    if op in ("true", "false"):
        return []
    if op in ("not", "and", "or"):
        return [i for part in f[1:] for i in _formula_nodes(part)]
    return list(f[1:])  # a relation or isnan

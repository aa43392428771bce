"""C source from Drake symbolic expressions, with common subexpressions.

Drake evaluates an ``Expression`` by walking its tree: every product calls
``pow`` for each factor, every variable is a hash-table lookup in a freshly
built ``Environment``, and a subtree used twice is evaluated twice. This
module walks the tree once (``Expression.Unapply``), gives every distinct
subtree one temporary (hash-consing on the node's kind and its children's
temporaries) and writes straight-line C. Integer powers become products,
``pow(x, 0.5)`` ``sqrt``.

``c_source`` writes functions
``static void NAME(double t, const double* x, const double* p, double* out)``:
``inputs`` name the entries of ``x`` in order, the outputs are the entries
of ``out``, ``t`` is the time variable (or None). Numbers other than small
integers are not written into the source but read from the parameter
vector ``p`` (returned beside the source): two loops that differ only in
their numbers (a sweep over a payload, say) have the same source and share
one compiled module.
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

# Drake expression kinds -> the C math functions (drake_flex.casadi_trace
# takes CasADi's functions of the same names)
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
_RELATION = {
    FormulaKind.Eq: "==", FormulaKind.Neq: "!=", FormulaKind.Lt: "<",
    FormulaKind.Leq: "<=", FormulaKind.Gt: ">", FormulaKind.Geq: ">=",
}


def _literal(value: float) -> str:
    if math.isnan(value):
        return "NAN"
    if math.isinf(value):
        return "INFINITY" if value > 0 else "(-INFINITY)"
    return repr(float(value))


class _Parameters:
    """The numbers of a source: each distinct value one slot of p."""

    def __init__(self) -> None:
        self.values: list[float] = []
        self.slot: dict[float, str] = {}

    def __call__(self, value: float) -> str:
        if not math.isfinite(value) or (value == int(value)
                                        and abs(value) <= 16.0):
            return _literal(value)  # structure, not data
        if value not in self.slot:
            self.slot[value] = f"p[{len(self.values)}]"
            self.values.append(value)
        return self.slot[value]


class _Writer:
    """Straight-line C for a set of expressions, one temporary per
    distinct subtree."""

    def __init__(self, names: dict, number: _Parameters) -> None:
        self.names = names  # variable id -> C expression
        self.number = number
        self.memo: dict[tuple, str] = {}
        self.lines: list[str] = []

    def _temp(self, key: tuple, code: str) -> str:
        name = self.memo.get(key)
        if name is None:
            name = f"v{len(self.memo)}"
            self.memo[key] = name
            self.lines.append(f"  const double {name} = {code};")
        return name

    def expression(self, e) -> str:
        if isinstance(e, Variable):
            e = Expression(e)
        if not isinstance(e, Expression):
            return self.number(float(e))
        kind = e.get_kind()
        if kind == ExpressionKind.Constant:
            return self.number(e.Evaluate())
        if kind == ExpressionKind.Var:
            var = next(iter(e.GetVariables()))
            try:
                return self.names[var.get_id()]
            except KeyError:
                raise RuntimeError(
                    f"codegen: the variable {var} is not an input") from None
        _, args = e.Unapply()
        if kind == ExpressionKind.Add:
            terms = [self.expression(a) for a in args]
            return self._temp(("+",) + tuple(terms), " + ".join(terms))
        if kind == ExpressionKind.Mul:
            factors = [self.expression(a) for a in args]
            return self._temp(("*",) + tuple(factors), " * ".join(factors))
        if kind == ExpressionKind.Div:
            a, b = (self.expression(a) for a in args)
            return self._temp(("/", a, b), f"{a} / {b}")
        if kind == ExpressionKind.Pow:
            return self._power(*args)
        if kind in UNARY:
            a = self.expression(args[0])
            return self._temp((UNARY[kind], a), f"{UNARY[kind]}({a})")
        if kind in BINARY:
            a, b = (self.expression(a) for a in args)
            fn = BINARY[kind]
            return self._temp((fn, a, b), f"{fn}({a}, {b})")
        if kind == ExpressionKind.IfThenElse:
            cond = self.formula(args[0])
            a, b = (self.expression(a) for a in args[1:])
            return self._temp(("?", cond, a, b), f"({cond}) ? {a} : {b}")
        raise RuntimeError(f"codegen: no C for the expression kind {kind}")

    def _power(self, base, exponent) -> str:
        b = self.expression(base)
        if isinstance(exponent, Expression) and \
                exponent.get_kind() == ExpressionKind.Constant:
            p = exponent.Evaluate()
            if p == 0.5:
                return self._temp(("sqrt", b), f"sqrt({b})")
            if p == int(p) and 1 <= abs(p) <= 4:
                product = " * ".join([b] * int(abs(p)))
                code = product if p > 0 else f"1.0 / ({product})"
                return self._temp(("^", b, p), code)
        e = self.expression(exponent)
        return self._temp(("pow", b, e), f"pow({b}, {e})")

    def formula(self, f: Formula) -> str:
        kind = f.get_kind()
        if kind == FormulaKind.True_:
            return "1"
        if kind == FormulaKind.False_:
            return "0"
        fn, args = f.Unapply()
        if kind in _RELATION:
            a, b = (self.expression(a) for a in args)
            return f"({a} {_RELATION[kind]} {b})"
        if kind == FormulaKind.Isnan:
            return f"isnan({self.expression(args[0])})"
        if kind == FormulaKind.Not:
            return f"!({self.formula(args[0])})"
        if kind in (FormulaKind.And, FormulaKind.Or):
            op = " && " if kind == FormulaKind.And else " || "
            return "(" + op.join(self.formula(a) for a in args) + ")"
        raise RuntimeError(f"codegen: no C for the formula kind {kind}")


def c_source(t: Variable | None, inputs: list[Variable],
             stages: list[tuple[list[Variable], list[Expression]]],
             functions: dict[str, list[Expression]]
             ) -> tuple[str, list[float]]:
    """(C source, p) of one function per entry of ``functions`` (name ->
    outputs), each ``static void name(double t, const double* x, const
    double* p, double* out)``.

    ``stages`` are values computed in order before the outputs, each
    (variables, expressions): a later stage and the outputs may read the
    variables of the earlier ones (the fast path's shared values).
    """
    number = _Parameters()
    parts = []
    for name, outputs in functions.items():
        names = {v.get_id(): f"x[{i}]" for i, v in enumerate(inputs)}
        if t is not None:
            names[t.get_id()] = "t"
        writer = _Writer(names, number)
        for variables, exprs in stages:
            for v, e in zip(variables, exprs, strict=True):
                names[v.get_id()] = writer.expression(e)
        results = [writer.expression(e) for e in outputs]
        body = writer.lines + [f"  out[{i}] = {r};" for i, r in
                               enumerate(results)]
        parts.append(
            f"static void {name}(double t, const double* x, "
            "const double* p, double* out) {\n"
            "  (void)t; (void)x; (void)p;\n" + "\n".join(body) + "\n}\n")
    return "\n".join(parts), number.values

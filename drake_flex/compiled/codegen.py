"""C source from Drake symbolic expressions, with common subexpressions.

Drake evaluates an ``Expression`` by walking its tree: every product calls
``pow`` for each factor, every variable is a hash-table lookup in a freshly
built ``Environment``, and a subtree used twice is evaluated twice. This
module writes the distinct nodes of a drake_flex.compiled.expression_graph (one
walk of the trees) as straight-line C, one temporary per node. Integer
powers become products, ``pow(x, 0.5)`` ``sqrt``.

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

from pydrake.symbolic import Expression, Variable

from drake_flex.compiled.expression_graph import Graph, is_structure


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
        if is_structure(value):
            return _literal(value)  # structure, not data
        if value not in self.slot:
            self.slot[value] = f"p[{len(self.values)}]"
            self.values.append(value)
        return self.slot[value]


class _Function:
    """One C function's body: the graph's nodes it needs, in order."""

    def __init__(self, graph: Graph, number: _Parameters) -> None:
        self.graph, self.number = graph, number
        self.names: dict[int, str] = {}
        self.lines: list[str] = []

    def name(self, i: int) -> str:
        """The C of node i: a temporary, an input, the time or a number
        (numbers are named when used, so an exponent never takes a slot
        of p)."""
        node = self.graph.nodes[i]
        if node[0] == "c":
            return self.number(node[1])
        return self.names[i]

    def write(self, outputs: list[int]) -> list[str]:
        for i in self.graph.needed(outputs):
            node = self.graph.nodes[i]
            if node[0] == "x":
                self.names[i] = f"x[{node[1]}]"
            elif node[0] == "t":
                self.names[i] = "t"
            elif node[0] != "c":
                temp = self.names[i] = f"v{len(self.lines)}"
                self.lines.append(f"  const double {temp} = "
                                  f"{self._code(node)};")
        return self.lines + [f"  out[{k}] = {self.name(i)};"
                             for k, i in enumerate(outputs)]

    def _code(self, node: tuple) -> str:
        op, args = node[0], node[1:]
        if op in ("+", "*"):
            return f" {op} ".join(self.name(a) for a in args)
        if op == "/":
            return f"{self.name(args[0])} / {self.name(args[1])}"
        if op == "pow":
            return self._power(*args)
        if op == "?":
            return (f"({self.formula(args[0])}) ? {self.name(args[1])} : "
                    f"{self.name(args[2])}")
        return f"{op}({', '.join(self.name(a) for a in args)})"

    def _power(self, base: int, exponent: int) -> str:
        b = self.name(base)
        node = self.graph.nodes[exponent]
        if node[0] == "c":
            p = node[1]
            if p == 0.5:
                return f"sqrt({b})"
            if p == int(p) and 1 <= abs(p) <= 4:
                product = " * ".join([b] * int(abs(p)))
                return product if p > 0 else f"1.0 / ({product})"
        return f"pow({b}, {self.name(exponent)})"

    def formula(self, f: tuple) -> str:
        op = f[0]
        if op == "true":
            return "1"
        if op == "false":
            return "0"
        if op == "isnan":
            return f"isnan({self.name(f[1])})"
        if op == "not":
            return f"!({self.formula(f[1])})"
        if op in ("and", "or"):
            join = " && " if op == "and" else " || "
            return "(" + join.join(self.formula(g) for g in f[1:]) + ")"
        return f"({self.name(f[1])} {op} {self.name(f[2])})"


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
    graph = Graph(t, inputs, stages)
    return graph_source(graph, {name: [graph.add(e) for e in outputs]
                                for name, outputs in functions.items()})


def graph_source(graph: Graph, functions: dict[str, list[int]]
                 ) -> tuple[str, list[float]]:
    """(C source, p) of one function per entry of ``functions`` (name ->
    the graph's output nodes), as ``c_source``."""
    number = _Parameters()
    parts = []
    for name, outputs in functions.items():
        body = _Function(graph, number).write(outputs)
        parts.append(
            f"static void {name}(double t, const double* x, "
            "const double* p, double* out) {\n"
            "  (void)t; (void)x; (void)p;\n" + "\n".join(body) + "\n}\n")
    return "\n".join(parts), number.values

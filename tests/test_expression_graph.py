"""The trace's graph of distinct subexpressions
(drake_flex.compiled.expression_graph): each distinct subtree is one node, a
node's children come before it, and CasADi's SX from the graph
(drake_flex.compiled.casadi_trace) evaluates as Drake does."""

import casadi as ca
import numpy as np
from pydrake.symbolic import Variable, cos, sin
import pytest
from test_codegen import _expressions, t, x, y, z

from drake_flex.compiled.casadi_trace import sx_nodes
from drake_flex.compiled.expression_graph import Graph, children


def test_a_repeated_subtree_is_one_node():
    graph = Graph(t, [x, y, z])
    s = x * y + 1.5  # read by both functions, and by a second expression
    a = graph.add(sin(s) + cos(s))
    b = graph.add(sin(s) * z)
    sums = [n for n in graph.nodes if n[0] == "+"]
    assert len(sums) == 2  # s and sin(s) + cos(s)
    assert len([n for n in graph.nodes if n[0] == "sin"]) == 1
    assert graph.add(sin(s) + cos(s)) == a and graph.add(sin(s) * z) == b


def test_children_come_before_their_parents():
    graph = Graph(t, [x, y, z])
    outputs = [graph.add(e) for e in _expressions()]
    for i, node in enumerate(graph.nodes):
        assert all(c < i for c in children(node)), node
    needed = graph.needed(outputs[:2])
    assert needed == sorted(needed) and set(outputs[:2]) <= set(needed)
    assert outputs[-1] not in needed  # t^2 - 3t: not in the first two


def test_a_variable_that_is_not_an_input_is_refused():
    with pytest.raises(RuntimeError, match="w is not an input"):
        Graph(t, [x]).add(x + Variable("w"))


def test_the_sx_of_the_graph_evaluates_as_drake():
    exprs = _expressions()
    graph = Graph(t, [x, y, z])
    outputs = [graph.add(e) for e in exprs]
    ts, xs = ca.SX.sym("t"), ca.SX.sym("x", 3)
    values = sx_nodes(graph, ts, xs)
    f = ca.Function("f", [ts, xs], [ca.vertcat(*[values[i]
                                                 for i in outputs])])
    rng = np.random.default_rng(7)
    for _ in range(20):
        point = rng.uniform(-2.0, 2.0, 3)
        time = float(rng.uniform(0.0, 3.0))
        env = {x: point[0], y: point[1], z: point[2], t: time}
        expected = [e.Evaluate(env) for e in exprs]
        np.testing.assert_allclose(np.array(f(time, point)).ravel(),
                                   expected, rtol=1e-13, atol=1e-13)

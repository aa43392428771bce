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

import numpy as np
from pydrake.systems.framework import (
    Diagram,
)
from pydrake.systems.primitives import (
    VectorLogSink,
)

from drake_flex import codegen, native
from drake_flex.fast_diagram import FastDiagram
from drake_flex.native_loop import NativeLoop, NativeSampledLoop
from drake_flex.symbolic_loop import symbolic_loop
from drake_flex.tracing import Trace, trace

BACKENDS = ("native", "symbolic")
# who integrates a native loop: Drake's Simulator, or the loop itself in C
INTEGRATORS = ("dopri5", "drake")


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
    return symbolic_loop(traced, name)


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


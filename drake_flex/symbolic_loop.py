"""The symbolic backend (drake_flex.fastpath): the traced loop as Drake's
own ``SymbolicVectorSystem``s, one stage per level of shared values."""

from __future__ import annotations

import numpy as np
from pydrake.symbolic import Expression, Variable
from pydrake.systems.framework import (
    DiagramBuilder,
)
from pydrake.systems.primitives import (
    Multiplexer,
    SymbolicVectorSystem,
)

from drake_flex.fast_diagram import FastDiagram
from drake_flex.tracing import Trace, expressions


def symbolic_loop(traced: Trace, name: str) -> FastDiagram:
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
        time=t, input=x + w_all, output=expressions(signals)))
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
                dynamics=[Expression(0.0)], output=expressions(exprs))
            if dummy_state else
            SymbolicVectorSystem(time=t, input=inputs,
                                 output=expressions(exprs)))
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

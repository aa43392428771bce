"""The casadi backend (drake_flex.compiled.backends): the traced loop as CasADi
SX expressions (drake_flex.compiled.casadi_trace), integrated by SUNDIALS'
CVODES (BDF, Newton iterations on the exact Jacobian from CasADi's algorithmic
differentiation) through CasADi's ``integrator``. It needs no C compiler
and no Python headers: CasADi evaluates the expressions in its own
virtual machine.

The CasADi functions of a loop structure (its numbers read from a
parameter vector, as the native backend's are) are built once per
process and kept for the next loop of that structure (``KEPT`` of them):
the runs of a sweep, or a benchmark's repeats, build them once. Each
loop keeps its own arrays for them, so loops run in threads at once do
not share state.

CVODES integrates over one chunk of the log grid per update of a Drake
system (drake_flex.compiled.backends.sampled, every ``PERIOD`` s) and restarts
at the next: the divergence limits are checked on every logged state,
and a run that leaves them stops at the first logged time outside. Each
restart begins again at order 1 with a small step, so the chunk is not
shorter than 0.5 s: on the short loops the restarts are much of CVODES's
work.

Its tolerances are rtol = atol = TOLERANCE x ``accuracy``: at the
accuracy itself, CVODES's states on bench.py's flex2 + dynamic loops
were 1.2-11x the accuracy away from a reference solution (dopri5's,
which its stability bound keeps to small steps, at most 0.49x), and the
thesis table 4-3's K1 = 400 final error moved in its third digit; at a
tenth they were 0.14-2.3x, for about the same wall time
(benchmarks/bench_accuracy.py).
"""

from __future__ import annotations

from collections import OrderedDict
import threading

import casadi as ca
import numpy as np

from drake_flex.base import interrupts
from drake_flex.compiled.backends.loop import signal_table, violation
from drake_flex.compiled.backends.sampled import SampledLoop
from drake_flex.compiled.casadi_trace import sx_loop
from drake_flex.compiled.expression_graph import split_numbers
from drake_flex.compiled.tracing import Trace

PERIOD = 0.5  # simulated time per CVODES call [s] (module doc)
BLOCK = 256  # samples of the signals per call (collect)
KEPT = 8  # loop structures (and integrators of each) kept in a process
TOLERANCE = 0.1  # CVODES's rtol = atol per unit of accuracy (module doc)


class _Compiled:
    """A loop structure's CasADi functions (shared by the runs of loops
    that differ only in their numbers, which they read from p): the DAE
    of one chunk, x' = f(t0 + tau, x; [t0, p]), its CVODES integrators by
    output grid and options, the signals and the derivatives."""

    def __init__(self, traced: Trace, slots: dict) -> None:
        sx = sx_loop(traced, slots)
        self.n = int(sx.x.numel())
        t0, tau = ca.SX.sym("t0"), sx.t
        self.dae = {"x": sx.x, "p": ca.vertcat(t0, sx.p), "t": tau,
                    "ode": ca.substitute(sx.f, sx.t, t0 + tau)}
        self.signals = ca.Function("signals", [sx.t, sx.x, sx.p],
                                   [sx.signals])
        self.n_signals = int(sx.signals.numel())
        # mapped once over a block (p the same for all): a map over all k
        # samples costs about 1 us per sample to build
        self.mapped = self.signals.map("mapped", "serial", BLOCK, [2], [])
        self.f = ca.Function("f", [sx.t, sx.x, sx.p], [sx.f])
        self.integrators: OrderedDict = OrderedDict()

    def integrator(self, offsets: np.ndarray, options: dict,
                   options_key: tuple) -> ca.Function:
        """CVODES from tau = 0 to each of ``offsets``, built once."""
        key = (np.round(offsets, 12).tobytes(), options_key)
        with _LOCK:
            f = self.integrators.get(key)
            if f is None:
                f = self.integrators[key] = ca.integrator(
                    "cvodes", "cvodes", self.dae, 0.0, list(offsets),
                    options)
                while len(self.integrators) > KEPT:
                    self.integrators.popitem(last=False)
            self.integrators.move_to_end(key)
        return f


_COMPILED: OrderedDict = OrderedDict()  # structure key -> _Compiled
_LOCK = threading.Lock()  # for both caches (runs in threads share them)


def compiled(traced: Trace) -> tuple[_Compiled, np.ndarray]:
    """The loop's CasADi functions (built, or kept from a loop of the same
    structure in this process) and its data p."""
    graph, f_nodes, signal_nodes = traced.graph
    structure, data, slots = split_numbers(graph)
    key = (len(traced.x), structure, tuple(f_nodes), tuple(signal_nodes))
    with _LOCK:
        entry = _COMPILED.get(key)
        if entry is None:
            entry = _COMPILED[key] = _Compiled(traced, slots)
            while len(_COMPILED) > KEPT:
                _COMPILED.popitem(last=False)
        _COMPILED.move_to_end(key)
    return entry, np.array(data, float)


class CasadiLoop(SampledLoop):
    """The traced loop integrated by CVODES in a Drake system's updates."""

    backend = "casadi"

    def __init__(self, traced: Trace, name: str, integrator: str = "cvodes",
                 accuracy: float = 1e-6, max_step_size: float = 0.01,
                 max_steps: float = 1e9) -> None:
        if integrator != "cvodes":
            raise ValueError(f"the casadi backend's integrator must be "
                             f"cvodes, got {integrator!r}")
        self._compiled, self._data = compiled(traced)
        self.trace = traced  # its state is the trace's (error coordinates)
        self.sizes = traced.signal_sizes
        self._options = {"abstol": TOLERANCE * accuracy,
                         "reltol": TOLERANCE * accuracy,
                         "max_step_size": max_step_size,
                         "max_num_steps": int(min(max_steps, 2**31 - 1)),
                         "show_eval_warnings": False,
                         "disable_internal_warnings": True}
        self._options_key = tuple(sorted(self._options.items()))
        self._buffers: dict[int, tuple] = {}  # this loop's, by integrator
        self._counts = dict.fromkeys(("nsteps", "nfevals", "netfails",
                                      "nlinsetups"), 0)
        SampledLoop.__init__(self, self._compiled.n, 0, PERIOD, name)

    def prepare(self, times, limits, names) -> None:
        super().prepare(times, limits, names)
        self._counts = dict.fromkeys(self._counts, 0)

    def step(self, t_from, t_to, x, w) -> None:
        k0 = self.next
        k1 = int(np.searchsorted(self.times, t_to, side="right"))
        grid = self.times[k0:k1]
        if self.next == 0 and grid.size and grid[0] == t_from:
            self.keep(x[None, :], 1)  # the initial state
            grid, k0 = grid[1:], k0 + 1
        ends = grid if grid.size and grid[-1] == t_to else \
            np.append(grid, t_to)
        run, x0, p, xs, buf = self._buffer(ends - t_from)
        x0[:], p[0], p[1:] = x, t_from, self._data
        try:
            run()
        except RuntimeError as err:  # CasADi's, or a Ctrl-C it caught
            interrupts.reraise(err)
            self.stopped(t_from, x, "the integrator failed: " +
                         _reason(str(err), t_from, t_to))
            return
        stats = buf.stats()
        for key in self._counts:
            self._counts[key] += int(stats.get(key, 0))
        out = ~np.isfinite(xs) | (np.abs(xs) > self.limits)
        if out.any():  # the first logged state out of its limits
            i = int(np.flatnonzero(out.any(axis=1))[0])
            self.keep(xs[:i], min(i, grid.size))
            self.stopped(ends[i], xs[i], violation(xs[i], self.limits,
                                                   self.names))
            return
        self.keep(xs[:grid.size], grid.size)
        x[:] = xs[-1]
        self.reached(t_to, x)

    def _buffer(self, offsets: np.ndarray) -> tuple:
        """(run, x0, p, out, buf) of the integrator to ``offsets``:
        ``run()`` integrates from the arrays x0 and p = [t0, data] into
        out[len(offsets), n], which CasADi reads and writes in place (its
        buffer interface: no conversion of its matrices). The arrays are
        this loop's own."""
        f = self._compiled.integrator(offsets, self._options,
                                      self._options_key)
        entry = self._buffers.get(id(f))
        if entry is None or entry[0] is not f:
            x0, p = np.zeros(self.n), np.zeros(1 + self._data.size)
            out = np.zeros((offsets.size, self.n))  # = xf, column-major
            buf, run = f.buffer()
            buf.set_arg(f.index_in("x0"), memoryview(x0))
            buf.set_arg(f.index_in("p"), memoryview(p))
            buf.set_res(f.index_out("xf"), memoryview(out))
            entry = self._buffers[id(f)] = (f, run, x0, p, out, buf)
        return entry[1:]

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        """x' = f(t, x), evaluated by CasADi (as native's)."""
        return np.array(self._compiled.f(t, x, self._data)).ravel()

    def steps_over(self, x: np.ndarray, t0: float, window: float,
                   accuracy: float) -> int:
        """CVODES's steps from the state x at t0 over ``window`` s at
        rtol = atol = ``accuracy`` (benchmarks/bench_choice.py)."""
        options = dict(self._options, abstol=accuracy, reltol=accuracy)
        f = ca.integrator("window", "cvodes", self._compiled.dae, 0.0,
                          [window], options)
        f(x0=np.asarray(x, float), p=np.concatenate([[t0], self._data]))
        return int(f.stats()["nsteps"])

    def collect(self, times: np.ndarray) -> dict:
        times = np.ascontiguousarray(times, float)
        k = times.size
        states = self.states_at(times, _linear)
        m = self._compiled.n_signals
        values = np.zeros((m, k))
        block = BLOCK  # the signals on BLOCK samples per call
        t_in, x_in = np.zeros(block), np.zeros((block, self.n))
        out = np.zeros((block, m))  # = m x block, by column
        buf, run = self._compiled.mapped.buffer()
        for arg, array in enumerate((t_in, x_in, self._data)):
            buf.set_arg(arg, memoryview(array))
        buf.set_res(0, memoryview(out))
        for k0 in range(0, k, block):
            k1 = min(k0 + block, k)
            t_in[:k1 - k0], x_in[:k1 - k0] = times[k0:k1], states[k0:k1]
            run()
            values[:, k0:k1] = out[:k1 - k0].T
        return signal_table(self.sizes, times, values)

    def statistics(self) -> dict:
        c = self._counts
        return {"scheme": "cvodes (casadi, BDF)",
                "num_steps_taken": c["nsteps"],
                "num_step_rejections": c["netfails"],
                "num_derivative_evaluations": c["nfevals"],
                "num_jacobian_evaluations": c["nlinsetups"],
                "num_updates": self.updates}


def _linear(knots: np.ndarray, states: np.ndarray,
            times: np.ndarray) -> np.ndarray:
    """states[k, n] at ``times``, linear between the kept states."""
    return np.column_stack([np.interp(times, knots, s) for s in states.T])


def _reason(message: str, t_from: float, t_to: float) -> str:
    """CVODES's failure as one line, with where it happened."""
    for code, why in (("TOO_MUCH_WORK", "it took more than max_steps "
                       "steps"),
                      ("CONV_FAIL", "its Newton iterations did not "
                       "converge"),
                      ("ERR_FAIL", "its error test failed repeatedly"),
                      ("RHSFUNC", "the derivatives are not finite")):
        if code in message:
            return f"CVODES: {why} between t = {t_from:.4g} and " \
                   f"{t_to:.4g} s"
    line = message.strip().splitlines()[-1] if message.strip() else "?"
    return f"CVODES: {line[:160]} between t = {t_from:.4g} and {t_to:.4g} s"

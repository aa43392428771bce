"""An open-loop system replayed from a recorded input, compiled: a Drake
diagram with one input port u and continuous state only, traced once
with u as variables (drake_flex.compiled.tracing's way: Drake's symbolic
form, the shared values in levels), written as CasADi SX
(drake_flex.compiled.casadi_trace) and integrated over the record's
samples by CasADi's fixed-step Runge-Kutta integrator (``rk``: the
classical fourth order, ``substeps`` steps per sample), one step per
sample mapped over the record by ``mapaccum``.

Between the samples t_k and t_k+1 the input is a polynomial in the time
since t_k, u(tau) = sum_j c_j tau^j, its coefficients per sample given
(``pieces``): a zero-order hold is degree 0, a first-order hold 1, and a
cubic spline's values, rates and accelerations 3, so the integrator
never meets a jump inside its step. The numbers of the trace are data
(drake_flex.compiled.expression_graph.split_numbers): the CasADi function
of one structure and record length is built once per process and serves
every replay of the same system with other numbers (a fit's trials).

``substeps`` None takes the fewest steps per sample that keep h rho /
substeps within STEP_BOUND, rho the spectral radius of the Jacobian of
x' = f at the start. On the rotary link's record (2 ms samples, rho 332
/s with three modes: h rho 0.66) the gauge angle's error against Drake's
Simulator at an accuracy of 1e-11 over 0.5 s was 1.2e-6 rad at 4 steps
per sample, 7.6e-8 at 8 and 4.8e-9 at 16 (the fourth order), of a 0.08
rad peak; STEP_BOUND 0.1 takes 7.
"""

from __future__ import annotations

from collections import OrderedDict
import math

import casadi as ca
import numpy as np
from pydrake.symbolic import Expression, MakeVectorVariable
from pydrake.systems.framework import Diagram

from drake_flex.compiled.casadi_trace import sx_nodes
from drake_flex.compiled.expression_graph import Graph, split_numbers
from drake_flex.compiled.tracing import (
    SharedValues,
    expressions,
    symbolic_context,
    tracing,
)

STEP_BOUND = 0.1  # h rho per Runge-Kutta step (module doc)
MAX_SUBSTEPS = 64
KEPT = 16  # CasADi functions kept in a process (module doc)
_FUNCTIONS: OrderedDict = OrderedDict()


class Rollout:
    """The diagram's x' = f(t, x, u) and its output y(t, x, u), traced
    once (module doc)."""

    def __init__(self, diagram: Diagram, output: int = 0) -> None:
        context = diagram.CreateDefaultContext()
        if context.num_discrete_state_groups() or \
                context.num_abstract_states():
            raise RuntimeError("a rollout needs a system with continuous "
                               "state only")
        if diagram.num_input_ports() != 1:
            raise RuntimeError("a rollout needs a system with one input "
                               "port (the recorded input)")
        self.x0 = context.get_continuous_state_vector().CopyToVector()
        sym, ctx, t, x = symbolic_context(diagram)
        self.n = len(x)
        self.m = sym.get_input_port(0).size()
        u = list(MakeVectorVariable(self.m, "u"))
        sym.get_input_port(0).FixValue(ctx, [Expression(v) for v in u])
        share = SharedValues()
        with tracing(share):
            f = expressions(sym.EvalTimeDerivatives(ctx).CopyToVector())
            y = expressions(sym.get_output_port(output).Eval(ctx))
        graph = Graph(t, x + u, share.levels)
        self._f = [graph.add(e) for e in f]
        self._y = [graph.add(e) for e in y]
        self.n_y = len(y)
        self._graph = graph
        key, self.data, self._slots = split_numbers(graph)
        self.key = (key, tuple(self._f), tuple(self._y), self.n, self.m)

    def _sx(self):
        t = ca.SX.sym("t")
        x = ca.SX.sym("x", self.n)
        u = ca.SX.sym("u", self.m)
        p = ca.SX.sym("p", len(self.data))
        values = sx_nodes(self._graph, t, ca.vertcat(x, u),
                          {i: p[k] for i, k in self._slots.items()})
        return (t, x, u, p, ca.vertcat(*[values[i] for i in self._f]),
                ca.vertcat(*[values[i] for i in self._y]))

    def substeps_for(self, h: float, x0: np.ndarray, u0: np.ndarray,
                     bound: float = STEP_BOUND) -> int:
        """The Runge-Kutta steps per sample of length ``h`` that keep h
        rho / steps within ``bound`` (module doc), rho from the Jacobian
        at (0, x0, u0)."""
        t, x, u, p, f, _ = self._sx()
        J = ca.Function("J", [t, x, u, p], [ca.jacobian(f, x)])
        A = np.array(J(0.0, x0, u0, self.data), float)
        if not np.all(np.isfinite(A)):
            raise ValueError("the system's Jacobian at the start is not "
                             "finite")
        rho = float(np.max(np.abs(np.linalg.eigvals(A)))) if A.size else 0
        return min(MAX_SUBSTEPS, max(1, math.ceil(h * rho / bound)))

    def discrete(self, h: float, substeps: int, points: int = 1,
                 jacobians: bool = True) -> ca.Function:
        """x[k+1] = F(x[k], u[k]) over a period ``h`` with u held (the
        same Runge-Kutta steps as ``outputs``, time-invariant systems
        only), as a CasADi function (x, u) -> (F, dF/dx, dF/du): the
        Jacobians by CasADi's algorithmic differentiation, exact for the
        steps. With ``points`` p > 1, F is the states at the p evenly
        spaced times h/p, 2h/p, ..., h of the period (n x p, the last
        x[k+1]; ``substeps`` / p steps each, rounded up) and the
        Jacobians those of its columns stacked (n p rows). Without
        ``jacobians``: (x, u) -> F alone."""
        t, x, u, p, f, _ = self._sx()
        if ca.depends_on(f, t):
            raise RuntimeError("a discrete model needs a time-invariant "
                               "system")
        ode = ca.substitute(f, p, ca.DM(self.data)) if self.data else f
        # the p pieces chained, each its own integrator: a grid's output
        # is not one expression graph (15 times slower to differentiate)
        F = ca.integrator("F", "rk", {"x": x, "p": u, "ode": ode}, 0.0,
                          h / points,
                          {"number_of_finite_elements":
                           max(1, math.ceil(substeps / points)),
                           "simplify": True})
        states, xk = [], x
        for _ in range(points):
            xk = F(x0=xk, p=u)["xf"]
            states.append(xk)
        xf = ca.horzcat(*states)
        if not jacobians:
            return ca.Function("discrete", [x, u], [xf])
        return ca.Function("discrete", [x, u],
                           [xf, ca.jacobian(ca.vec(xf), x),
                            ca.jacobian(ca.vec(xf), u)])

    def _roll(self, h: float, samples: int, degree: int, substeps: int):
        key = (self.key, round(h, 15), samples, degree, substeps)
        fn = _FUNCTIONS.get(key)
        if fn is not None:
            _FUNCTIONS.move_to_end(key)
            return fn
        t, x, u, p, f, y = self._sx()
        tau, t0 = ca.SX.sym("tau"), ca.SX.sym("t0")
        c = ca.SX.sym("c", self.m, degree + 1)
        u_tau = sum((c[:, j] * tau ** j for j in range(1, degree + 1)),
                    c[:, 0])
        ode = ca.substitute(ca.substitute(f, u, u_tau), t, t0 + tau)
        params = ca.vertcat(t0, ca.vec(c), p)
        dae = {"x": x, "p": params, "t": tau, "ode": ode}
        # simplify: the steps as one expression graph (2.3 times faster
        # than the plugin's own loop on the rotary link, the same numbers)
        F = ca.integrator("F", "rk", dae, 0.0, h,
                          {"number_of_finite_elements": substeps,
                           "simplify": True})
        step = ca.Function("step", [x, params],
                           [F(x0=x, p=params)["xf"]])
        output = ca.Function("output", [t, x, u, p], [y])
        fn = (step.mapaccum("roll", samples - 1),
              output.map("outputs", "serial", samples, [3], []))
        _FUNCTIONS[key] = fn
        while len(_FUNCTIONS) > KEPT:
            _FUNCTIONS.popitem(last=False)
        return fn

    def outputs(self, t: np.ndarray, pieces: np.ndarray,
                x0: np.ndarray | None = None,
                substeps: int | None = None) -> np.ndarray:
        """The output at the evenly spaced samples ``t`` (columns), from
        ``x0`` (None: the diagram's default state) with u on [t_k, t_k+1)
        the polynomial of ``pieces[:, :, k]`` (m x (degree + 1) x K: the
        coefficients of tau^0, tau^1, ...; the last sample's column gives
        u there). Rows past a state that stops being finite are NaN."""
        t = np.asarray(t, float)
        pieces = np.asarray(pieces, float)
        if pieces.ndim != 3 or pieces.shape[0] != self.m or \
                pieces.shape[2] != t.size or t.size < 2:
            raise ValueError(f"pieces must be {self.m} x (degree + 1) x "
                             f"{t.size}, got {pieces.shape}")
        h = float(t[1] - t[0])
        if not np.allclose(np.diff(t), h, rtol=1e-6):
            raise ValueError("a rollout needs evenly spaced samples")
        x0 = self.x0 if x0 is None else np.asarray(x0, float)
        if substeps is None:
            substeps = self.substeps_for(h, x0, pieces[:, 0, 0])
        roll, outputs = self._roll(h, t.size, pieces.shape[1] - 1,
                                   substeps)
        data = np.asarray(self.data, float)
        per_step = np.vstack([t[None, :-1],
                              pieces[:, :, :-1].transpose(1, 0, 2)
                              .reshape(-1, t.size - 1),
                              np.repeat(data[:, None], t.size - 1, 1)])
        X = np.hstack([x0[:, None], np.array(roll(x0, per_step))])
        Y = np.array(outputs(t[None, :], X, pieces[:, 0, :], data))
        bad = ~np.all(np.isfinite(X), axis=0)
        if bad.any():
            Y[:, int(np.argmax(bad)):] = np.nan
        return Y


def hold_pieces(t: np.ndarray, u: np.ndarray, hold: str) -> np.ndarray:
    """``pieces`` (Rollout.outputs) of samples ``u`` (rows: inputs) held
    zero-order (``zoh``) or first-order (``foh``: the line to the next
    sample; the last held)."""
    u = np.atleast_2d(np.asarray(u, float))
    if hold == "zoh":
        return u[:, None, :]
    if hold != "foh":
        raise ValueError(f"a rollout holds zoh or foh, got {hold!r:.20}")
    slope = np.zeros_like(u)
    slope[:, :-1] = np.diff(u, axis=1) / np.diff(t)[None, :]
    return np.stack([u, slope], axis=1)


def spline_pieces(t: np.ndarray, motion: np.ndarray) -> np.ndarray:
    """``pieces`` of [q; q'; q''] (rows: per coordinate, then the rates,
    then the accelerations) at the samples of a cubic spline (its
    acceleration linear between samples): exact."""
    motion = np.atleast_2d(np.asarray(motion, float))
    m = motion.shape[0] // 3
    q, qd, qdd = motion[:m], motion[m:2 * m], motion[2 * m:]
    jerk = np.zeros_like(qdd)
    jerk[:, :-1] = np.diff(qdd, axis=1) / np.diff(t)[None, :]
    zero = np.zeros_like(q)
    rows = [np.stack([q, qd, qdd / 2, jerk / 6], axis=1),
            np.stack([qd, qdd, jerk / 2, zero], axis=1),
            np.stack([qdd, jerk, zero, zero], axis=1)]
    return np.concatenate(rows, axis=0)


__all__ = ["Rollout", "hold_pieces", "spline_pieces"]

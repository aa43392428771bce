"""A law as a sampled-data system: the digital controller's form of the
package's controllers and of the differentiating filter.

A law with ``sample_period`` h (None: continuous, its own ODE) becomes a
discrete-time LeafSystem updated every h seconds from t = 0. Its state
x is a discrete state, carried from one sample to the next by the exact
zero-order-hold discretisation of its own dynamics: every law of the
package is affine in its state, x' = A x + b(inputs), so with the inputs
sampled and held over the period

    x[k+1] = e^(A h) x[k] + Gamma b[k] = x[k] + Gamma (A x[k] + b[k]),
    Gamma = int_0^h e^(A s) ds

(``zoh_gamma``: one matrix exponential of the block [[A, I], [0, 0]] h),
exact for the law's own poles however fast they are. Its output (the
actuation) is computed at the sample from x[k] and the sampled inputs and
held until the next one, optionally ``delay_periods`` samples late (a
computation delay of one period: the value computed at sample k is applied
at k + 1). A held output starts at the law's output at the initial state
(``hold_output``), as if the controller had been running at rest.

Outputs declared ``held=False`` (the differentiating filter's estimates)
are not held: they are read from the discrete state and the input at the
time they are read, which is the sample when a law of the same period
reads them. So a filter and a law of one period run in one sample, as in
one controller's code.
"""

from __future__ import annotations

from collections.abc import Callable
import dataclasses
import math

import numpy as np
from pydrake.systems.framework import BasicVector_
from scipy.linalg import expm


def check_sampling(owner: str, sample_period, delay_periods) -> tuple:
    """(h or None, d) validated: h > 0 and finite, d a whole number >= 0
    (and 0 for a continuous law)."""
    if sample_period is not None:
        h = float(sample_period)
        if not (math.isfinite(h) and h > 0.0):
            raise ValueError(f"{owner}.sample_period must be > 0 [s] or "
                             f"None (continuous), got {sample_period!r}")
        sample_period = h
    d = delay_periods
    if isinstance(d, bool) or not float(d).is_integer() or d < 0:
        raise ValueError(f"{owner}.delay_periods must be a whole number "
                         f">= 0, got {delay_periods!r}")
    if d and sample_period is None:
        raise ValueError(f"{owner}.delay_periods needs a sample_period "
                         "(a computation delay of a digital law)")
    return sample_period, int(d)


def zoh_gamma(A: np.ndarray, h: float) -> np.ndarray:
    """Gamma = int_0^h e^(A s) ds, from expm([[A, I], [0, 0]] h)."""
    n = A.shape[0]
    block = np.zeros((2 * n, 2 * n))
    block[:n, :n], block[:n, n:] = A * h, np.eye(n) * h
    return expm(block)[:n, n:]


@dataclasses.dataclass
class LawOutput:
    """One output port of a law: ``value(context, x)`` from the law's
    state x and its inputs; ``inputs`` the indices of the input ports it
    reads besides x (its direct feedthrough in the continuous form; ()
    for x alone, None for every input); ``held`` when the sampled form
    holds it between samples."""

    name: str
    size: int
    value: Callable
    inputs: tuple[int, ...] | None = None
    held: bool = True


class Sampling:
    """Mixin for a law LeafSystem_[T] (module doc). The class calls
    ``declare_law(T, n_state, outputs, A, sample_period, delay_periods)``
    once its inputs are declared and implements ``rates(context, x)``,
    x' of its continuous form (affine in x with state matrix A)."""

    def declare_law(self, T, n_state: int, outputs: list[LawOutput],
                    A: np.ndarray | None, sample_period: float | None,
                    delay_periods: int = 0) -> None:
        self.sample_period, self.delay_periods = sample_period, delay_periods
        self._n_state, self._outputs = n_state, outputs
        if sample_period is None:
            if n_state:
                self.DeclareContinuousState(n_state)
            for out in outputs:
                self.DeclareVectorOutputPort(
                    out.name, BasicVector_[T](out.size), self._live(out),
                    prerequisites_of_calc=self._depends(out, self.xc_ticket()))
            return
        self._x_group = self.DeclareDiscreteState(max(n_state, 1))
        self.gamma = (zoh_gamma(np.asarray(A, float), sample_period)
                      if n_state else None)
        held = [out for out in outputs if out.held]
        self._held_size = sum(out.size for out in held)
        self._held_group = self.DeclareDiscreteState(
            max(self._held_size, 1) * (1 + delay_periods))
        offset = 0
        for out in outputs:
            if out.held:
                self.DeclareVectorOutputPort(
                    out.name, BasicVector_[T](out.size),
                    self._reader(offset, out.size),
                    prerequisites_of_calc={self.xd_ticket()})
                offset += out.size
            else:  # read from x[k] and, where it says so, the inputs
                self.DeclareVectorOutputPort(
                    out.name, BasicVector_[T](out.size), self._live(out),
                    prerequisites_of_calc=self._depends(out, self.xd_ticket()))
        self.DeclarePeriodicDiscreteUpdateEvent(sample_period, 0.0,
                                                self._sample)

    def _depends(self, out: LawOutput, state_ticket) -> set:
        """What ``out`` is computed from: every source, or the law's
        state (``state_ticket``) and the inputs it names."""
        # every source named (not all_sources_ticket: Drake would trace
        # the system to find its feedthrough, evaluating every output on
        # placeholder values)
        inputs = range(self.num_input_ports()) if out.inputs is None \
            else out.inputs
        return {state_ticket, self.time_ticket()} | {
            self.input_port_ticket(self.get_input_port(i).get_index())
            for i in inputs}

    @property
    def sampled(self) -> bool:
        """Whether this law runs as a sampled-data system."""
        return self.sample_period is not None

    def law_state(self, context) -> np.ndarray:
        """The law's state x (continuous or discrete)."""
        if self.sample_period is None:
            return context.get_continuous_state_vector().CopyToVector()
        x = context.get_discrete_state(self._x_group).CopyToVector()
        return x[:self._n_state]

    def set_law_state(self, context, x) -> None:
        """Set the law's state x in ``context`` (this system's)."""
        x = np.asarray(x)
        if self.sample_period is None:
            context.SetContinuousState(x)
        elif self._n_state:
            context.SetDiscreteState(self._x_group, x)

    def hold_output(self, context) -> None:
        """Fill the held outputs (every delay slot) with the law's output
        at the state and inputs of ``context``; nothing when continuous."""
        if self.sample_period is None or not self._held_size:
            return
        now = self._held_now(context, self.law_state(context))
        context.SetDiscreteState(self._held_group,
                                 np.tile(now, 1 + self.delay_periods))

    def DoCalcTimeDerivatives(self, context, derivatives):
        if self.sample_period is not None or not self._n_state:
            return  # Drake asks every leaf, with or without x'
        derivatives.get_mutable_vector().SetFromVector(
            self.rates(context, self.law_state(context)))

    def _live(self, out: LawOutput):
        def calc(context, output):
            output.SetFromVector(out.value(context, self.law_state(context)))
        return calc

    def _reader(self, offset: int, size: int):
        def calc(context, output):
            held = context.get_discrete_state(self._held_group).CopyToVector()
            output.SetFromVector(held[offset:offset + size])
        return calc

    def _held_now(self, context, x) -> np.ndarray:
        return np.concatenate([np.asarray(out.value(context, x))
                               for out in self._outputs if out.held])

    def _sample(self, context, discrete_state):
        """One sample: the held outputs from x[k] and the inputs, then
        x[k+1] = x[k] + Gamma x'(x[k]) (module doc)."""
        x = self.law_state(context)
        if self._held_size:
            now = self._held_now(context, x)
            if self.delay_periods:
                held = context.get_discrete_state(
                    self._held_group).CopyToVector()
                now = np.concatenate([held[self._held_size:], now])
            discrete_state.set_value(self._held_group, now)
        if self._n_state:
            discrete_state.set_value(
                self._x_group, x + self.gamma @ self.rates(context, x))

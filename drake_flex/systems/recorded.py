"""A recorded table played as a signal: Drake's ``TrajectorySource`` on a
``PiecewisePolynomial`` through the samples, held between them (zero-order
hold: the value of the last sample; first-order hold: the line between
the two around t; cubic: a spline with continuous second derivatives, at
rest at the start), its output port named for what it feeds.

Evenly sampled records held zero-order are played by ``SampledTable``
instead: a discrete state that takes the next sample at each sample
time, an event the Simulator steps to, so the integrator never meets the
jump inside a step (a discontinuous source makes it shrink its steps at
every sample: three times the work on the rotary link's record). Drake's
``ZeroOrderHold`` does the same from a source but starts at zero, where
the table's first sample must hold from t = 0.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_flex.base.tables import HOLDS


def hold_trajectory(time: np.ndarray, values: np.ndarray,
                    hold: str) -> PiecewisePolynomial:
    """The samples ``values`` (rows: signals) at ``time`` as a piecewise
    polynomial of the ``hold`` (HOLDS)."""
    if hold not in HOLDS:
        raise ValueError(f"hold must be one of {', '.join(HOLDS)}, got "
                         f"{hold!r:.40}")
    values = np.atleast_2d(np.asarray(values, float))
    if hold == "zoh":
        return PiecewisePolynomial.ZeroOrderHold(time, values)
    if hold == "foh":
        return PiecewisePolynomial.FirstOrderHold(time, values)
    # at rest at the start, the last interval's slope at the end
    end = (values[:, -1:] - values[:, -2:-1]) / (time[-1] - time[-2])
    return PiecewisePolynomial.CubicWithContinuousSecondDerivatives(
        time, values, np.zeros((values.shape[0], 1)), end)


def motion_at_samples(time: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """[q; q'; q''] (rows: per joint, then their rates, then their
    accelerations) of the ``cubic`` hold through ``angles`` at the
    samples ``time``: what a prescribed motion plays there."""
    spline = hold_trajectory(time, angles, "cubic")
    return np.vstack([spline.vector_values(time),
                      spline.derivative(1).vector_values(time),
                      spline.derivative(2).vector_values(time)])


class SampledTable(LeafSystem):
    """Evenly spaced samples held zero-order as a discrete state (module
    doc): sample k from t_k on (the first from t = 0, the last to the
    end), then ``derivatives`` blocks of zeros (a held signal's rates)."""

    def __init__(self, time: np.ndarray, values: np.ndarray,
                 derivatives: int = 0) -> None:
        super().__init__()
        self.values = np.atleast_2d(np.asarray(values, float))
        self.t0 = float(time[0])
        self.h = float(time[1] - time[0])
        n = self.values.shape[0]
        self._held = self.DeclareDiscreteState(self.values[:, 0])
        self.DeclarePeriodicDiscreteUpdateEvent(self.h, self.t0,
                                                self._sample)
        zeros = np.zeros(n * derivatives)
        self.DeclareVectorOutputPort(
            "y0", n * (1 + derivatives), lambda c, out: out.SetFromVector(
                np.concatenate([c.get_discrete_state(self._held)
                                .CopyToVector(), zeros])),
            prerequisites_of_calc={self.xd_ticket()})

    def _sample(self, context, discrete_state) -> None:
        k = int(round((context.get_time() - self.t0) / self.h))
        k = min(max(k, 0), self.values.shape[1] - 1)
        discrete_state.set_value(self._held, self.values[:, k])


def evenly_spaced(time: np.ndarray) -> bool:
    """Whether the samples are at one period (to 1e-9 of it)."""
    steps = np.diff(time)
    return bool(np.allclose(steps, steps.mean(), rtol=0.0,
                            atol=1e-9 * steps.mean()))


def recorded_source(time: np.ndarray, values: np.ndarray, hold: str,
                    port: str, derivatives: int = 0):
    """A diagram playing the samples, output ``port``: the signals and
    then their first ``derivatives`` time derivatives (each signal's
    derivative of the hold; zero outside the record), e.g. [r, r', r'']
    for a law's reference with ``derivatives`` 2."""
    time = np.asarray(time, float)
    values = np.atleast_2d(np.asarray(values, float))
    builder = DiagramBuilder()
    if hold == "zoh" and evenly_spaced(time):
        source = builder.AddNamedSystem("recording", SampledTable(
            time, values, derivatives))
    else:
        source = builder.AddNamedSystem("recording", TrajectorySource(
            hold_trajectory(time, values, hold),
            output_derivative_order=derivatives,
            zero_derivatives_beyond_limits=True))
    builder.ExportOutput(source.get_output_port(), port)
    diagram = builder.Build()
    diagram.set_name(f"recorded_{port}")
    return diagram


def recorded_input(config, port: str, derivatives: int = 0):
    """``recorded_source`` of a scenario's ``input`` section (its table,
    columns with their offsets, and hold)."""
    table = config.table()
    return recorded_source(table.time, config.played(table), config.hold,
                           port, derivatives)


__all__ = ["HOLDS", "SampledTable", "evenly_spaced", "hold_trajectory",
           "motion_at_samples", "recorded_input", "recorded_source"]

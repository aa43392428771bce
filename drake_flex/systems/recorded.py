"""A recorded table played as a signal: Drake's ``TrajectorySource`` on a
``PiecewisePolynomial`` through the samples, held between them (zero-order
hold: the value of the last sample; first-order hold: the line between
the two around t), its output port named for what it feeds.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import DiagramBuilder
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
    return PiecewisePolynomial.FirstOrderHold(time, values)


def recorded_source(time: np.ndarray, values: np.ndarray, hold: str,
                    port: str, derivatives: int = 0):
    """A diagram playing the samples, output ``port``: the signals and
    then their first ``derivatives`` time derivatives (each signal's
    derivative of the hold; zero outside the record), e.g. [r, r', r'']
    for a law's reference with ``derivatives`` 2."""
    builder = DiagramBuilder()
    source = builder.AddNamedSystem("recording", TrajectorySource(
        hold_trajectory(time, values, hold),
        output_derivative_order=derivatives,
        zero_derivatives_beyond_limits=True))
    builder.ExportOutput(source.get_output_port(), port)
    diagram = builder.Build()
    diagram.set_name(f"recorded_{port}")
    return diagram


__all__ = ["HOLDS", "hold_trajectory", "recorded_source"]

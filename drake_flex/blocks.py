"""Reusable signal blocks, built from Drake's own primitives.

Every reference block has one output port ``reference`` = [r, rdot, rddot]
(size 3n), the input the controllers take by that name.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from pydrake.symbolic import Expression, if_then_else
from pydrake.systems.framework import (
    BasicVector_,
    Context,
    Diagram,
    DiagramBuilder,
    LeafSystem_,
)
from pydrake.systems.primitives import (
    ConstantVectorSource,
    LinearSystem,
    Multiplexer,
    Sine,
)
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_flex.documented import documented


def StepReference(target: Sequence[float]) -> ConstantVectorSource:
    """A constant set point r with rdot = rddot = 0 (output ``reference``)."""
    r = np.asarray(target, dtype=float)
    source = ConstantVectorSource(np.concatenate([r, 0 * r, 0 * r]))
    source.set_name("step_reference")
    return source


def SineReference(
    amplitude: Sequence[float],
    frequency: Sequence[float],
    phase: Sequence[float] | None = None,
) -> Diagram:
    """r = A sin(w t + phase) and its two derivatives, from Drake's ``Sine``.

    A Diagram with one output ``reference`` = [r, rdot, rddot].
    """
    A = np.asarray(amplitude, dtype=float)
    w = np.asarray(frequency, dtype=float)
    ph = np.zeros_like(A) if phase is None else np.asarray(phase, float)
    n = A.size
    builder = DiagramBuilder()
    sine = builder.AddNamedSystem(
        "sine", Sine(A, w, ph, is_time_based=True)
    )
    mux = builder.AddNamedSystem("mux", Multiplexer([n, n, n]))
    for i in range(3):
        builder.Connect(sine.get_output_port(i), mux.get_input_port(i))
    builder.ExportOutput(mux.get_output_port(0), "reference")
    diagram = builder.Build()
    diagram.set_name("sine_reference")
    return diagram


class SecondOrderPrefilter(Diagram):
    """The trajectory calculus of thesis eq. (3.14), a Drake ``LinearSystem``.

        T^2 qd'' + 2 T d qd' + qd = r

    Input ``target`` (r, size n); output ``reference`` = [qd, qd', qd''].
    Its state starts at rest at zero: call ``set_initial_output`` to start
    it at the arm's initial configuration instead.
    """

    def __init__(self, T: float, d: float, n: int) -> None:
        Diagram.__init__(self)
        if not (T > 0.0 and np.isfinite(T)):
            raise ValueError(f"prefilter T must be > 0, got {T!r}")
        if not (d > 0.0 and np.isfinite(d)):
            raise ValueError(f"prefilter d must be > 0, got {d!r}")
        self.T, self.d, self.n = float(T), float(d), int(n)
        I, Z = np.eye(n), np.zeros((n, n))
        a0, a1 = -I / T**2, -2.0 * d / T * I
        A = np.block([[Z, I], [a0, a1]])
        B = np.vstack([Z, I / T**2])
        C = np.vstack([np.hstack([I, Z]), np.hstack([Z, I]),
                       np.hstack([a0, a1])])
        D = np.vstack([Z, Z, I / T**2])
        builder = DiagramBuilder()
        self._linear = builder.AddNamedSystem(
            "linear", LinearSystem(A, B, C, D)
        )
        builder.ExportInput(self._linear.get_input_port(), "target")
        builder.ExportOutput(self._linear.get_output_port(), "reference")
        builder.BuildInto(self)

    def set_initial_output(self, context: Context, q0) -> None:
        """Start qd at ``q0`` with qd' = 0 (``context`` is this system's)."""
        sub = self.GetMutableSubsystemContext(self._linear, context)
        sub.SetContinuousState(
            np.concatenate([np.asarray(q0, float), np.zeros(self.n)])
        )


@TemplateSystem.define("StepDisturbance_")
@documented
def StepDisturbance_(T):
    """A constant torque switched on at ``start_time`` (zero before), output
    port ``disturbance``; sum it into the plant's input with Drake's
    ``Adder``. Scalar-generic (a symbolic time gives an if-then-else), so a
    disturbed loop compiles into the fast path."""

    class Impl(LeafSystem_[T]):
        def _construct(self, torque: Sequence[float] = (0.0,),
                       start_time: float = 0.0, converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            self.torque = np.asarray(torque, dtype=float).copy()
            self.start_time = float(start_time)
            self.DeclareVectorOutputPort(
                "disturbance", BasicVector_[T](self.torque.size), self._calc,
                prerequisites_of_calc={self.time_ticket()})

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.torque, other.start_time,
                            converter=converter)

        def _calc(self, context, output):
            t = context.get_time()
            if isinstance(t, Expression):
                on = t >= self.start_time
                value = [if_then_else(on, Expression(v), Expression(0.0))
                         for v in self.torque]
            else:
                value = self.torque * (1.0 if t >= self.start_time else 0.0)
            output.SetFromVector(value)

    return Impl


def StepDisturbance(torque: Sequence[float], start_time: float = 0.0):
    """The float ``StepDisturbance_``, named ``disturbance``."""
    source = StepDisturbance_[None](torque, start_time)
    source.set_name("disturbance")
    return source

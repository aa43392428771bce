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

from drake_flex.systems.documented import template_system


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


@template_system("StepDisturbance_", __name__)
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


@template_system("SpinUpReference_", __name__)
def SpinUpReference_(T):
    """The spin-up manoeuvre of Kane, Ryan and Banerjee (1987) for joint 1
    (the other joints held at 0): for t <= Ts

        r = (Os / Ts) [t^2 / 2 + (Ts / (2 pi))^2 (cos(2 pi t / Ts) - 1)],

    then r = Os (t - Ts / 2), with its two derivatives (continuous: the
    acceleration rises and falls as 1 - cos). Output ``reference`` =
    [r, rdot, rddot] (3n). Scalar-generic (a symbolic time gives an
    if-then-else), so the loop compiles into the fast path.

    Args:
        rate: the final spin Os [rad/s].
        ramp_time: Ts [s].
        num_joints: n.
    """

    class Impl(LeafSystem_[T]):
        def _construct(self, rate: float = 6.0, ramp_time: float = 15.0,
                       num_joints: int = 1, converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            if not (np.isfinite(ramp_time) and ramp_time > 0.0):
                raise ValueError("SpinUpReference.ramp_time must be > 0 s, "
                                 f"got {ramp_time!r}")
            self.rate, self.ramp_time = float(rate), float(ramp_time)
            self.n = int(num_joints)
            self.DeclareVectorOutputPort(
                "reference", BasicVector_[T](3 * self.n), self._calc,
                prerequisites_of_calc={self.time_ticket()})

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.rate, other.ramp_time, other.n,
                            converter=converter)

        def _calc(self, context, output):
            t = context.get_time()
            Os, Ts = self.rate, self.ramp_time
            w = 2.0 * np.pi / Ts
            if isinstance(t, Expression):
                cos, sin = Expression.cos, Expression.sin

                def pick(ramp, after):
                    return if_then_else(t <= Ts, ramp, Expression(after)
                                        if not isinstance(after, Expression)
                                        else after)
            else:
                cos, sin = np.cos, np.sin

                def pick(ramp, after):
                    return ramp if t <= Ts else after
            k = Os / Ts
            r = pick(k * (t * t / 2.0 + (cos(w * t) - 1.0) / w**2),
                     Os * (t - Ts / 2.0))
            rd = pick(k * (t - sin(w * t) / w), Os)
            rdd = pick(k * (1.0 - cos(w * t)), 0.0)
            zero = 0.0 * t
            rest = [zero] * (self.n - 1)
            output.SetFromVector([r, *rest, rd, *rest, rdd, *rest])

    return Impl


def SpinUpReference(rate: float, ramp_time: float, num_joints: int = 1):
    """The float ``SpinUpReference_``, named ``spin_up_reference``."""
    source = SpinUpReference_[None](rate, ramp_time, num_joints)
    source.set_name("spin_up_reference")
    return source

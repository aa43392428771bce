"""A step shaped by an input shaper (drake_flex.models.shaping), as a Drake
block: the staircase r(t) = r0 + (target - r0) sum_i A_i H(t - t_i)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from pydrake.symbolic import Expression, if_then_else
from pydrake.systems.framework import BasicVector_, LeafSystem_

from drake_flex.models.shaping import Shaper
from drake_flex.systems.documented import template_system


@template_system("ShapedStepReference_", __name__)
def ShapedStepReference_(T):
    """The step from ``start`` to ``target`` convolved with ``shaper``'s
    impulses: r(t) = start + (target - start) sum_{t_i <= t} A_i, output
    ``command`` (n: the staircase, for a ``SecondOrderPrefilter``'s
    ``target``, which then shapes the whole trajectory since both are
    linear) and ``reference`` = [r, 0, 0] (3n). Scalar-generic: a symbolic
    time gives if-then-else terms, so a shaped loop compiles.

    Args:
        target: the final set point, one entry per joint.
        shaper: the impulses (``drake_flex.models.shaping.design``).
        start: where the step starts (default 0), one entry per joint.
    """

    class Impl(LeafSystem_[T]):
        def _construct(self, target: Sequence[float] = (0.0,),
                       shaper: Shaper | None = None,
                       start: Sequence[float] | None = None,
                       converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            self.target = np.asarray(target, float).copy()
            n = self.target.size
            self.start = (np.zeros(n) if start is None
                          else np.asarray(start, float).copy())
            self.shaper = shaper or Shaper((1.0,), (0.0,))
            ticket = {self.time_ticket()}
            self.DeclareVectorOutputPort(
                "command", BasicVector_[T](n), self._command,
                prerequisites_of_calc=ticket)
            self.DeclareVectorOutputPort(
                "reference", BasicVector_[T](3 * n), self._reference,
                prerequisites_of_calc=ticket)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.target, other.shaper, other.start,
                            converter=converter)

        def fraction(self, t):
            """sum of A_i with t_i <= t (a number, or an Expression)."""
            pairs = zip(self.shaper.amplitudes, self.shaper.times,
                        strict=True)
            if isinstance(t, Expression):
                total = Expression(0.0)
                for a, ti in pairs:
                    total += if_then_else(t >= ti, Expression(a),
                                          Expression(0.0))
                return total
            return sum(a for a, ti in pairs if t >= ti)

        def _r(self, context):
            step = self.fraction(context.get_time())
            return [s + (g - s) * step
                    for s, g in zip(self.start, self.target, strict=True)]

        def _command(self, context, output):
            output.SetFromVector(self._r(context))

        def _reference(self, context, output):
            r = self._r(context)
            zero = [0.0 * x for x in r]
            output.SetFromVector([*r, *zero, *zero])

    return Impl


def ShapedStepReference(target: Sequence[float], shaper: Shaper,
                        start: Sequence[float] | None = None):
    """The float ``ShapedStepReference_``, named ``shaped_reference``."""
    source = ShapedStepReference_[None](target, shaper, start)
    source.set_name("shaped_reference")
    return source

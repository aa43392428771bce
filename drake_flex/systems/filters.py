"""The differentiating filter of thesis eq. (3.23)-(3.24).

    mu^2 yhat'' + 2 mu d yhat' + yhat = y

Its state is [yhat, yhat'] (continuous); the acceleration estimate is
(3.24): yhat'' = (y - 2 mu d yhat' - yhat) / mu^2, a direct feedthrough of
y. Per channel, yhat = y / (mu^2 s^2 + 2 mu d s + 1).
"""

import math

import numpy as np
from pydrake.systems.framework import BasicVector_, LeafSystem_

from drake_flex.systems.documented import template_system


@template_system("DifferentiatingFilter_", __name__)
def DifferentiatingFilter_(T):
    """Estimates y, ydot and yddot of an n-vector signal ``y``.

    Input ``y`` (n). Outputs ``y_hat``, ``ydot_hat`` (state-only),
    ``yddot_hat`` and ``estimate`` = [y_hat, ydot_hat, yddot_hat] (3n).
    Thesis values: mu = 0.2, d = 3. The state starts at rest at zero; use
    ``set_initial_output(context, y0)`` to start it at rest at y0.

    Args:
        n: the size of ``y``.
        mu: the filter's time scale [s] (3.23).
        d: its damping (3.24).
    """

    class Impl(LeafSystem_[T]):
        def _construct(
            self, n: int = 2, mu: float = 0.2, d: float = 3.0,
            converter=None,
        ):
            LeafSystem_[T].__init__(self, converter=converter)
            for name, value in (("mu", mu), ("d", d)):
                if not (math.isfinite(value) and value > 0.0):
                    raise ValueError(
                        f"DifferentiatingFilter.{name} must be > 0, "
                        f"got {value!r}"
                    )
            if int(n) < 1:
                raise ValueError(f"DifferentiatingFilter.n must be >= 1, "
                                 f"got {n!r}")
            self.n, self.mu, self.d = int(n), float(mu), float(d)
            n = self.n
            self.DeclareVectorInputPort("y", n)
            self.DeclareContinuousState(n, n, 0)
            state_only = {self.xc_ticket()}
            self.DeclareVectorOutputPort(
                "y_hat", BasicVector_[T](n),
                lambda c, o: o.SetFromVector(self._state(c)[:n]),
                prerequisites_of_calc=state_only,
            )
            self.DeclareVectorOutputPort(
                "ydot_hat", BasicVector_[T](n),
                lambda c, o: o.SetFromVector(self._state(c)[n:]),
                prerequisites_of_calc=state_only,
            )
            self.DeclareVectorOutputPort(
                "yddot_hat", BasicVector_[T](n),
                lambda c, o: o.SetFromVector(self._yddot(c)),
            )
            self.DeclareVectorOutputPort(
                "estimate", BasicVector_[T](3 * n),
                lambda c, o: o.SetFromVector(
                    np.concatenate([self._state(c), self._yddot(c)])),
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.n, other.mu, other.d,
                            converter=converter)

        def _state(self, context):
            return context.get_continuous_state_vector().CopyToVector()

        def _yddot(self, context):
            """Eq. (3.24)."""
            x = self._state(context)
            y = self.get_input_port(0).Eval(context)
            n = self.n
            return (y - 2.0 * self.mu * self.d * x[n:] - x[:n]) / self.mu**2

        def DoCalcTimeDerivatives(self, context, derivatives):
            x = self._state(context)
            derivatives.get_mutable_vector().SetFromVector(
                np.concatenate([x[self.n:], self._yddot(context)])
            )

        def tracking_states(self) -> list[tuple[int, int, int]]:
            """(state entry, input port, input entry): y_hat[i] tracks
            y[i]. A compiled loop integrates y[i] - y_hat[i] instead of
            y_hat[i] (drake_flex.compiled.error_coordinates): (3.24) divides
            that small difference by mu^2."""
            return [(i, 0, i) for i in range(self.n)]

        def set_initial_output(self, context, y0) -> None:
            """Start at rest at y0 (``context`` is this system's)."""
            context.SetContinuousState(
                np.concatenate([np.asarray(y0, float), np.zeros(self.n)])
            )

    return Impl


DifferentiatingFilter = DifferentiatingFilter_[None]

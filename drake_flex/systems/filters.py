"""The differentiating filter of thesis eq. (3.23)-(3.24).

    mu^2 yhat'' + 2 mu d yhat' + yhat = y

Its state is [yhat, yhat'] (continuous); the acceleration estimate is
(3.24): yhat'' = (y - 2 mu d yhat' - yhat) / mu^2, a direct feedthrough of
y. Per channel, yhat = y / (mu^2 s^2 + 2 mu d s + 1).

Sampled every h s, the state steps by the exact zero-order-hold
discretisation of (3.23) with y held over the period, and the
acceleration estimate is the mean of yhat'' over the period that starts,
(yhat'[k+1] - yhat'[k]) / h, which the sample y[k] and the state give.
(3.24) read at the sample itself is the end of a step of the held input
(a bias of about ydot h / (2 mu^2) of either sign, whether y[k] or
y[k-1] is taken), a spurious rate feedback as large as ydot when mu^2
~ h.
"""

import math

import numpy as np
from pydrake.systems.framework import LeafSystem_

from drake_flex.systems.documented import template_system
from drake_flex.systems.sampling import LawOutput, Sampling, check_sampling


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
        sample_period: the digital filter's period h [s] (None:
            continuous): its state is then discrete (the exact zero-order-
            hold discretisation, y held over each period); yddot_hat is the
            mean of yhat'' over the period that starts (module doc).
    """

    class Impl(Sampling, LeafSystem_[T]):
        def _construct(
            self, n: int = 2, mu: float = 0.2, d: float = 3.0,
            sample_period: float | None = None,
            converter=None,
        ):
            LeafSystem_[T].__init__(self, converter=converter)
            sample_period, _ = check_sampling(
                "DifferentiatingFilter", sample_period, 0)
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
            self.declare_law(T, 2 * n, [
                LawOutput("y_hat", n, lambda c, x: x[:n], (), False),
                LawOutput("ydot_hat", n, lambda c, x: x[n:], (), False),
                LawOutput("yddot_hat", n, self._yddot, (0,), held=False),
                LawOutput("estimate", 3 * n, lambda c, x: np.concatenate(
                    [x, self._yddot(c, x)]), (0,), held=False),
            ], self.state_matrix(), sample_period)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.n, other.mu, other.d,
                            other.sample_period, converter=converter)

        def state_matrix(self) -> np.ndarray:
            """A of x' = A x + [0; y / mu^2] on x = [yhat, yhat']."""
            n, mu, d = self.n, self.mu, self.d
            eye = np.eye(n)
            return np.block([[0.0 * eye, eye],
                             [-eye / mu**2, -2.0 * d * eye / mu]])

        def _yddot(self, context, x):
            """Eq. (3.24); sampled, the mean of yhat'' over the coming
            period, (yhat'[k+1] - yhat'[k]) / h (module doc)."""
            if self.sampled:
                return (self.gamma @ self.rates(context, x))[self.n:] \
                    / self.sample_period
            y = self.get_input_port(0).Eval(context)
            n = self.n
            return (y - 2.0 * self.mu * self.d * x[n:] - x[:n]) / self.mu**2

        def rates(self, context, x):
            """x' = [yhat', yhat''] (3.23)."""
            n = self.n
            y = self.get_input_port(0).Eval(context)
            return np.concatenate([x[n:], (y - 2.0 * self.mu * self.d * x[n:]
                                           - x[:n]) / self.mu**2])

        def tracking_states(self) -> list[tuple[int, int, int]]:
            """(state entry, input port, input entry): y_hat[i] tracks
            y[i]. A compiled loop integrates y[i] - y_hat[i] instead of
            y_hat[i] (drake_flex.compiled.error_coordinates): (3.24) divides
            that small difference by mu^2. None when sampled: the discrete
            state is the filter's own."""
            if self.sampled:
                return []
            return [(i, 0, i) for i in range(self.n)]

        def set_initial_output(self, context, y0) -> None:
            """Start at rest at y0 (``context`` is this system's)."""
            self.set_law_state(context, np.concatenate(
                [np.asarray(y0, float), np.zeros(self.n)]))


    return Impl


DifferentiatingFilter = DifferentiatingFilter_[None]

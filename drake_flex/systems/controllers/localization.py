"""The localization controller, thesis eq. (3.17)-(3.22).

Reference model (3.17): Td^2 qdd + 2 xi Td qd + q = r, i.e.
    F(q, qd, r) = (r - 2 xi Td qd - q) / Td^2           (3.19)
and the law (3.21), with the derivatives from a differentiating filter:
    u = k (F(yhat, yhat', r) - yhat''),   k = k1 diag(K)

Reading of the thesis's gain pairs (K1, K2) (its text names k = k0 k1 with
a scalar k0 and the accordance matrix k1 ~ D(q), but lists two gains): we
take them as per-joint values of k0, applied after the accordance matrix,
k = D(yhat) diag(K1, K2). With B = D^-1 the loop becomes decoupled,
qdd_i ~ (f_i + K_i F_i) / (1 + K_i), and a constant disturbance tau_d
leaves the steady error r - q = -Td^2 (D^-1 tau_d)_i / K_i: for
(100, 200) at the thesis's target that is (-0.075, 0.0375), against the
thesis's (-0.07, 0.035) in table 3-7.
"""

from collections.abc import Sequence
import math

import numpy as np
from pydrake.systems.framework import LeafSystem_

from drake_flex.systems.controllers.gains import as_gain_vector
from drake_flex.systems.documented import template_system
from drake_flex.systems.sampling import LawOutput, Sampling, check_sampling

ACCORDANCE = ("mass_matrix", "identity")


@template_system("LocalizationController_", __name__)
def LocalizationController_(T):
    """Localization law on the filter's estimates.

    Inputs: ``estimate`` = [yhat, yhat', yhat''] (3n, from a
    ``DifferentiatingFilter``), ``reference`` = [r, rdot, rddot] (3n; only r
    enters the reference model (3.17)). Output: ``actuation`` (n).
    ``accordance`` is ``"mass_matrix"`` (k1 = D(yhat) of ``model``) or
    ``"identity"``.

    Args:
        model: a rigid model (n_q == n_u) with ``mass_matrix``.
        K: per-joint gains (a scalar or one per joint).
        Td, xi: the reference model (3.17) [s, -].
        accordance: ``mass_matrix`` or ``identity``.
        sample_period: the digital law's period h [s] (None:
            continuous): the torque is computed at the samples and held
            (drake_flex.systems.sampling).
        delay_periods: the samples by which it is applied late.
    """

    class Impl(Sampling, LeafSystem_[T]):
        def _construct(
            self,
            model,
            K: float | Sequence[float] = (100.0, 200.0),
            Td: float = 1.0,
            xi: float = 1.0,
            accordance: str = "mass_matrix",
            sample_period: float | None = None,
            delay_periods: int = 0,
            converter=None,
        ):
            LeafSystem_[T].__init__(self, converter=converter)
            sample_period, delay_periods = check_sampling(
                "LocalizationController", sample_period, delay_periods)
            n = model.n_u
            if model.n_q != n:
                raise ValueError(
                    "LocalizationController needs a rigid model "
                    f"(n_q == n_u), got n_q = {model.n_q}, n_u = {n}"
                )
            for name, value in (("Td", Td), ("xi", xi)):
                if not (math.isfinite(value) and value > 0.0):
                    raise ValueError(
                        f"LocalizationController.{name} must be > 0, "
                        f"got {value!r}"
                    )
            if accordance not in ACCORDANCE:
                raise ValueError(
                    "LocalizationController.accordance must be one of "
                    f"{', '.join(ACCORDANCE)}, got {accordance!r}"
                )
            self.model, self.num_joints = model, n
            self.K = as_gain_vector(K, n, "K")
            self.Td, self.xi, self.accordance = float(Td), float(xi), \
                accordance
            self.DeclareVectorInputPort("estimate", 3 * n)
            self.DeclareVectorInputPort("reference", 3 * n)
            self.declare_law(T, 0, [LawOutput(
                "actuation", n, self.actuation_value)], None,
                sample_period, delay_periods)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.model, other.K, other.Td, other.xi,
                            other.accordance, other.sample_period,
                            other.delay_periods, converter=converter)

        def reference_model(self, y, ydot, r):
            """F of eq. (3.19)."""
            return (r - 2.0 * self.xi * self.Td * ydot - y) / self.Td**2

        def actuation_value(self, context, x):
            """The law's torque from its inputs (x: no state)."""
            n = self.num_joints
            est = self.get_input_port(0).Eval(context)
            ref = self.get_input_port(1).Eval(context)
            y, ydot, yddot = est[:n], est[n:2 * n], est[2 * n:]
            e_F = self.reference_model(y, ydot, ref[:n]) - yddot  # (3.20)
            w = self.K * e_F
            if self.accordance == "mass_matrix":
                w = self.model.mass_matrix(y) @ w
            return np.asarray(w)

    return Impl


LocalizationController = LocalizationController_[None]

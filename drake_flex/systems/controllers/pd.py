"""Joint PD control, thesis eq. (3.2), with optional gravity compensation (3.9).

    tau = Kp (r - q) + Kd (rdot - qdot) [+ g(q)]

For regulation (rdot = 0) this is the thesis's tau = -Kp q~ - Kd qdot; the
velocity error makes the same law track a moving reference.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from pydrake.systems.framework import LeafSystem_

from drake_flex.systems.controllers.gains import as_gain_vector, infer_size
from drake_flex.systems.documented import template_system
from drake_flex.systems.sampling import LawOutput, Sampling, check_sampling


@template_system("PdController_", __name__)
def PdController_(T):
    """Joint PD controller on ``estimated_state`` = [q, qdot] (size 2n).

    Inputs: ``estimated_state`` (2n), ``reference`` = [r, rdot, rddot] (3n).
    Output: ``actuation`` (n). ``gravity_model`` is any model with a
    ``gravity(q)`` method; when given, g(q) is added (eq. 3.9).

    Args:
        kp: proportional gains [N m/rad], a scalar or one per joint.
        kd: derivative gains [N m s/rad], likewise.
        gravity_model: a model with ``gravity(q)`` and ``n_u``, or None.
        num_joints: n when neither the gains nor the model give it.
        sample_period: the digital law's period h [s] (None:
            continuous): the torque is computed at the samples and held
            (drake_flex.systems.sampling).
        delay_periods: the samples by which it is applied late.
    """

    class Impl(Sampling, LeafSystem_[T]):
        def _construct(
            self,
            kp: float | Sequence[float] = 100.0,
            kd: float | Sequence[float] = 20.0,
            gravity_model=None,
            num_joints: int | None = None,
            sample_period: float | None = None,
            delay_periods: int = 0,
            converter=None,
        ):
            LeafSystem_[T].__init__(self, converter=converter)
            sample_period, delay_periods = check_sampling(
                "PdController", sample_period, delay_periods)
            default_n = (
                gravity_model.n_u if gravity_model is not None else 2
            )
            n = num_joints or infer_size(kp, kd, default=default_n)
            self.num_joints = n
            self.kp = as_gain_vector(kp, n, "kp")
            self.kd = as_gain_vector(kd, n, "kd")
            self.gravity_model = gravity_model
            self.DeclareVectorInputPort("estimated_state", 2 * n)
            self.DeclareVectorInputPort("reference", 3 * n)
            self.declare_law(T, 0, [LawOutput(
                "actuation", n, self.actuation_value)], None,
                sample_period, delay_periods)

        def _construct_copy(self, other, converter=None):
            Impl._construct(
                self, other.kp, other.kd, other.gravity_model,
                other.num_joints, sample_period=other.sample_period,
                delay_periods=other.delay_periods, converter=converter,
            )

        def actuation_value(self, context, x):
            """The law's torque from its inputs (x: no state)."""
            n = self.num_joints
            state = self.get_input_port(0).Eval(context)
            ref = self.get_input_port(1).Eval(context)
            q, qdot = state[:n], state[n:]
            tau = self.kp * (ref[:n] - q) + self.kd * (ref[n:2 * n] - qdot)
            if self.gravity_model is not None:
                tau = tau + self.gravity_model.gravity(q)
            return np.asarray(tau)

    return Impl


PdController = PdController_[None]

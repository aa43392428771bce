"""Computed torque (inverse dynamics) control, thesis eq. (3.10)-(3.12).

    tau = D(q) u + C(q, qdot) qdot + g(q),
    u = rddot + Kd (rdot - qdot) + Kp (r - q)

so that the joint error obeys e'' + Kd e' + Kp e = 0 (eq. 3.13, 3.16 with
Kp = lambda^2, Kd = 2 xi lambda).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from pydrake.systems.framework import BasicVector_, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_flex.controllers.gains import as_gain_vector


@TemplateSystem.define("ComputedTorqueController_")
def ComputedTorqueController_(T):
    """Computed torque on the joints of a rigid model.

    ``model`` is a plant's ``model`` (or a deliberately different one, for
    robustness studies). Inputs: ``estimated_state`` (the model's full
    state, 2 n_q), ``reference`` = [r, rdot, rddot] (3n). Output:
    ``actuation`` (n).
    """

    class Impl(LeafSystem_[T]):
        def _construct(
            self,
            model,
            kp: float | Sequence[float] = 400.0,
            kd: float | Sequence[float] = 28.0,
            converter=None,
        ):
            LeafSystem_[T].__init__(self, converter=converter)
            if model.n_q != model.n_u:
                raise ValueError(
                    "ComputedTorqueController: the model has "
                    f"{model.n_q} coordinates but {model.n_u} inputs; the "
                    "law on the redefined output of a flexible model is "
                    "not implemented yet"
                )
            n = model.n_u
            self.model = model
            self.num_joints = n
            self.kp = as_gain_vector(kp, n, "kp")
            self.kd = as_gain_vector(kd, n, "kd")
            self.DeclareVectorInputPort("estimated_state", 2 * model.n_q)
            self.DeclareVectorInputPort("reference", 3 * n)
            self.DeclareVectorOutputPort(
                "actuation", BasicVector_[T](n), self._calc_actuation
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(
                self, other.model, other.kp, other.kd, converter=converter
            )

        def _calc_actuation(self, context, output):
            n = self.num_joints
            x = self.get_input_port(0).Eval(context)
            ref = self.get_input_port(1).Eval(context)
            q, qdot = x[:n], x[n:]
            u = (
                ref[2 * n:]
                + self.kd * (ref[n:2 * n] - qdot)
                + self.kp * (ref[:n] - q)
            )
            output.SetFromVector(
                np.asarray(self.model.inverse_dynamics(q, qdot, u))
            )

    return Impl


ComputedTorqueController = ComputedTorqueController_[None]

"""``PrescribedJointsArm``: a flexible arm whose joints follow a given
motion (drake_flex.models.prescribed), as a Drake system.

Input ``joint_motion`` [q_j, qd_j, qdd_j] (e.g. a recorded hub angle
played by a ``TrajectorySource`` with its two derivatives); continuous
state the flexible coordinates [delta, deltad]; outputs as a plant's:
``state`` (the whole arm's [q, v]), ``controlled_output``,
``tip_position``, ``tip_angle``, and ``actuation``, the joint torques the
motion takes (direct feedthrough of the motion). Scalar-convertible
(Drake's ``Linearize`` about rest gives the small-motion model).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import (
    BasicVector_,
    InputPortIndex,
    LeafSystem_,
)

from drake_flex.models.prescribed import prescribed_dynamics
from drake_flex.systems.documented import template_system


@template_system("PrescribedJointsArm_", __name__)
def PrescribedJointsArm_(T):
    """The flexible coordinates of ``model`` (a flexible arm model, e.g.
    a plant's ``.model``) driven by its joints' prescribed motion."""

    class Impl(LeafSystem_[T]):
        def _construct(self, model, converter=None):
            LeafSystem_[T].__init__(self, converter=converter)
            self.model = model
            n, nq = model.n_u, model.n_q
            self._n, self._m = n, nq - n
            self.DeclareVectorInputPort("joint_motion", 3 * n)
            self.DeclareContinuousState(nq - n, nq - n, 0)
            outputs = {
                "state": (2 * nq, self.arm_state),
                "controlled_output": (2 * n, lambda c: model.
                                      controlled_output(self.arm_state(c))),
                "tip_position": (2, lambda c: model.forward_kinematics(
                    self.arm_state(c)[:nq])),
                "tip_angle": (model.n_links, lambda c: model.tip_angle(
                    self.arm_state(c)[:nq])),
                "actuation": (n, lambda c: self._dynamics(c)[1]),
            }
            # each reads the motion and the state (declared, so Drake
            # need not trace the system to find its feedthrough)
            reads = {self.input_port_ticket(InputPortIndex(0)),
                     self.xc_ticket()}
            for name, (size, value) in outputs.items():
                self.DeclareVectorOutputPort(
                    name, BasicVector_[T](size),
                    lambda c, out, value=value: out.SetFromVector(value(c)),
                    prerequisites_of_calc=reads)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.model, converter=converter)

        def _parts(self, context):
            n, m = self._n, self._m
            motion = self.get_input_port(0).Eval(context)
            x = context.get_continuous_state_vector().CopyToVector()
            return x[:m], x[m:], motion[:n], motion[n:2 * n], motion[2 * n:]

        def _dynamics(self, context):
            return prescribed_dynamics(self.model, *self._parts(context))

        def flexible_part(self, x: np.ndarray) -> np.ndarray:
            """This system's state [delta, deltad] of a whole arm's
            [q_j, delta, qd_j, deltad] (e.g. an initial condition)."""
            n, nq = self._n, self.model.n_q
            return np.concatenate([x[n:nq], x[nq + n:]])

        def arm_state(self, context) -> np.ndarray:
            """The whole arm's [q_j, delta, qd_j, deltad]."""
            delta, deltad, q_j, qd_j, _ = self._parts(context)
            return np.concatenate([q_j, delta, qd_j, deltad])

        def DoCalcTimeDerivatives(self, context, derivatives) -> None:
            parts = self._parts(context)
            deltadd, _ = prescribed_dynamics(self.model, *parts)
            derivatives.get_mutable_vector().SetFromVector(
                np.concatenate([parts[1], deltadd]))

    return Impl


PrescribedJointsArm = PrescribedJointsArm_[None]

__all__ = ["PrescribedJointsArm", "PrescribedJointsArm_"]

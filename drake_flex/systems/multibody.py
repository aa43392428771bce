"""The rigid two-link arm built on Drake's MultibodyPlant.

An independent implementation of the same arm (Drake derives D, C and g
from the bodies and joints), used to check ``RigidTwoLinkModel`` and as a
benchmark peer. Each link is a rod along its body x axis with the centre
of mass at lc and central inertia I about z; joints turn about z; gravity
acts along -Y.
"""

from __future__ import annotations

from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    RevoluteJoint,
    RotationalInertia,
    SpatialInertia,
)

from drake_flex.models.params import RigidTwoLinkParams


def make_multibody_rigid2(
    params: RigidTwoLinkParams | None = None, time_step: float = 0.0,
    rotor_inertia: float = 0.0, gear_ratio: float = 1.0,
) -> MultibodyPlant:
    """A finalized MultibodyPlant of the rigid two-link planar arm; each
    joint's actuator with Drake's ``rotor_inertia`` and ``gear_ratio``
    (its reflected inertia J_m G^2 on the mass matrix's diagonal)."""
    p = params or RigidTwoLinkParams()
    plant = MultibodyPlant(time_step)
    links = []
    for i, (m, lc, I) in enumerate(
        ((p.m1, p.lc1, p.I1), (p.m2, p.lc2, p.I2)), start=1
    ):
        inertia = SpatialInertia.MakeFromCentralInertia(
            m, [lc, 0.0, 0.0], RotationalInertia(0.0, I, I)
        )
        links.append(plant.AddRigidBody(f"link{i}", inertia))
    elbow = plant.AddFrame(
        FixedOffsetFrame(
            "elbow", links[0].body_frame(), RigidTransform([p.l1, 0.0, 0.0])
        )
    )
    parents = (plant.world_frame(), elbow)
    pairs = zip(parents, links, strict=True)
    for i, (parent, link) in enumerate(pairs, start=1):
        joint = plant.AddJoint(
            RevoluteJoint(f"joint{i}", parent, link.body_frame(), [0, 0, 1])
        )
        actuator = plant.AddJointActuator(f"motor{i}", joint)
        actuator.set_default_rotor_inertia(rotor_inertia)
        actuator.set_default_gear_ratio(gear_ratio)
    plant.mutable_gravity_field().set_gravity_vector([0.0, -p.gravity, 0.0])
    plant.Finalize()
    return plant

"""The rigid two-link planar arm (thesis 2.1), the chapter 3 set-up."""

import math

from drake_flex.kinds import PlantKind, register_plant
from drake_flex.models.params import RigidTwoLinkParams
from drake_flex.systems import plants


def make_plant(params: RigidTwoLinkParams, n_modes: int):
    """The plant (n_modes: the rigid arm has none)."""
    return plants.RigidTwoLinkPlant(params)


INITIAL_CONDITIONS = {  # thesis chapter 3 (design section 4)
    "I": [-math.pi / 2, 0.0],
    "II": [-math.pi / 2 + math.pi / 18, math.pi / 18],
    "III": [0.0, 0.0],
}

KIND = register_plant(PlantKind(
    name="rigid2", params=RigidTwoLinkParams, num_joints=2,
    make_plant=make_plant,
    description="rigid two-link planar arm (2.23-2.27)",
    # the dataclasses' defaults are this arm's: the thesis's chapter 3
    # step from set I to (-pi, pi/2)
    initial_conditions=INITIAL_CONDITIONS,
))

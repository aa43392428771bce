"""Rigid link 1 and flexible link 2 (design 3.4), thesis chapter 4."""

from drake_flex.kinds import PlantKind, register_plant
from drake_flex.kinds.arm_kinds.flex1 import CHAPTER4
from drake_flex.models.params import RigidFlexibleParams
from drake_flex.systems import plants


def make_plant(params, n_modes: int):
    """The arm's plant system (defined on first use)."""
    return plants.RigidFlexibleTwoLinkPlant(params, n_modes)


KIND = register_plant(PlantKind(
    name="flex2", params=RigidFlexibleParams, num_joints=2,
    make_plant=make_plant, flexible=True,
    description="rigid link 1 + flexible link 2, assumed modes "
    "(design 3.4)",
    # three modes: the first two frequencies of the whole arm within 1% of
    # the converged model (two modes put the second 22% high); the
    # thesis's scenarios pin its two
    defaults={**CHAPTER4, "n_modes": 3},
))

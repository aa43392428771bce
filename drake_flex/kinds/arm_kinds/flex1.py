"""The single flexible link (design 3.3), thesis chapter 4."""

from drake_flex.kinds import PlantKind, register_plant
from drake_flex.models.params import FlexibleLinkParams
from drake_flex.systems import plants

# chapter 4: y from 0 to 1 rad, sine tracking of sin(0.1 t)
CHAPTER4 = {
    "reference.target": 1.0, "reference.amplitude": 1.0,
    "reference.frequency": 0.1, "initial_condition.q": 0.0,
    "initial_condition.v": 0.0, "disturbance.torque": 0.0,
    "saturation.limit": 50.0,
}


def make_plant(params, n_modes: int):
    """The arm's plant system (defined on first use)."""
    return plants.FlexibleLinkPlant(params, n_modes)


KIND = register_plant(PlantKind(
    name="flex1", params=FlexibleLinkParams, num_joints=1,
    make_plant=make_plant, flexible=True,
    description="single flexible link, assumed modes (design 3.3)",
    defaults=CHAPTER4,
))

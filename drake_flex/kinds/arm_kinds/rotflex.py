"""The lab rotary flexible link (drake_flex.models.rotflex): flex1's
model and plant on the servo's figures, driven through its DC motor."""

from drake_flex.kinds import PlantKind, register_plant
from drake_flex.kinds.arm_kinds.flex1 import make_plant
from drake_flex.models.rotflex import RotflexParams

# the vendor's labs: a step of the servo angle through its DC motor (the
# motor section's defaults are the SRV02's; the shipped scenarios choose
# its voltage drive)
DEFAULTS = {
    "reference.target": 0.5, "reference.amplitude": 0.5,
    "reference.frequency": 1.0, "initial_condition.q": 0.0,
    "initial_condition.v": 0.0, "disturbance.torque": 0.0,
    "saturation.limit": 10.0, "actuators.kind": "dc_motor",
    "n_modes": 2,
}


KIND = register_plant(PlantKind(
    name="rotflex", params=RotflexParams, num_joints=1,
    make_plant=make_plant, flexible=True,
    description="lab rotary flexible link: geared servo, one steel link",
    defaults=DEFAULTS,
    identifiable=("rotflex.beam.youngs_modulus", "rotflex.beam.damping_ratios",
                  "actuators.motor.viscous_friction"),
))

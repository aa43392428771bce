"""Controllers: each a LeafSystem with the output port ``actuation``."""

from drake_flex.controllers.computed_torque import (
    ComputedTorqueController,
    ComputedTorqueController_,
)
from drake_flex.controllers.pd import PdController, PdController_

__all__ = [
    "ComputedTorqueController",
    "ComputedTorqueController_",
    "PdController",
    "PdController_",
]

"""Controllers: each a LeafSystem with the output port ``actuation``."""

from drake_flex.controllers.computed_torque import (
    ComputedTorqueController,
    ComputedTorqueController_,
)
from drake_flex.controllers.dynamic import (
    DynamicController,
    DynamicController_,
)
from drake_flex.controllers.localization import (
    LocalizationController,
    LocalizationController_,
)
from drake_flex.controllers.pd import PdController, PdController_

__all__ = [
    "ComputedTorqueController",
    "ComputedTorqueController_",
    "DynamicController",
    "DynamicController_",
    "LocalizationController",
    "LocalizationController_",
    "PdController",
    "PdController_",
]

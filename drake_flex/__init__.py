"""drake_flex: Drake systems for rigid and flexible-link planar manipulators.

Plants, controllers and blocks are pydrake LeafSystems with named ports, so
each can be dropped into any Drake diagram.
"""

from drake_flex.controllers import (
    ComputedTorqueController,
    ComputedTorqueController_,
    DynamicController,
    DynamicController_,
    LocalizationController,
    LocalizationController_,
    PdController,
    PdController_,
)
from drake_flex.filters import DifferentiatingFilter, DifferentiatingFilter_
from drake_flex.models import RigidTwoLinkModel
from drake_flex.params import RigidTwoLinkParams
from drake_flex.plants import RigidTwoLinkPlant, RigidTwoLinkPlant_

__all__ = [
    "ComputedTorqueController",
    "ComputedTorqueController_",
    "DifferentiatingFilter",
    "DifferentiatingFilter_",
    "DynamicController",
    "DynamicController_",
    "LocalizationController",
    "LocalizationController_",
    "PdController",
    "PdController_",
    "RigidTwoLinkModel",
    "RigidTwoLinkParams",
    "RigidTwoLinkPlant",
    "RigidTwoLinkPlant_",
]

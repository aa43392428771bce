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
from drake_flex.models.flex1 import FlexibleLinkModel
from drake_flex.models.flex2 import RigidFlexibleTwoLinkModel
from drake_flex.params import (
    BeamParams,
    FlexibleLinkParams,
    RigidFlexibleParams,
    RigidTwoLinkParams,
)
from drake_flex.plants import (
    FlexibleLinkPlant,
    FlexibleLinkPlant_,
    RigidFlexibleTwoLinkPlant,
    RigidFlexibleTwoLinkPlant_,
    RigidTwoLinkPlant,
    RigidTwoLinkPlant_,
)

__all__ = [
    "BeamParams",
    "ComputedTorqueController",
    "ComputedTorqueController_",
    "DifferentiatingFilter",
    "DifferentiatingFilter_",
    "DynamicController",
    "DynamicController_",
    "FlexibleLinkModel",
    "FlexibleLinkParams",
    "FlexibleLinkPlant",
    "FlexibleLinkPlant_",
    "LocalizationController",
    "LocalizationController_",
    "PdController",
    "PdController_",
    "RigidFlexibleParams",
    "RigidFlexibleTwoLinkModel",
    "RigidFlexibleTwoLinkPlant",
    "RigidFlexibleTwoLinkPlant_",
    "RigidTwoLinkModel",
    "RigidTwoLinkParams",
    "RigidTwoLinkPlant",
    "RigidTwoLinkPlant_",
]

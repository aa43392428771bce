"""drake_flex: Drake systems for rigid and flexible-link planar manipulators.

Plants, controllers and blocks are pydrake LeafSystems with named ports, so
each can be dropped into any Drake diagram. Arms and laws are registered
kinds (drake_flex.kinds): ``register_plant`` and ``register_law`` add
one. ``simulate`` runs any closed diagram of them (or of other
scalar-generic systems) on the compiled path (drake_flex.backends).
"""

from importlib import metadata as _metadata

from drake_flex.blocks import (
    SecondOrderPrefilter,
    SineReference,
    SpinUpReference,
    SpinUpReference_,
    StepDisturbance,
    StepReference,
)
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
from drake_flex.kinds import (
    LawKind,
    LawSystems,
    PlantKind,
    register_law,
    register_plant,
)
from drake_flex.models import RigidTwoLinkModel
from drake_flex.models.chain_arm import ChainArmModel
from drake_flex.models.flex1 import FlexibleLinkModel
from drake_flex.models.flex2 import RigidFlexibleTwoLinkModel
from drake_flex.models.flexflex import TwoFlexibleLinkModel
from drake_flex.params import (
    BeamParams,
    FlexibleLinkParams,
    RigidFlexibleParams,
    RigidTwoLinkParams,
    TwoFlexibleParams,
)
from drake_flex.plants import (
    FlexibleLinkPlant,
    FlexibleLinkPlant_,
    RigidFlexibleTwoLinkPlant,
    RigidFlexibleTwoLinkPlant_,
    RigidTwoLinkPlant,
    RigidTwoLinkPlant_,
    TwoFlexibleLinkPlant,
    TwoFlexibleLinkPlant_,
)
from drake_flex.shaped_reference import (
    ShapedStepReference,
    ShapedStepReference_,
)
from drake_flex.simulate import Simulation, simulate

try:
    __version__ = _metadata.version("drake-flex")
except _metadata.PackageNotFoundError:  # a source tree not installed
    __version__ = "0+unknown"

__all__ = [
    "BeamParams",
    "ChainArmModel",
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
    "LawKind",
    "LawSystems",
    "LocalizationController",
    "LocalizationController_",
    "PdController",
    "PdController_",
    "PlantKind",
    "RigidFlexibleParams",
    "RigidFlexibleTwoLinkModel",
    "RigidFlexibleTwoLinkPlant",
    "RigidFlexibleTwoLinkPlant_",
    "RigidTwoLinkModel",
    "RigidTwoLinkParams",
    "RigidTwoLinkPlant",
    "RigidTwoLinkPlant_",
    "SecondOrderPrefilter",
    "ShapedStepReference",
    "ShapedStepReference_",
    "Simulation",
    "SineReference",
    "SpinUpReference",
    "SpinUpReference_",
    "StepDisturbance",
    "StepReference",
    "TwoFlexibleLinkModel",
    "TwoFlexibleLinkPlant",
    "TwoFlexibleLinkPlant_",
    "TwoFlexibleParams",
    "register_law",
    "register_plant",
    "simulate",
]

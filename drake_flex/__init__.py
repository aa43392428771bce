"""drake_flex: Drake systems for rigid and flexible-link planar manipulators.

Plants, controllers and blocks are pydrake LeafSystems with named ports, so
each can be dropped into any Drake diagram. Arms and laws are registered
kinds (drake_flex.kinds): ``register_plant`` and ``register_law`` add
one. ``simulate`` runs any closed diagram of them (or of other
scalar-generic systems) on the compiled path (drake_flex.backends).
"""

from drake_flex.lazy import lazy_names as _lazy_names

# the function, not its module (a submodule's name would otherwise hide it)
from drake_flex.simulate import Simulation as Simulation
from drake_flex.simulate import simulate as simulate

# each public name -> its module, imported on first use (drake_flex.lazy)
_EXPORTS = {
    "BeamParams": "drake_flex.params",
    "ChainArmModel": "drake_flex.models.chain_arm",
    "ComputedTorqueController": "drake_flex.controllers.computed_torque",
    "ComputedTorqueController_": "drake_flex.controllers.computed_torque",
    "DifferentiatingFilter": "drake_flex.filters",
    "DifferentiatingFilter_": "drake_flex.filters",
    "DynamicController": "drake_flex.controllers.dynamic",
    "DynamicController_": "drake_flex.controllers.dynamic",
    "FlexibleLink": "drake_flex.models.chain_parts",
    "FlexibleLinkModel": "drake_flex.models.flex1",
    "FlexibleLinkParams": "drake_flex.params",
    "FlexibleLinkPlant": "drake_flex.plants",
    "FlexibleLinkPlant_": "drake_flex.plants",
    "Hub": "drake_flex.models.chain_parts",
    "LawKind": "drake_flex.kinds",
    "LawSystems": "drake_flex.kinds",
    "LocalizationController": "drake_flex.controllers.localization",
    "LocalizationController_": "drake_flex.controllers.localization",
    "PdController": "drake_flex.controllers.pd",
    "PdController_": "drake_flex.controllers.pd",
    "PlanarChain": "drake_flex.models.chain",
    "PlanarChainPlant": "drake_flex.plants",
    "PlanarChainPlant_": "drake_flex.plants",
    "PlantKind": "drake_flex.kinds",
    "RigidFlexibleParams": "drake_flex.params",
    "RigidFlexibleTwoLinkModel": "drake_flex.models.flex2",
    "RigidFlexibleTwoLinkPlant": "drake_flex.plants",
    "RigidFlexibleTwoLinkPlant_": "drake_flex.plants",
    "RigidLink": "drake_flex.models.chain_parts",
    "RigidTwoLinkModel": "drake_flex.models",
    "RigidTwoLinkParams": "drake_flex.params",
    "RigidTwoLinkPlant": "drake_flex.plants",
    "RigidTwoLinkPlant_": "drake_flex.plants",
    "SecondOrderPrefilter": "drake_flex.blocks",
    "ShapedStepReference": "drake_flex.shaped_reference",
    "ShapedStepReference_": "drake_flex.shaped_reference",
    "SineReference": "drake_flex.blocks",
    "SpinUpReference": "drake_flex.blocks",
    "SpinUpReference_": "drake_flex.blocks",
    "StepDisturbance": "drake_flex.blocks",
    "StepReference": "drake_flex.blocks",
    "TwoFlexibleLinkModel": "drake_flex.models.flexflex",
    "TwoFlexibleLinkPlant": "drake_flex.plants",
    "TwoFlexibleLinkPlant_": "drake_flex.plants",
    "TwoFlexibleParams": "drake_flex.params",
    "register_law": "drake_flex.kinds",
    "register_plant": "drake_flex.kinds",
}


_lazy_getattr, __dir__ = _lazy_names(__name__, _EXPORTS)


def __getattr__(name: str):
    if name == "__version__":
        from importlib import metadata

        try:
            version = metadata.version("drake-flex")
        except metadata.PackageNotFoundError:  # a source tree not installed
            version = "0+unknown"
        globals()[name] = version
        return version
    return _lazy_getattr(name)


__all__ = sorted([*_EXPORTS, "Simulation", "simulate"])

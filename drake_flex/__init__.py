"""drake_flex: Drake systems for rigid and flexible-link planar manipulators.

Plants, controllers and blocks are pydrake LeafSystems with named ports, so
each can be dropped into any Drake diagram. Arms and laws are registered
kinds (drake_flex.kinds): ``register_plant`` and ``register_law`` add
one. ``simulate`` runs any closed diagram of them (or of other
scalar-generic systems) on the compiled path (drake_flex.compiled.backends).
``drake_flex.envs`` registers Gymnasium environments on the arms.
"""

from drake_flex.base import moved as _moved
from drake_flex.base.lazy import lazy_names as _lazy_names

# the function, not its module (a submodule's name would otherwise hide it)
from drake_flex.simulate import Simulation as Simulation
from drake_flex.simulate import simulate as simulate

_CONTROLLERS = "drake_flex.systems.controllers"
# each public name -> its module, imported on first use (drake_flex.base.lazy)
_EXPORTS = {
    "BeamParams": "drake_flex.models.params",
    "ChainArmModel": "drake_flex.models.chain_arm",
    "ComputedTorqueController": _CONTROLLERS + ".computed_torque",
    "ComputedTorqueController_": _CONTROLLERS + ".computed_torque",
    "DifferentiatingFilter": "drake_flex.systems.filters",
    "DifferentiatingFilter_": "drake_flex.systems.filters",
    "DynamicController": "drake_flex.systems.controllers.dynamic",
    "DynamicController_": "drake_flex.systems.controllers.dynamic",
    "ExtendedKalmanFilter": "drake_flex.compiled.ekf",
    "FlexibleLink": "drake_flex.models.chain_parts",
    "FlexibleLinkModel": "drake_flex.models.flex1",
    "FlexibleLinkParams": "drake_flex.models.params",
    "FlexibleLinkPlant": "drake_flex.systems.plants",
    "FlexibleLinkPlant_": "drake_flex.systems.plants",
    "Hub": "drake_flex.models.chain_parts",
    "LawKind": "drake_flex.kinds",
    "LawSystems": "drake_flex.kinds",
    "LocalizationController": "drake_flex.systems.controllers.localization",
    "LocalizationController_": "drake_flex.systems.controllers.localization",
    "ModelPredictiveController": "drake_flex.compiled.mpc",
    "PdController": "drake_flex.systems.controllers.pd",
    "PdController_": "drake_flex.systems.controllers.pd",
    "PlanarChain": "drake_flex.models.chain",
    "PlanarChainPlant": "drake_flex.systems.plants",
    "PlanarChainPlant_": "drake_flex.systems.plants",
    "PlantKind": "drake_flex.kinds",
    "RigidFlexibleParams": "drake_flex.models.params",
    "RigidFlexibleTwoLinkModel": "drake_flex.models.flex2",
    "RigidFlexibleTwoLinkPlant": "drake_flex.systems.plants",
    "RigidFlexibleTwoLinkPlant_": "drake_flex.systems.plants",
    "RigidLink": "drake_flex.models.chain_parts",
    "RigidTwoLinkModel": "drake_flex.models",
    "RigidTwoLinkParams": "drake_flex.models.params",
    "RigidTwoLinkPlant": "drake_flex.systems.plants",
    "RigidTwoLinkPlant_": "drake_flex.systems.plants",
    "SecondOrderPrefilter": "drake_flex.systems.blocks",
    "ShapedStepReference": "drake_flex.systems.shaped_reference",
    "ShapedStepReference_": "drake_flex.systems.shaped_reference",
    "SineReference": "drake_flex.systems.blocks",
    "SpinUpReference": "drake_flex.systems.blocks",
    "SpinUpReference_": "drake_flex.systems.blocks",
    "StepDisturbance": "drake_flex.systems.blocks",
    "StepReference": "drake_flex.systems.blocks",
    "TwoFlexibleLinkModel": "drake_flex.models.flexflex",
    "TwoFlexibleLinkPlant": "drake_flex.systems.plants",
    "TwoFlexibleLinkPlant_": "drake_flex.systems.plants",
    "TwoFlexibleParams": "drake_flex.models.params",
    "register_law": "drake_flex.kinds",
    "register_plant": "drake_flex.kinds",
}


_moved.install()  # the old module paths, for one release
if "gymnasium" in __import__("sys").modules:  # its ids, at no import cost
    import drake_flex.envs  # noqa: F401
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

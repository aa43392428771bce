"""Controllers: each a LeafSystem with the output port ``actuation``
(each imported on first use, so a run defines only the laws it builds)."""

from drake_flex.base.lazy import lazy_names as _lazy_names

_EXPORTS = {
    "ComputedTorqueController": "computed_torque",
    "ComputedTorqueController_": "computed_torque",
    "DynamicController": "dynamic",
    "DynamicController_": "dynamic",
    "LocalizationController": "localization",
    "LocalizationController_": "localization",
    "PdController": "pd",
    "PdController_": "pd",
}


__getattr__, __dir__ = _lazy_names(
    __name__, {name: f"{__name__}.{module}"
               for name, module in _EXPORTS.items()})

__all__ = sorted(_EXPORTS)

"""Controllers: each a LeafSystem with the output port ``actuation``
(each imported on first use, so a run defines only the laws it builds)."""

from importlib import import_module as _import_module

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


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(
            f"module 'drake_flex.controllers' has no attribute {name!r}")
    value = getattr(_import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))


__all__ = sorted(_EXPORTS)

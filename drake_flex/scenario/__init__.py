"""The scenario layer: a run described as data. The ``Scenario`` schema
(``schema``) and its sections (``sections``), the override engine of
``--set`` and of sweeps (``overrides``), YAML read with bounds
(``yaml_text``) and the shipped scenarios (``catalog``). It knows the
kinds and the compiled backends' names; it builds no diagram."""

from drake_flex.scenario.schema import (
    DEFAULT_LAW,
    DEFAULT_PLANT,
    RIGID_TARGET,
    Scenario,
    load_scenario,
)

__all__ = ["DEFAULT_LAW", "DEFAULT_PLANT", "RIGID_TARGET", "Scenario",
           "load_scenario"]

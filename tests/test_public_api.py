"""The public contract's names (design section 2) import from drake_flex,
and the plants they build have the contract's state sizes."""

import drake_flex


def test_contract_names_import_from_the_package():
    from drake_flex import (  # noqa: F401
        FlexibleLinkParams,
        FlexibleLinkPlant,
        RigidFlexibleParams,
        RigidFlexibleTwoLinkPlant,
        RigidTwoLinkParams,
        RigidTwoLinkPlant,
    )

    for name in drake_flex.__all__:
        assert hasattr(drake_flex, name), name


def test_plants_from_the_package_have_the_contract_states():
    # x = [q, delta, qdot, deltadot]: 2 (2 + 0), 2 (1 + 2), 2 (2 + 2)
    assert drake_flex.RigidTwoLinkPlant().num_continuous_states() == 4
    flex1 = drake_flex.FlexibleLinkPlant(drake_flex.FlexibleLinkParams(), 2)
    assert flex1.num_continuous_states() == 6
    flex2 = drake_flex.RigidFlexibleTwoLinkPlant(
        drake_flex.RigidFlexibleParams(), 2)
    assert flex2.num_continuous_states() == 8
    assert flex2.GetInputPort("actuation").size() == 2


def test_help_and_signature_list_the_constructor_arguments():
    import inspect
    import pydoc

    sig = inspect.signature(drake_flex.DynamicController)
    assert {"K1", "mu", "D1", "D0", "K0", "model", "gravity_model"} <= set(
        sig.parameters)
    assert "converter" not in sig.parameters
    text = pydoc.render_doc(drake_flex.DynamicController,
                            renderer=pydoc.plaintext)
    assert "K1" in text and "Dynamic controller" in text
    for cls in (drake_flex.RigidFlexibleTwoLinkPlant,
                drake_flex.FlexibleLinkPlant, drake_flex.PdController,
                drake_flex.ComputedTorqueController,
                drake_flex.LocalizationController,
                drake_flex.DifferentiatingFilter,
                drake_flex.RigidTwoLinkPlant):
        assert cls.__doc__, cls
        assert "args" not in inspect.signature(cls).parameters, cls


def test_version_license_and_citation():
    import tomllib

    from conftest import ROOT
    import yaml

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert drake_flex.__version__ == project["version"]
    assert "BSD 3-Clause" in (ROOT / "LICENSE").read_text()
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert citation["version"] == project["version"]
    assert citation["license"] == project["license"]
    assert (ROOT / "CHANGELOG.md").read_text().startswith("# Changelog")


def test_every_plant_params_controller_and_block_is_exported():
    import inspect

    from drake_flex.models import params
    from drake_flex.systems import blocks, controllers, filters, plants

    for module in (blocks, controllers, filters, params, plants):
        for name, value in vars(module).items():
            public = not name.startswith("_") and (
                inspect.isclass(value) or callable(value)) and getattr(
                value, "__module__", "").startswith(module.__name__)
            if public and name[0].isupper() and name.isascii():
                assert name in drake_flex.__all__, f"{module.__name__}.{name}"

"""The module paths before the layout by layers still import, for one
release, as the new modules themselves (never a second copy) with a
DeprecationWarning naming the new path (drake_flex.base.moved)."""

import importlib
import sys
import warnings

import pytest

from drake_flex.base.moved import MOVED, new_name

OLD = sorted(f"drake_flex.{old}" for old in MOVED) + [
    "drake_flex.controllers.pd", "drake_flex.backends.casadi",
    "drake_flex.arms.flex1", "drake_flex.laws.dynamic"]


@pytest.mark.parametrize("old", OLD)
def test_an_old_path_is_the_new_module(old):
    new = importlib.import_module(new_name(old))
    sys.modules.pop(old, None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        module = importlib.import_module(old)
    assert module is new
    assert any(issubclass(w.category, DeprecationWarning) and
               new.__name__ in str(w.message) for w in caught)


def test_a_class_has_one_identity_under_both_paths():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        from drake_flex.controllers.pd import PdController as Old
    from drake_flex.systems.controllers.pd import PdController

    assert Old is PdController
    assert PdController.__module__ == "drake_flex.systems.controllers.pd"


def test_no_new_path_is_taken_for_an_old_one():
    assert new_name("drake_flex.systems.plants") is None
    assert new_name("drake_flex.scenario") is None
    assert new_name("drake_flex.kinds") is None
    assert new_name("numpy.linalg") is None

"""Names a package imports on first use (PEP 562), so that a run defines
the systems it builds, not every template of the package."""

from __future__ import annotations

from collections.abc import Callable
from importlib import import_module
import sys


def lazy_names(package: str, exports: dict[str, str]
               ) -> tuple[Callable[[str], object], Callable[[], list]]:
    """(``__getattr__``, ``__dir__``) for the module named ``package``:
    each name of ``exports`` is read from its module (the value, a full
    module name) on first access and kept in the package's namespace."""
    namespace = sys.modules[package].__dict__

    def __getattr__(name: str):
        module = exports.get(name)
        if module is None:
            raise AttributeError(
                f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(module), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(exports))

    return __getattr__, __dir__

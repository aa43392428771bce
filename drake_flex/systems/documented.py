"""Docstrings and signatures for TemplateSystem classes.

``TemplateSystem.define`` builds each scalar type's class from a function;
the class it returns has neither that function's docstring nor a useful
signature (``inspect.signature`` gives ``(*args, **kwargs)``, from the
template's ``__init__``). ``documented``, applied under ``define``, gives
each class the function's docstring and the signature of its
``_construct`` (without ``self`` and ``converter``), so that ``help()`` and
``inspect.signature`` show the constructor's arguments.
``template_system(name, __name__)`` is ``TemplateSystem.define(name)``
over ``documented`` in the caller's module, named explicitly: without a
scope pydrake finds the module by inspecting the call stack, which costs
several milliseconds a template at import.
"""

from __future__ import annotations

import functools
import inspect
import sys

from pydrake.systems.scalar_conversion import TemplateSystem


def documented(instantiate):
    """Wrap a TemplateSystem instantiation function (see module doc)."""

    @functools.wraps(instantiate)
    def wrapper(T):
        cls = instantiate(T)
        signature = inspect.signature(cls._construct)
        cls.__signature__ = signature.replace(parameters=[
            p for name, p in signature.parameters.items()
            if name not in ("self", "converter")])
        cls.__doc__ = inspect.cleandoc(instantiate.__doc__ or "")
        return cls

    return wrapper


def template_system(name: str, module: str):
    """A decorator: ``TemplateSystem.define(name)`` of the ``documented``
    instantiation function, in the module named ``module``."""
    scope = sys.modules[module]

    def decorator(instantiate):
        return TemplateSystem.define(name, scope=scope)(
            documented(instantiate))

    return decorator

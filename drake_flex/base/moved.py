"""The module paths of the package before its layout by layers, each an
alias of its new path for one release (CHANGELOG): ``import
drake_flex.tracing`` is ``drake_flex.compiled.tracing``, with a
DeprecationWarning naming the new path. The finder comes first in
``sys.meta_path`` and answers only the old names (none of which is a
module now): a module of an old package path (``drake_flex.controllers.pd``)
would otherwise be found again in the new folder and loaded twice."""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

# old path -> new path, both under drake_flex (a package's modules follow)
MOVED = {
    "errors": "base.errors",
    "interrupts": "base.interrupts",
    "lazy": "base.lazy",
    "checks": "base.checks",
    "linalg": "base.linalg",
    "params": "models.params",
    "beam": "models.beam",
    "shaping": "models.shaping",
    "analysis.zero_dynamics": "models.zero_dynamics",
    "models.multibody": "systems.multibody",
    "plants": "systems.plants",
    "filters": "systems.filters",
    "blocks": "systems.blocks",
    "shaped_reference": "systems.shaped_reference",
    "documented": "systems.documented",
    "visualization": "systems.visualization",
    "controllers": "systems.controllers",
    "analysis.linear": "systems.linear",
    "tracing": "compiled.tracing",
    "expression_graph": "compiled.expression_graph",
    "codegen": "compiled.codegen",
    "casadi_trace": "compiled.casadi_trace",
    "error_coordinates": "compiled.error_coordinates",
    "native": "compiled.native",
    "native_library": "compiled.native_library",
    "native_template": "compiled.native_template",
    "backends": "compiled.backends",
    "arms": "kinds.arm_kinds",
    "laws": "kinds.law_kinds",
    "sections": "scenario.sections",
    "overrides": "scenario.overrides",
    "yaml_text": "scenario.yaml_text",
    "catalog": "scenario.catalog",
    "cli": "app.cli",
    "flags": "app.flags",
    "sweep_cli": "app.sweep_cli",
    "sweep": "app.sweep",
    "sweep_jobs": "app.sweep_jobs",
    "outputs": "app.outputs",
    "plotting": "app.plotting",
    "run_folder": "app.run_folder",
    "progress": "app.progress",
    "compare": "app.compare",
    "reproduce": "thesis.reproduce",
    "reproduce_report": "thesis.report",
    "reproduce_tables": "thesis.tables",
    "thesis_tables": "thesis.printed",
}


def new_name(fullname: str) -> str | None:
    """The current path of an old ``drake_flex`` module path, or None."""
    parts = fullname.split(".")
    if parts[0] != "drake_flex":
        return None
    for k in range(len(parts), 1, -1):
        new = MOVED.get(".".join(parts[1:k]))
        if new is not None:
            return ".".join(["drake_flex", new, *parts[k:]])
    return None


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    def find_spec(self, fullname, path=None, target=None):
        if new_name(fullname) is None:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec):
        return None

    def exec_module(self, module) -> None:
        new = new_name(module.__name__)
        warnings.warn(f"{module.__name__} is now {new}; the old path goes "
                      "in the next release", DeprecationWarning,
                      stacklevel=2)
        # the import system returns what sys.modules holds at the end
        sys.modules[module.__name__] = importlib.import_module(new)


def install() -> None:
    """Put the alias finder first in ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _Alias) for f in sys.meta_path):
        sys.meta_path.insert(0, _Alias())

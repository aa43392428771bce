"""The registry of kinds: the only tables of plant and law names.

A *plant kind* says what an arm is (its parameter section, how its plant
is built, its number of joints, its defaults as data); a *law kind* what a
control law is (its config section, how its systems are made for a plant,
which state it reads, which plants it supports). The scenario schema, the
command line's choices, the diagram's wiring, sweeps and the reproduction
read these records and name no kind themselves.

The shipped kinds are the modules of ``drake_flex.kinds.arm_kinds`` and
``drake_flex.kinds.law_kinds``; another package adds its own through the
entry-point group ``drake_flex.kinds`` (each entry a module that calls
``register_plant`` or ``register_law`` when imported), so a new arm or law
is one module::

    [project.entry-points."drake_flex.kinds"]
    lqr = "my_package.lqr_law"
"""

from __future__ import annotations

from collections.abc import Callable
import dataclasses
import importlib
from importlib import metadata
import pkgutil
from typing import Any

ENTRY_POINTS = "drake_flex.kinds"


@dataclasses.dataclass(frozen=True)
class PlantKind:
    """An arm.

    Attributes:
        name: the scenario's ``plant`` value and its parameter section.
        params: the parameter dataclass (validates itself: ``validate()``).
        num_joints: actuated joints (the length of every per-joint vector).
        make_plant: ``make_plant(params, n_modes)`` -> the plant system.
        description: one line for ``--list`` and help texts.
        flexible: whether the arm has assumed modes (``n_modes``, payload
            changes, deflection plots).
        flexible_links: how many links carry ``n_modes`` modes each.
        payload_beam: the field of ``params`` (a BeamParams) whose payload
            fields are the arm's payload.
        defaults: dotted scenario keys and values this arm starts from
            (applied by the override engine on top of the dataclasses'
            defaults, before the laws' own ``defaults``).
        initial_conditions: named initial joint positions (``--ic``).
        identifiable: the dotted keys ``scripts/identify.py`` fits when
            it is not told which.
    """

    name: str
    params: type
    num_joints: int
    make_plant: Callable[[Any, int], Any]
    description: str
    flexible: bool = False
    flexible_links: int = 1
    payload_beam: str = "beam"
    defaults: dict = dataclasses.field(default_factory=dict)
    initial_conditions: dict = dataclasses.field(default_factory=dict)
    identifiable: tuple[str, ...] = ()


@dataclasses.dataclass(frozen=True)
class LawSystems:
    """What a law adds to a diagram: its controller (input ports named
    after the signals it reads, output port ``actuation``) and the
    differentiating filter it needs, if any (input ``y``, outputs
    ``estimate`` and ``yddot_hat``)."""

    controller: Any
    filter: Any = None


@dataclasses.dataclass(frozen=True)
class LawKind:
    """A control law.

    Attributes:
        name: the scenario's ``controller`` value and its config section.
        config: the config dataclass; ``config.validate(n)`` raises
            ValueError naming the field (``n``: the arm's joints).
        make: ``make(config, plant, model, scenario)`` -> LawSystems;
            ``model`` is the model the law may use (the plant's own, or the
            deliberately wrong one of ``scenario.model_error``).
        description: one line for help texts.
        plants: the plant kinds it supports (None: every arm).
        state: ``joints`` ([q_joints, qdot_joints] for the input
            ``estimated_state``) or ``full`` (the plant's whole state).
        defaults: per plant name, dotted keys of this law's section and
            their values on that arm.
        aliases: other controller names and the dotted keys they set, e.g.
            ``{"rigid-dynamic": {"design": "rigid"}}``.
        label: ``label(config)`` -> the run's controller name in titles,
            folders and metrics (default: ``name``).
        target_poles: ``target_poles(config, n)`` -> the closed loop's
            designed poles, or None.
        target_name: what those poles are, for reports.
        cli_defaults: dotted scenario keys a command line without a
            scenario file starts from with this law.
        flags: extra command-line flags, ``{flag: (help, fn)}`` with
            ``fn(value) -> {dotted key: value}``.
        adjust_plant: ``adjust_plant(config, params)`` -> the arm's
            parameters as this law needs them (e.g. the output y = q of a
            rigid-model design), or None.
        symbolic: ``symbolic(config)`` -> None when the law's systems
            convert to Expression (its runs compile), else why not (its
            runs use the Python systems and say so); None: always.
        feedback: False for a law that reads nothing (a recorded command
            played open loop): no loop to linearise or compare.
    """

    name: str
    config: type
    make: Callable[..., LawSystems]
    description: str
    plants: tuple[str, ...] | None = None
    state: str = "full"
    defaults: dict = dataclasses.field(default_factory=dict)
    aliases: dict = dataclasses.field(default_factory=dict)
    label: Callable[[Any], str] | None = None
    target_poles: Callable[[Any, int], Any] | None = None
    target_name: str = "reference model"
    cli_defaults: dict = dataclasses.field(default_factory=dict)
    flags: dict = dataclasses.field(default_factory=dict)
    adjust_plant: Callable[[Any, Any], Any] | None = None
    symbolic: Callable[[Any], str | None] | None = None
    feedback: bool = True

    def supports(self, plant: str) -> bool:
        """Whether the law runs on the plant kind ``plant``."""
        return self.plants is None or plant in self.plants

    def run_label(self, config) -> str:
        """The controller's name for this configuration."""
        return self.label(config) if self.label else self.name


_PLANTS: dict[str, PlantKind] = {}
_LAWS: dict[str, LawKind] = {}
_loaded = False


def register_plant(kind: PlantKind) -> PlantKind:
    """Add an arm; its name must be new."""
    _add(_PLANTS, kind, "plant")
    return kind


def register_law(kind: LawKind) -> LawKind:
    """Add a control law; its name and aliases must be new."""
    for alias in kind.aliases:
        if alias in _LAWS or any(alias in k.aliases for k in _LAWS.values()):
            raise ValueError(f"law alias {alias!r} is registered already")
    _add(_LAWS, kind, "law")
    return kind


def _add(table: dict, kind, what: str) -> None:
    if not kind.name.isidentifier():
        raise ValueError(f"a {what} kind's name is a Python identifier (it "
                         f"names a scenario section), got {kind.name!r}")
    if kind.name in table and table[kind.name] is not kind:
        raise ValueError(f"{what} kind {kind.name!r} is registered already")
    table[kind.name] = kind


def load() -> None:
    """Import the shipped kinds and those of installed packages (once)."""
    global _loaded
    if _loaded:
        return
    _loaded = True
    for package in ("drake_flex.kinds.arm_kinds", "drake_flex.kinds.law_kinds"):
        module = importlib.import_module(package)
        for info in sorted(pkgutil.iter_modules(module.__path__),
                           key=lambda i: i.name):
            importlib.import_module(f"{package}.{info.name}")
    for entry in metadata.entry_points(group=ENTRY_POINTS):
        _load_plugin(entry)


def _load_plugin(entry) -> None:
    """Import one installed package's kinds; a plugin that is missing,
    fails at import or registers a clashing or badly named kind is left
    out whole (the tables as before it) and named in one warning line on
    stderr, and the shipped kinds keep working."""
    import sys

    from drake_flex.base.errors import excerpt, first_line

    plants, laws = dict(_PLANTS), dict(_LAWS)
    try:
        importlib.import_module(entry.value.split(":")[0])
    except Exception as err:  # any failure of someone else's code
        _PLANTS.clear()
        _PLANTS.update(plants)
        _LAWS.clear()
        _LAWS.update(laws)
        why = (f"the drake_flex.kinds plugin {excerpt(entry.name, 40)!r} "
               f"({excerpt(entry.value, 60)}) was skipped: "
               f"{type(err).__name__}: {first_line(err)}")
        print(f"warning: {why}"[:240], file=sys.stderr)


def plants() -> dict[str, PlantKind]:
    """Every plant kind by name, in registration order."""
    load()
    return dict(_PLANTS)


def laws() -> dict[str, LawKind]:
    """Every law kind by name, in registration order."""
    load()
    return dict(_LAWS)


def plant(name: str) -> PlantKind:
    """The plant kind ``name``; ValueError naming the choices."""
    table = plants()
    if name not in table:
        raise ValueError(f"plant must be one of {', '.join(table)}, "
                         f"got {name!r}")
    return table[name]


def law(name: str) -> LawKind:
    """The law kind ``name`` (not an alias); ValueError naming the
    choices."""
    table = laws()
    if name not in table:
        raise ValueError(f"controller must be one of "
                         f"{', '.join(law_names())}, got {name!r}")
    return table[name]


def law_names() -> list[str]:
    """Every controller name a scenario may give: laws and aliases."""
    names = []
    for kind in laws().values():
        names += [kind.name, *kind.aliases]
    return names


def resolve_law(name: str) -> tuple[LawKind, dict]:
    """The law kind a controller name selects and the dotted keys of its
    section an alias sets (empty for a law's own name)."""
    for kind in laws().values():
        if name == kind.name:
            return kind, {}
        if name in kind.aliases:
            return kind, dict(kind.aliases[name])
    return law(name), {}

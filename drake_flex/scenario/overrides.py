"""The one override engine: a dotted key and a value onto a Scenario.

Scenario files, ``--set``, the command line's flags and sweeps all set
fields through ``set_value``, with the same rules:

- ``a.b.c`` names a field; ``a.b[i]`` one entry of a per-joint vector,
  ``a.b[*]`` every entry;
- a number where a vector of numbers is expected is broadcast to every
  joint (``pd.kp=400`` is ``pd.kp=[400, 400]`` on a two-joint arm);
- an integral number is taken for an integer field and 0/1 for a boolean;
- ``controller`` accepts a law's aliases (``rigid-dynamic`` is
  ``controller: dynamic`` with ``dynamic.design: rigid``);
- the value is then typed by Drake's ``yaml_load_typed`` against the
  schema, so a wrong type is refused with Drake's message, prefixed by the
  key.
"""

from __future__ import annotations

import math
import re
import typing

from pydrake.common.yaml import yaml_load_typed
import yaml

from drake_flex import kinds
from drake_flex.base.errors import first_line

_KEY = re.compile(r"^([A-Za-z_]\w*(?:\.[A-Za-z_]\w*)*)(?:\[(\d+|\*)\])?$")


def _short(text: str) -> str:
    """A key as messages show it: at most 20 characters (never a file's
    content)."""
    text = str(text)
    return text if len(text) <= 20 else text[:20] + "..."


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _field_names(obj) -> list[str]:
    fields = getattr(obj, "__dataclass_fields__", None)
    if fields is not None:
        return list(fields)
    return [f.name for f in getattr(type(obj), "__fields__", ())]


def _hint(obj, name: str):
    try:
        return typing.get_type_hints(type(obj)).get(name)
    except (NameError, TypeError):
        return None


def _is_vector_hint(hint) -> bool:
    """list[float] or list[float] | None."""
    args = typing.get_args(hint)
    if typing.get_origin(hint) is list:
        return args in ((float,), (int,))
    return any(_is_vector_hint(a) for a in args if a is not type(None))


def _resolve(scenario, path: list[str], key: str):
    obj = scenario
    for i, part in enumerate(path):
        if part not in _field_names(obj):
            where = ".".join(path[:i]) or "the scenario"
            raise ValueError(f"{_short(key)}: {where} has no field "
                             f"{_short(part)!r}")
        if i < len(path) - 1:
            obj = getattr(obj, part)
    return obj


def _coerce(obj, name: str, value, index: str | None, key: str, n: int):
    current = getattr(obj, name)
    if index is not None:
        if not isinstance(current, list):
            raise ValueError(f"{_short(key)}: {name} is not a vector")
        values = list(current)
        targets = range(len(values)) if index == "*" else [int(index)]
        for i in targets:
            if i >= len(values):
                raise ValueError(f"{_short(key)}: index out of range (size "
                                 f"{len(values)})")
            values[i] = _coerce_one(values[i], value)
        return values
    if _is_number(value) and (isinstance(current, list) or (
            current is None and _is_vector_hint(_hint(obj, name)))):
        return [float(value)] * (len(current) if current else n)
    return _coerce_one(current, value)


def _coerce_one(current, value):
    if isinstance(current, bool):
        return bool(value) if _is_number(value) and value in (0, 1) \
            else value
    if isinstance(current, int) and _is_number(value) \
            and math.isfinite(value) and float(value) == int(value):
        return int(value)
    return value


def set_value(scenario, key: str, value):
    """The scenario with ``key`` set to ``value`` (a Python value, as YAML
    would give it). Raises ValueError naming the key."""
    match = _KEY.match(key.strip())
    if not match:
        raise ValueError(f"{_short(key)!r} is not a dotted key (names of "
                         "letters, digits and _, optionally ending in [i] "
                         "or [*])")
    path, index = match.group(1).split("."), match.group(2)
    if path == ["controller"] and index is None:
        kind, extra = kinds.resolve_law(str(value))
        scenario = _assign(scenario, path, kind.name, key)
        for sub, sub_value in extra.items():
            scenario = set_value(scenario, f"{kind.name}.{sub}", sub_value)
        return scenario
    obj = _resolve(scenario, path, key)
    n = kinds.plant(scenario.plant).num_joints \
        if scenario.plant in kinds.plants() else 2
    value = _coerce(obj, path[-1], value, index, key, n)
    return _assign(scenario, path, value, key)


def _assign(scenario, path: list[str], value, key: str):
    data = value
    for part in reversed(path):
        data = {part: data}
    try:
        return yaml_load_typed(
            schema=type(scenario), data=yaml.safe_dump(data),
            defaults=scenario, retain_map_defaults=True)
    except (RuntimeError, ValueError, TypeError, AssertionError) as err:
        # Drake's typed loader refusing the value: a wrong type or shape
        what = (f"a section takes a mapping of its fields, got "
                f"{str(value)[:40]!r}" if isinstance(err, AssertionError)
                else first_line(err))
        raise ValueError(f"{_short(key)}: {what}") from None


def leaves(data: dict, prefix: str = "") -> list[tuple[str, object]]:
    """The (dotted key, value) pairs of a nested mapping, depth first in
    its order (lists and scalars are leaves)."""
    out = []
    for name, value in data.items():
        key = f"{prefix}{name}"
        if isinstance(value, dict) and value:
            out += leaves(value, key + ".")
        else:
            out.append((key, value))
    return out


def apply(scenario, overrides: dict):
    """The scenario with every (dotted key: value) of ``overrides`` set
    in order."""
    for key, value in overrides.items():
        scenario = set_value(scenario, key, value)
    return scenario

"""YAML text as plain data, for the override engine: PyYAML's safe loader
with YAML 1.2's numbers (``1e-3`` is a float, as Drake reads it) and a
mapping that repeats a key refused (Drake's loader keeps the last one
silently)."""

from __future__ import annotations

import re

import yaml

from drake_flex.base.errors import first_line

_FLOAT = re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+
    |[-+]?(?:[0-9][0-9_]*)?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$""", re.X)
DISTRIBUTIONS = ("!Uniform", "!Gaussian", "!UniformDiscrete", "!Deterministic",
                 "!UniformVector", "!GaussianVector")


class _Loader(yaml.SafeLoader):
    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise ValueError(
                    f"the key {str(key)[:20]!r} appears twice (line "
                    f"{key_node.start_mark.line + 1})")
            seen.add(key)
        return super().construct_mapping(node, deep)


_Loader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if tag != "tag:yaml.org,2002:float"]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT,
                              list("-+0123456789."))
for _tag in DISTRIBUTIONS:  # a sweep's random draws: their fields as a map
    _Loader.add_constructor(
        _tag, lambda loader, node: loader.construct_mapping(node))


# the most YAML a scenario, a sweep or a --set value may hold: the
# shipped files are a few kB, every field a few numbers per joint, and
# PyYAML reads about 90 kB/s of a long list
MAX_TEXT = 256 * 1024


TOO_DEEP = ("not valid YAML: nested deeper than a reader follows (a "
            "scenario's or sweep's fields are a few levels deep)")


def check_size(text: str) -> None:
    """ValueError when ``text`` holds more than MAX_TEXT characters."""
    if len(text) > MAX_TEXT:
        raise ValueError(_too_big(len(text)))


def _too_big(size: int) -> str:
    return (f"{size / 1024:.0f} kB of YAML is more than the "
            f"{MAX_TEXT // 1024} kB a scenario or sweep may hold (every "
            "field takes a few numbers per joint)")


def read_text(path) -> str:
    """The text of the YAML file ``path``, read only when it is a regular
    file of at most 4 MAX_TEXT bytes (a 10 GB sparse file, a device or a
    pipe is refused before any of it is read; ValueError in one line,
    OSError when it cannot be opened)."""
    import os
    import stat

    st = os.stat(path)
    if not stat.S_ISREG(st.st_mode):
        raise ValueError("not a regular file")
    if st.st_size > 4 * MAX_TEXT:
        raise ValueError(_too_big(st.st_size))
    with open(path, encoding="utf-8") as f:
        text = f.read(4 * MAX_TEXT + 1)  # a file that grew since its stat
    check_size(text)
    return text


def parse(text: str):
    """The plain data of ``text``; ValueError with a one-line message for a
    syntax error, a repeated key or more than MAX_TEXT characters."""
    check_size(text)
    try:
        return yaml.load(text, Loader=_Loader)  # noqa: S506 (safe loader)
    except yaml.YAMLError as err:
        raise ValueError(f"not valid YAML: {first_line(err)}") from None
    except RecursionError:
        raise ValueError(TOO_DEEP) from None


def parse_mapping(text: str, what: str) -> dict:
    """``text`` as a mapping (empty text: {}); ValueError otherwise."""
    data = parse(text)
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ValueError(f"{what} must be a YAML mapping of fields, got a "
                         f"{type(data).__name__}")
    return data


def refuse_duplicate_keys(text: str) -> None:
    """ValueError naming the first repeated key of ``text`` (syntax errors
    are left to Drake's own parser)."""
    check_size(text)
    try:
        yaml.load(text, Loader=_Loader)  # noqa: S506 (safe loader)
    except yaml.YAMLError:
        return
    except RecursionError:
        raise ValueError(TOO_DEEP) from None

"""The reference tables of the docs, made from the code: the command
line's flags (its argparse parser), the registered arms and laws (the
kinds), the shipped scenarios (the catalog) and every scenario key (the
``Scenario`` dataclass with its defaults). Each lives in a page between
``<!-- generated: NAME -->`` and ``<!-- end: NAME -->``;
``python scripts/doc_tables.py`` rewrites them, and a test fails when a
page is stale, so a new kind, flag or key updates the docs."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from drake_flex import kinds

PAGES = {"flags": "cli.md", "kinds": "cli.md", "scenarios": "scenarios.md",
         "keys": "scenario_keys.md"}


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def flags_table() -> str:
    """Every flag of ``run_diagram.py``: its form and its help."""
    from drake_flex.app.cli import build_parser

    parser = build_parser()
    formatter = parser._get_formatter()
    rows = ["| flag | meaning |", "| --- | --- |"]
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction) or \
                action.help == argparse.SUPPRESS:
            continue
        form = formatter._format_action_invocation(action)
        rows.append(f"| `{_cell(form)}` | "
                    f"{_cell(formatter._expand_help(action))} |")
    return "\n".join(rows)


def kinds_table() -> str:
    """The arms and laws registered (shipped, and any a package adds)."""
    rows = ["| arm | joints | flexible links | what |",
            "| --- | --- | --- | --- |"]
    for name, arm in sorted(kinds.plants().items()):
        links = arm.flexible_links if arm.flexible else 0
        rows.append(f"| `{name}` | {arm.num_joints} | {links} | "
                    f"{_cell(arm.description)} |")
    rows += ["", "| law | arms | what |", "| --- | --- | --- |"]
    for name, law in sorted(kinds.laws().items()):
        arms = ", ".join(f"`{p}`" for p in law.plants) if law.plants \
            else "every arm"
        aliases = "".join(f" (also `{a}`)" for a in sorted(law.aliases))
        rows.append(f"| `{name}`{aliases} | {arms} | "
                    f"{_cell(law.description)} |")
    return "\n".join(rows)


def scenarios_table() -> str:
    """The shipped scenarios and their first comment lines."""
    from drake_flex.scenario.catalog import (
        description,
        scenario_dir,
        scenario_names,
    )

    rows = ["| name | what |", "| --- | --- |"]
    for name in scenario_names():
        what = description(scenario_dir() / f"{name}.yaml")
        rows.append(f"| `{name}` | {_cell(what)} |")
    return "\n".join(rows)


def _leaves(obj, prefix: str):
    for field in dataclasses.fields(obj):
        value = getattr(obj, field.name)
        key = f"{prefix}{field.name}"
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            yield from _leaves(value, key + ".")
        else:
            t = field.type
            kind = t if isinstance(t, str) else (
                t.__name__ if isinstance(t, type) else str(t))
            yield key, kind, value


def keys_table() -> str:
    """Every scenario key with its type and its default (the schema's, on
    the default arm and law; an arm's or a law's own defaults apply on
    top: drake_flex.scenario.schema)."""
    from drake_flex.scenario import Scenario

    rows = ["| key | type | default |", "| --- | --- | --- |"]
    for key, kind, value in _leaves(Scenario(), ""):
        shown = repr(value) if not isinstance(value, str) else value
        rows.append(f"| `{key}` | {_cell(kind)} | `{_cell(shown)}` |")
    return "\n".join(rows)


TABLES = {"flags": flags_table, "kinds": kinds_table,
          "scenarios": scenarios_table, "keys": keys_table}


def markers(name: str) -> tuple[str, str]:
    return f"<!-- generated: {name} -->", f"<!-- end: {name} -->"


def current(text: str, name: str) -> str:
    """The block ``name`` as the page has it."""
    begin, end = markers(name)
    return text[text.index(begin) + len(begin):text.index(end)].strip()


def rewrite(docs: Path) -> list[str]:
    """Rewrite every generated block under ``docs``; the pages changed."""
    changed = []
    for name, page in PAGES.items():
        path = docs / page
        text = path.read_text()
        begin, end = markers(name)
        head, rest = text.split(begin)
        _, tail = rest.split(end)
        new = f"{head}{begin}\n{TABLES[name]()}\n{end}{tail}"
        if new != text:
            path.write_text(new)
            changed.append(page)
    return changed

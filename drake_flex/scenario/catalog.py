"""The scenario files shipped with the package (``diagrams/``).

Each file is a YAML ``Scenario`` whose first comment line describes it. A
scenario is named by its file name without ``.yaml``; ``resolve`` accepts
such a name or a path to any YAML file.
"""

from importlib import resources
from pathlib import Path
import re

from drake_flex.base.errors import excerpt


def scenario_dir() -> Path:
    """The folder of the shipped scenario files (inside the package)."""
    return Path(str(resources.files("drake_flex") / "diagrams"))


def scenario_names() -> list[str]:
    """Names of the shipped scenarios, sorted."""
    def natural(name: str):  # table3-2 before table3-10
        return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)",
                                                               name)]

    return sorted((p.stem for p in scenario_dir().glob("*.yaml")),
                  key=natural)


def description(path: Path) -> str:
    """The first comment line of a scenario file, without the '#'."""
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("#"):
                return line.lstrip("#").strip()
    return ""


def listing() -> list[str]:
    """One line per shipped scenario: name and description."""
    names = scenario_names()
    width = max(len(n) for n in names)
    return [f"{n:<{width}}  {description(scenario_dir() / f'{n}.yaml')}"
            for n in names]


def resolve(name_or_path: str) -> Path:
    """A path to an existing file, or the shipped scenario of that name.

    Raises FileNotFoundError naming what is allowed.
    """
    path = Path(name_or_path)
    if path.is_file():
        return path
    shipped = scenario_dir() / f"{Path(name_or_path).stem}.yaml"
    if path.parent == Path(".") and shipped.is_file():
        return shipped
    raise FileNotFoundError(
        f"no such file, and not a shipped scenario (see --list): "
        f"{excerpt(name_or_path)}")


def load_named(name_or_path: str, relative_to: Path | None = None):
    """The Scenario in a YAML file (a path, tried first relative to
    ``relative_to``) or a shipped scenario's name. Raises ValueError with a
    one-line message when it cannot be found, read or validated."""
    from drake_flex.base.errors import first_line
    from drake_flex.scenario import load_scenario

    near = Path(relative_to) / name_or_path if relative_to else None
    try:
        path = near if near is not None and near.is_file() \
            else resolve(name_or_path)
        return load_scenario(filename=str(path))
    except (OSError, ValueError) as err:  # unreadable, or bad content
        raise ValueError(first_line(err)) from None

"""A sweep's runs (drake_flex.app.sweep): the sweep file, and its jobs in a
fixed order (grid product, then seeded draws), each a plain, picklable
scenario text."""

import dataclasses
import hashlib
import itertools
import math
import os
from pathlib import Path
import typing

from pydrake.common import RandomGenerator
from pydrake.common.schema import (
    Deterministic,
    Gaussian,
    Sample,
    Uniform,
    UniformDiscrete,
)
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
import yaml

from drake_flex.base.errors import first_line
from drake_flex.scenario import Scenario
from drake_flex.scenario.overrides import apply

# no ``from __future__ import annotations`` here: yaml_load_typed reads the
# dataclass annotations at run time
DistributionVariant = typing.Union[  # noqa: UP007 (yaml_load_typed)
    float, Deterministic, Gaussian, Uniform, UniformDiscrete]


@dataclasses.dataclass
class SweepConfig:
    """A sweep file: ``base`` is a shipped scenario name or a YAML path
    (relative to the sweep file), ``set`` fixed overrides, ``grid`` values
    per key, ``random`` a distribution per key, drawn ``samples`` times
    with ``seed``."""

    base: str = "main"
    set: dict[str, float] = dataclasses.field(default_factory=dict)
    grid: dict[str, list[float]] = dataclasses.field(default_factory=dict)
    random: dict[str, DistributionVariant] = dataclasses.field(
        default_factory=dict)
    samples: int = 0
    seed: int = 0


@dataclasses.dataclass
class Job:
    """One run of a sweep (plain data: it crosses process boundaries)."""

    index: int
    params: dict
    scenario_yaml: str

    @property
    def key(self) -> str:
        """Identity of the run: a hash of its scenario text."""
        return hashlib.sha1(self.scenario_yaml.encode()).hexdigest()[:16]


MAX_RUNS = 1e6  # runs in one sweep: more is a typo, not a study


def make_jobs(base: Scenario, grid: dict | None = None,
              random: dict | None = None, samples: int = 0,
              seed: int = 0, fixed: dict | None = None) -> list[Job]:
    """The runs of a sweep, in a fixed order (grid product, then draws)."""
    grid, random, fixed = grid or {}, random or {}, fixed or {}
    if random and samples < 1:
        raise ValueError("a sweep with random keys needs samples >= 1")
    if samples < 0:
        raise ValueError(f"samples must be >= 0, got {samples}")
    for key, values in grid.items():
        if not values:
            raise ValueError(f"grid key {key!r} has no values")
    if not 0 <= seed < 2**32:
        raise ValueError(f"seed must be in [0, 2^32), got {seed}")
    count = max(samples, 1) * math.prod(len(v) for v in grid.values())
    if count > MAX_RUNS:
        raise ValueError(f"the sweep has {count:.3g} runs, more than "
                         f"{MAX_RUNS:g}: split it")
    check_axes(fixed, grid, random)
    for key, dist in random.items():
        check_distribution(key, dist)
    generator = RandomGenerator(seed)
    keys = list(grid)
    jobs = []
    for point in itertools.product(*(grid[k] for k in keys)):
        for _ in range(max(samples, 1)):
            params = dict(zip(keys, point, strict=True))
            params.update({k: float(Sample(d, generator))
                           for k, d in random.items()})
            try:
                scenario = apply(base, {**fixed, **params})
            except ValueError as err:
                raise ValueError(f"sweep key {err}") from None
            scenario.validate()
            jobs.append(Job(len(jobs), params,
                            yaml_dump_typed(scenario, schema=Scenario)))
    return jobs


def _vector(key: str) -> tuple[str, str | None]:
    """(the key without its index, the index: a number, "*" or None)."""
    if key.endswith("]") and "[" in key:
        name, index = key[:-1].split("[", 1)
        return name, index
    return key, None


def check_axes(fixed: dict, grid: dict, random: dict) -> None:
    """Each key on one axis only, and no two axes on the same entry: a
    key in both ``grid`` and ``random`` (or in ``set`` and either), or a
    vector given whole (``K1`` or ``K1[*]``) beside one of its entries
    (``K1[0]``), would run other values than a row's labels say."""
    where: dict[str, tuple[str, str]] = {}
    for axis, keys in (("set", fixed), ("grid", grid), ("random", random)):
        for key in keys:
            name, index = _vector(key)
            for other_key, (other_axis, other_index) in (
                    (k, v) for k, v in where.items()
                    if _vector(k)[0] == name):
                whole = index in (None, "*") or other_index in (None, "*")
                if other_key == key or whole:
                    raise ValueError(
                        f"sweep key {key!r} ({axis}) and {other_key!r} "
                        f"({other_axis}) set the same value; give each "
                        "entry on one axis only")
            where[key] = (axis, index)


def check_distribution(key: str, dist) -> None:
    """A random axis's distribution has finite numbers, a standard
    deviation >= 0 and min <= max."""
    fields = {name: getattr(dist, name) for name in
              ("value", "mean", "stddev", "min", "max")
              if hasattr(dist, name)}
    values = getattr(dist, "values", None)
    if values is not None:
        if not len(values):
            raise ValueError(f"random {key!r}: !UniformDiscrete needs values")
        fields.update({f"values[{i}]": v for i, v in enumerate(values)})
    if isinstance(dist, (int, float)):
        fields["value"] = dist
    for name, value in fields.items():
        if not math.isfinite(value):
            raise ValueError(f"random {key!r}: {name} must be finite, got "
                             f"{value!r}")
    if isinstance(dist, Gaussian) and dist.stddev < 0.0:
        raise ValueError(f"random {key!r}: !Gaussian needs stddev >= 0, got "
                         f"{dist.stddev!r}")
    if isinstance(dist, Uniform) and not dist.min <= dist.max:
        raise ValueError(f"random {key!r}: !Uniform needs min <= max, "
                         f"got min {dist.min!r}, max {dist.max!r}")


def load_sweep(filename: str | os.PathLike) -> tuple[SweepConfig, list[Job]]:
    """A sweep file's configuration and its jobs (ValueError on bad
    input, naming what is wrong)."""
    from drake_flex.scenario.catalog import load_named
    from drake_flex.scenario.yaml_text import read_text, refuse_duplicate_keys

    filename = Path(filename)
    try:
        text = read_text(filename)
        refuse_duplicate_keys(text)
        config = yaml_load_typed(schema=SweepConfig, data=text)
    except (OSError, RuntimeError, ValueError) as err:  # Drake: RuntimeError
        raise ValueError(first_line(err)) from None
    except yaml.YAMLError as err:  # a tag Drake's reader takes for a variant
        raise ValueError(f"not valid YAML: {first_line(err)}") from None
    try:
        base = load_named(config.base, relative_to=filename.parent)
    except ValueError as err:
        raise ValueError(f"base {config.base}: {err}") from None
    jobs = make_jobs(base, config.grid, config.random, config.samples,
                     config.seed, config.set)
    return config, jobs

"""Checks of scenario values, each raising ValueError naming the field and
what is allowed."""

from __future__ import annotations

import dataclasses
import math


def check_positive(name: str, value) -> None:
    """``value`` is a finite number > 0."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be > 0, got {value!r}")


def check_count(name: str, value, allow_none: bool = False) -> None:
    """``value`` is an integer >= 1 (or null with ``allow_none``)."""
    if value is None and allow_none:
        return
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{name} must be an integer >= 1"
                         f"{' or null' if allow_none else ''}, "
                         f"got {value!r}")


def check_modes(name: str, value, limit: int, allow_none: bool = False):
    """``value`` is an integer in 1..limit (or null with ``allow_none``)."""
    check_count(name, value, allow_none)
    if value is not None and value > limit:
        raise ValueError(f"{name} must be at most {limit} (more assumed "
                         "modes than that are outside what an "
                         "Euler-Bernoulli link describes), got "
                         f"{value!r:.20}")


def check_choice(name: str, value, choices) -> None:
    """``value`` is one of ``choices``."""
    if value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(choices)}, "
                         f"got {value!r}")


def check_vector(name: str, values, n: int, positive: bool = False,
                 nonnegative: bool = False) -> None:
    """``values`` has one finite entry per joint (``n``)."""
    if len(values) != n:
        raise ValueError(
            f"{name} must have {n} entries (one per joint), got {len(values)}"
        )
    for v in values:
        if not math.isfinite(v):
            raise ValueError(f"{name} entries must be finite, got {values}")
        if positive and v <= 0.0:
            raise ValueError(f"{name} entries must be > 0, got {values}")
        if nonnegative and v < 0.0:
            raise ValueError(f"{name} entries must be >= 0, got {values}")


def per_joint(*values: float):
    """A dataclass field defaulting to the per-joint list ``values`` (the
    two-joint defaults; an arm with n joints takes the first n)."""
    import dataclasses

    return dataclasses.field(default_factory=lambda: list(values),
                             metadata={"per_joint": True})


def check_damping_counts(prefix: str, params, n_modes: int) -> None:
    """Each beam of ``params`` has no damping ratio, one for every mode,
    or one per mode of its ``n_modes``."""
    for field in dataclasses.fields(params):
        ratios = getattr(getattr(params, field.name), "damping_ratios", None)
        if ratios is not None and len(ratios) not in (0, 1, n_modes):
            raise ValueError(
                f"{prefix}.{field.name}.damping_ratios has {len(ratios)} "
                f"ratios: give one for every mode or one per mode "
                f"(n_modes = {n_modes})")

"""Checks of the parameter dataclasses' fields, each raising a
ValueError that names the class, the field and what is allowed."""

import math


def _check_finite(obj: object, name: str) -> float:
    value = getattr(obj, name)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(
            f"{type(obj).__name__}.{name} must be a number, got {value!r}"
        )
    if not math.isfinite(value):
        raise ValueError(
            f"{type(obj).__name__}.{name} must be finite, got {value!r}"
        )
    return float(value)


def check_positive(obj: object, *names: str) -> None:
    """Raise ValueError unless each named field is a finite number > 0."""
    for name in names:
        if _check_finite(obj, name) <= 0.0:
            raise ValueError(
                f"{type(obj).__name__}.{name} must be > 0, "
                f"got {getattr(obj, name)!r}"
            )


def check_nonnegative(obj: object, *names: str) -> None:
    """Raise ValueError unless each named field is a finite number >= 0."""
    for name in names:
        if _check_finite(obj, name) < 0.0:
            raise ValueError(
                f"{type(obj).__name__}.{name} must be >= 0, "
                f"got {getattr(obj, name)!r}"
            )


def check_armature(obj: object, n: int) -> None:
    """``obj.armature``: none, or one reflected inertia >= 0 per joint."""
    values = obj.armature
    if len(values) not in (0, n) or any(
            isinstance(a, bool) or not isinstance(a, (int, float))
            or not (math.isfinite(a) and a >= 0.0) for a in values):
        raise ValueError(f"{type(obj).__name__}.armature must be [] or "
                         f"{n} values >= 0 [kg m^2], got {values!r:.60}")

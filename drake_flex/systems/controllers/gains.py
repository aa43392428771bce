"""Gain handling shared by the controllers."""

from __future__ import annotations

from collections.abc import Sequence
import math

import numpy as np


def as_gain_vector(
    value: float | Sequence[float], n: int, name: str
) -> np.ndarray:
    """A scalar or a length-n sequence as a float vector of size n.

    Raises ValueError naming ``name`` for a wrong length or a non-finite or
    negative entry.
    """
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.shape == (1,):
        arr = np.full(n, arr[0])
    if arr.shape != (n,):
        raise ValueError(
            f"{name} must be a scalar or a sequence of {n} values, "
            f"got {list(np.atleast_1d(value))}"
        )
    if not all(math.isfinite(x) and x >= 0.0 for x in arr):
        raise ValueError(
            f"{name} must be finite and >= 0, got {arr.tolist()}"
        )
    return arr


def infer_size(*values, default: int) -> int:
    """The joint count implied by the first sequence among ``values``."""
    for value in values:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
        if arr.size > 1:
            return int(arr.size)
    return default

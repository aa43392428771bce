"""The steps of a run under Drake's integrator (drake_flex.compiled.backends):
``StepLog`` keeps them, ``hermite`` interpolates them."""

from __future__ import annotations

import numpy as np


class StepLog:
    """The (t, x) of every step, in numpy blocks: 8 (n + 1) bytes a step
    (Drake's dense output keeps a cubic polynomial per step and entry)."""

    def __init__(self, n: int, block: int = 4096) -> None:
        self._n, self._block = n, block
        self._t: list[np.ndarray] = []
        self._x: list[np.ndarray] = []
        self._k = block  # entries used in the last block

    def add(self, t: float, x: np.ndarray) -> None:
        if self._k == self._block:
            self._t.append(np.empty(self._block))
            self._x.append(np.empty((self._block, self._n)))
            self._k = 0
        self._t[-1][self._k] = t
        self._x[-1][self._k] = x
        self._k += 1

    def __len__(self) -> int:
        """The steps kept so far."""
        return max(len(self._t) - 1, 0) * self._block + \
            (self._k if self._t else 0)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """(times[k], states[k, n]) of the steps so far."""
        if not self._t:
            return np.empty(0), np.empty((0, self._n))
        cut = len(self._t) - 1
        t = np.concatenate(self._t[:cut] + [self._t[-1][:self._k]])
        x = np.concatenate(self._x[:cut] + [self._x[-1][:self._k]])
        return t, x


def hermite(knots: np.ndarray, states: np.ndarray, rhs_at,
            times: np.ndarray) -> np.ndarray:
    """states[k, n] at ``times`` by the cubic Hermite interpolant through
    the integrator's step ends ``knots`` (with x' = rhs_at(knots, states)),
    the scheme of Drake's HermitianDenseOutput."""
    knots, keep = np.unique(knots[::-1], return_index=True)  # last wins
    states = np.ascontiguousarray(states[::-1][keep])
    slopes = rhs_at(knots, states)
    i = np.clip(np.searchsorted(knots, times, side="right") - 1, 0,
                max(knots.size - 2, 0))
    if knots.size == 1:
        return np.repeat(states, times.size, axis=0)
    h = (knots[i + 1] - knots[i])[:, None]
    s = (times - knots[i])[:, None] / h
    return ((2 * s**3 - 3 * s**2 + 1) * states[i]
            + (s**3 - 2 * s**2 + s) * h * slopes[i]
            + (-2 * s**3 + 3 * s**2) * states[i + 1]
            + (s**3 - s**2) * h * slopes[i + 1])

"""Fit a scenario's parameters to a recorded log.

The arm of ``scenario`` with its actuators is replayed from the record's
command (drake_flex.identify.replays: by default the nonlinear arm,
compiled; or its linearisation at rest) and compared at the record's
samples with the measured hub angle theta and the gauge's deflection
angle alpha. scipy's ``least_squares`` fits the named scenario keys to
the measured signals over the training window: residuals per signal
divided by the signal's spread there and multiplied by its weight, each
parameter as the logarithm of its ratio to its start (so parameters of
any scale, kept positive; a key of SIGNED by steps instead). Standard
errors come from the Jacobian at the optimum: cov = s^2 (J^T J)^-1 with
s^2 the residuals' variance. A trial whose replay leaves the finite
numbers (a parameter far enough out that the arm diverges) scores
UNSTABLE per sample, so the solver steps back.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_flex.analysis.replay_fit import fit_percent
from drake_flex.base.tables import Table
from drake_flex.identify.replays import (
    REPLAYS,
    clamped_modes,
    motion_replay,
    open_loop_arm,
    replay,
)
from drake_flex.scenario.overrides import apply

# the signals a fit can compare: the first joint's angle, the first
# flexible link's deflection as its root gauge reads it
SIGNALS = ("theta", "alpha")
# keys of any sign, fitted by steps (the others by their logarithm)
SIGNED = ("input.offset",)
# a residual per sample of a replay that is not finite (module doc)
UNSTABLE = 1e3


@dataclasses.dataclass
class FitResult:
    """What ``identify`` found (module doc)."""

    parameters: dict
    standard_errors: dict
    fit_percent: dict  # {"train": {signal: %}, "validate": {...}}
    converged: bool
    message: str
    scenario: object  # the scenario with the fitted values
    replay: str = "nonlinear"  # the replay fitted (REPLAYS)
    replays: int = 0  # how many replays the fit ran

    def summary(self) -> dict:
        return {"parameters": self.parameters,
                "standard_errors": self.standard_errors,
                "fit_percent": self.fit_percent,
                "converged": self.converged, "message": self.message,
                "replay": self.replay, "replays": self.replays}


def _window(t: np.ndarray, window) -> np.ndarray:
    inside = (t >= window[0]) & (t <= window[1])
    if inside.sum() < 10:
        raise ValueError(f"the window {window[0]:g}..{window[1]:g} s holds "
                         f"fewer than 10 of the record's samples")
    return inside


def identify(scenario, table: Table, measured: dict, keys: list[str],
             train, validate, weights: dict | None = None,
             max_evaluations: int = 200,
             how: str = "nonlinear") -> FitResult:
    """Fit ``keys`` (dotted scenario keys of positive numbers, each a
    scalar or a one-entry list) so that the replay of ``scenario``'s
    ``input.column`` from ``table`` matches ``measured`` ({signal of
    SIGNALS: column of ``table``}) over ``train`` (t0, t1); the fits over
    both windows, replayed ``how`` (REPLAYS). A fit that does not
    converge says so and keeps its best point."""
    from scipy.optimize import least_squares

    t = table.time - table.time[0]
    command = table.signals(scenario.input.column)
    weights = weights or {}
    inside = _window(t, train)
    spread = {s: np.std(table.columns[c][inside]) or 1.0
              for s, c in measured.items()}
    start = {k: _scalar(scenario, k) for k in keys}
    # a signed key moves by steps of 1% of the command's spread
    unit = 0.01 * (float(np.std(command[:, inside])) or 1.0)

    def value(k, v):
        return start[k] + unit * v if k in SIGNED else start[k] * np.exp(v)

    def with_values(x):
        values = {k: float(value(k, v)) for k, v in zip(keys, x,
                                                         strict=True)}
        return apply(scenario, {k: _as_key_value(scenario, k, v)
                                for k, v in values.items()}), values

    count = [0]

    def residuals(x):
        count[0] += 1
        trial, _ = with_values(x)
        model = replay(trial, t, command, how)
        r = np.concatenate([
            weights.get(s, 1.0) * (model[s][inside]
                                   - table.columns[c][inside]) / spread[s]
            for s, c in measured.items()])
        return np.clip(np.nan_to_num(r, nan=UNSTABLE), -UNSTABLE, UNSTABLE)

    _check_sensitive(keys, residuals)
    found = least_squares(residuals, np.zeros(len(keys)), method="trf",
                          diff_step=1e-4, max_nfev=max_evaluations,
                          x_scale=1.0)
    best, values = with_values(found.x)
    J, r = found.jac, found.fun
    dof = max(r.size - len(keys), 1)
    try:
        cov = np.linalg.inv(J.T @ J) * float(r @ r) / dof
        se_log = np.sqrt(np.maximum(np.diag(cov), 0.0))
    except np.linalg.LinAlgError:
        se_log = np.full(len(keys), np.inf)
    errors = {k: (unit if k in SIGNED else values[k]) * float(s)
              for k, s in zip(keys, se_log, strict=True)}
    model = replay(best, t, command, how)
    fits = {}
    for name, window in (("train", train), ("validate", validate)):
        w = _window(t, window)
        fits[name] = {s: fit_percent(table.columns[c][w], model[s][w])
                      for s, c in measured.items()}
    return FitResult(values, errors, fits, bool(found.status > 0),
                     str(found.message), best, how, count[0] + 1)


def _check_sensitive(keys, residuals) -> None:
    """ValueError naming a key the fitted signals do not depend on (a
    motor's key where the joints' motion is prescribed): its column of
    the Jacobian would be zero and the fit singular."""
    base = residuals(np.zeros(len(keys)))
    for i, key in enumerate(keys):
        step = np.zeros(len(keys))
        step[i] = 0.01
        if np.array_equal(residuals(step), base):
            raise ValueError(f"{key[:60]}: the fitted signals do not "
                             "depend on it (with this input)")


def _at(scenario, key: str):
    obj = scenario
    for part in key.split("."):
        if not hasattr(obj, part) or part.startswith("_"):
            raise ValueError(f"{key[:60]}: no such scenario key")
        obj = getattr(obj, part)
    return obj


def _scalar(scenario, key: str) -> float:
    """The number at ``key`` (a one-entry list read as its entry; an
    empty offset as 0)."""
    obj = _at(scenario, key)
    if key in SIGNED:
        return float(obj[0]) if obj else 0.0
    value = obj[0] if isinstance(obj, list) else obj
    if not isinstance(value, (int, float)) or isinstance(value, bool) \
            or not value > 0:
        raise ValueError(f"{key}: a fitted key must hold a positive "
                         f"number, got {value!r:.40}")
    return float(value)


def _as_key_value(scenario, key: str, value: float):
    obj = _at(scenario, key)
    return [value] if isinstance(obj, list) else value


__all__ = ["REPLAYS", "SIGNALS", "SIGNED", "FitResult", "clamped_modes",
           "identify", "motion_replay", "open_loop_arm", "replay"]

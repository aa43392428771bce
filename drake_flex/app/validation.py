"""The rotary flexible link checked against its measured record: what
``scripts/validation_report.py`` computes (``study``) and writes
(docs/validation.md, drake_flex.app.validation_text; its figure).

For each split of the record (identified on one half, predicted on the
other, both ways) and each input:
- the measured servo angle as the hub's prescribed motion (scenario
  rotflex_motion): the link's Young's modulus and damping fitted to the
  deflection alpha; the identified first clamped mode;
- the recorded voltage (scenario rotflex_replay): the arm kind's
  identifiable keys and the voltage's constant offset (``input.offset``:
  open loop the hub integrates any bias, the drift of theta) fitted to
  theta and alpha; and, the link held at the motion's fit, the servo's
  friction, offset, rotor inertia and efficiency;
beside the linear model published with the record, replayed from the
same input over the same windows, as published and with its own offset
fitted on the same training half, and beside the first mode estimated
from the data alone (drake_flex.analysis.modal_estimate).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_flex.analysis.modal_estimate import ModeEstimate, first_mode
from drake_flex.analysis.replay_fit import fit_percent, linear_replay
from drake_flex.base.tables import Table, load_table
from drake_flex.identify import FitResult, clamped_modes, identify, replay
from drake_flex.models.rotflex import (
    PUBLISHED_A,
    PUBLISHED_B,
    published_motion_model,
)
from drake_flex.scenario.catalog import load_named
from drake_flex.scenario.overrides import apply
from drake_flex.systems.recorded import motion_at_samples

COLUMNS = {"theta": "theta_rad", "alpha": "alpha_rad",
           "voltage": "voltage_V"}
HALVES = {"first": (0.0, 2.5), "second": (2.5, 5.0)}
BEAM_KEYS = ["rotflex.beam.youngs_modulus", "rotflex.beam.damping_ratios"]


@dataclasses.dataclass
class Split:
    """One split: identified on ``train``, predicted on ``validate``."""

    train: tuple
    validate: tuple
    motion: FitResult  # from the servo angle (alpha only)
    modes: list  # the identified first clamped modes (Hz, zeta)
    voltage: FitResult  # from the voltage, its offset fitted
    servo: FitResult  # from the voltage, the link from ``motion``
    published_offset: float  # V, the published model's, fitted on train
    fits: dict  # {input: {model: {window: {signal: fit}}}}
    residual: dict  # of alpha from the motion (``residual``)


@dataclasses.dataclass
class Study:
    """What the report shows (module doc)."""

    table: Table
    data_mode: ModeEstimate
    splits: list
    curves: dict  # the first split's signals for the figure


def record() -> Table:
    """The shipped record with the columns the study reads."""
    scenario = load_named("rotflex_replay")
    return load_table(scenario.input.path(), list(COLUMNS.values()),
                      scenario.input.time_column)


def published_voltage(t: np.ndarray, table: Table,
                      offset: float = 0.0) -> dict:
    """{theta, alpha} of the published model replayed from the voltage
    (plus ``offset``)."""
    volts = table.columns[COLUMNS["voltage"]] + offset
    y = linear_replay(PUBLISHED_A, PUBLISHED_B, np.eye(4)[:2], t, volts)
    return {"theta": y[0], "alpha": y[1]}


def published_motion(t: np.ndarray, table: Table) -> dict:
    """{alpha} of the published model with its hub on the measured servo
    angle (the cubic spline a run plays)."""
    theta = table.columns[COLUMNS["theta"]]
    u = motion_at_samples(t, theta[None, :])[1:]  # [theta', theta'']
    A, B = published_motion_model()
    return {"alpha": linear_replay(A, B, [[1.0, 0.0]], t, u,
                                   hold="foh")[0]}


def _fits(t, table, signals: dict, windows: dict) -> dict:
    out = {}
    for name, (t0, t1) in windows.items():
        inside = (t >= t0) & (t <= t1)
        out[name] = {s: fit_percent(table.columns[COLUMNS[s]][inside],
                                    v[inside]) for s, v in signals.items()}
    return out


def split(table: Table, train, validate) -> Split:
    """Identify on ``train``, predict ``validate`` (module doc)."""
    t = table.time - table.time[0]
    windows = {"train": train, "validate": validate}
    theta = table.signals([COLUMNS["theta"]])
    volts = table.signals([COLUMNS["voltage"]])
    motion = identify(load_named("rotflex_motion"), table,
                      {"alpha": COLUMNS["alpha"]}, BEAM_KEYS, train,
                      validate)
    base = load_named("rotflex_replay")
    from drake_flex import kinds

    keys = [*kinds.plants()[base.plant].identifiable, "input.offset"]
    voltage = identify(base, table, {s: COLUMNS[s] for s in
                                     ("theta", "alpha")}, keys, train,
                       validate)
    servo_keys = [k for k in keys if not k.startswith("rotflex.beam.")]
    servo = identify(apply(base, motion.parameters), table, {
        s: COLUMNS[s] for s in ("theta", "alpha")},
        [*servo_keys, "actuators.motor.rotor_inertia",
         "actuators.motor.efficiency"], train, validate)
    theirs_offset = published_offset(t, table, train)
    ours = {"motion": replay(motion.scenario, t, theta),
            "voltage": replay(voltage.scenario, t, volts),
            "servo": replay(servo.scenario, t, volts)}
    theirs = {"voltage": published_voltage(t, table),
              "motion": published_motion(t, table)}
    fits = {
        "motion": {"identified": _fits(t, table, {"alpha": ours["motion"][
            "alpha"]}, windows), "published": _fits(
                t, table, theirs["motion"], windows)},
        "voltage": {
            "identified": _fits(t, table, ours["voltage"], windows),
            "identified servo, the link from the motion": _fits(
                t, table, ours["servo"], windows),
            "published": _fits(t, table, theirs["voltage"], windows),
            "published, its offset fitted": _fits(t, table,
                published_voltage(t, table, theirs_offset), windows)},
    }
    result = Split(train, validate, motion, clamped_modes(motion.scenario),
                   voltage, servo, theirs_offset, fits,
                   residual(t, table.columns[COLUMNS["alpha"]] -
                            ours["motion"]["alpha"]))
    result.curves = {"t": t, "ours": ours, "theirs": theirs}
    return result


def residual(t: np.ndarray, r: np.ndarray, split_hz: float = 10.0) -> dict:
    """Where a residual's energy is: its RMS below and above ``split_hz``
    and the frequency [Hz] of its largest component above (a Hann-
    windowed spectrum)."""
    f = np.fft.rfftfreq(t.size, float(t[1] - t[0]))
    R = np.fft.rfft(r * np.hanning(t.size))
    low = np.fft.irfft(np.where(f < split_hz, np.fft.rfft(r), 0.0), t.size)
    high = f >= split_hz
    return {"rms": float(np.std(r)), "rms_low": float(np.std(low)),
            "rms_high": float(np.std(r - low)),
            "peak_high_hz": float(f[high][np.argmax(np.abs(R[high]))])}


def published_offset(t: np.ndarray, table: Table, window) -> float:
    """The voltage offset c that fits the published model best over
    ``window`` (theta and alpha, each over its spread, as identify
    weighs them): its replay is linear in the voltage, so y(V + c) =
    y(V) + c y(1) and c is a linear least squares."""
    inside = (t >= window[0]) & (t <= window[1])
    base = published_voltage(t, table)
    ones = Table(table.time, {**table.columns,
                              COLUMNS["voltage"]: np.ones_like(t)})
    unit = published_voltage(t, ones)
    rows, rhs = [], []
    for s in ("theta", "alpha"):
        measured = table.columns[COLUMNS[s]][inside]
        spread = np.std(measured) or 1.0
        rows.append(unit[s][inside] / spread)
        rhs.append((measured - base[s][inside]) / spread)
    A, b = np.concatenate(rows), np.concatenate(rhs)
    return float(A @ b / (A @ A))


def study() -> Study:
    """Every split of the module doc, and the data-only mode."""
    table = record()
    t = table.time - table.time[0]
    data_mode = first_mode(t, table.columns[COLUMNS["theta"]],
                           table.columns[COLUMNS["alpha"]])
    splits = [split(table, HALVES["first"], HALVES["second"]),
              split(table, HALVES["second"], HALVES["first"])]
    return Study(table, data_mode, splits, splits[0].curves)


__all__ = ["BEAM_KEYS", "COLUMNS", "HALVES", "Split", "Study",
           "published_motion", "published_offset", "published_voltage",
           "record", "residual", "split", "study"]

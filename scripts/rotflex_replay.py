#!/usr/bin/env python3
"""The rotary flexible link's model against its measured record: the
shipped scenario rotflex_replay (the recorded voltage played open loop
into the servo's voltage drive, on the published figures, in Drake's
Simulator), the same arm as drake_flex.identify replays it (nonlinear and
compiled, and linearised at rest), and the published linear model of the
device replayed from the same voltage;
the fit of the servo angle theta and of the deflection alpha (as the
root gauge reads it, and as the tip's angle w(l) / l) over the whole
record and each half.

    python scripts/rotflex_replay.py [--set KEY=VALUE ...]

``--set``: scenario overrides on rotflex_replay (e.g. n_modes=1,
rotflex.beam.damping_ratios=[0.01]).
"""

import argparse
import sys

import numpy as np

from drake_flex.analysis.replay_fit import (
    arm_signals,
    linear_replay,
    window_fits,
)
from drake_flex.base import interrupts
from drake_flex.base.tables import load_table
from drake_flex.identify import replay
from drake_flex.models.rotflex import PUBLISHED_A, PUBLISHED_B
from drake_flex.run import run
from drake_flex.scenario.catalog import load_named
from drake_flex.scenario.overrides import apply
from drake_flex.scenario.yaml_text import parse

NAME = "rotflex_replay.py"

WINDOWS = {"whole": (0.0, 5.0), "first half": (0.0, 2.5),
           "second half": (2.5, 5.0)}


@interrupts.entry_point(NAME)
def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--set", action="append", default=[],
                   metavar="KEY=VALUE")
    args = p.parse_args(argv)
    try:
        overrides = {}
        for item in args.set:
            key, sep, text = item.partition("=")
            if not sep or not key.strip():
                raise ValueError(f"--set takes KEY=VALUE, got {item[:60]!r}")
            overrides[key.strip()] = parse(text.strip())
        scenario = apply(load_named("rotflex_replay"), overrides)
        record = scenario.input
        table = load_table(record.path(), ["theta_rad", "alpha_rad",
                                           record.column[0]],
                           record.time_column)
    except ValueError as err:
        print(f"{NAME}: error: {str(err).splitlines()[0]}", file=sys.stderr)
        return 2
    t = table.time
    measured = {"theta": table.columns["theta_rad"],
                "alpha (gauge)": table.columns["alpha_rad"],
                "alpha (tip)": table.columns["alpha_rad"]}
    result = run(scenario)
    ours = arm_signals(result, t)
    theirs_xy = linear_replay(PUBLISHED_A, PUBLISHED_B, np.eye(4)[:2], t,
                              table.columns[record.column[0]])
    theirs = {"theta": theirs_xy[0], "alpha (gauge)": theirs_xy[1],
              "alpha (tip)": theirs_xy[1]}
    replays = {how: replay(result.scenario, t - t[0],
                           table.signals(record.column), how)
               for how in ("nonlinear", "linear")}
    gauge_only = {k: measured[k] for k in ("theta", "alpha (gauge)")}
    fits = {"rotflex_replay": window_fits(t, measured, ours, WINDOWS),
            **{f"{how} (identify)": window_fits(
                t, gauge_only, {"theta": r["theta"],
                                "alpha (gauge)": r["alpha"]}, WINDOWS)
               for how, r in replays.items()},
            "published linear model": window_fits(t, measured, theirs,
                                                  WINDOWS)}
    print(f"fit [%] against the record ({t.size} samples, "
          f"{result.scenario.n_modes} modes)")
    print(f"{'model':24} {'window':12} " + " ".join(
        f"{k:>14}" for k in measured))
    for who, per_window in fits.items():
        for window, per_signal in per_window.items():
            print(f"{who:24} {window:12} " + " ".join(
                f"{per_signal[k]:14.1f}" if k in per_signal else
                f"{'-':>14}" for k in measured))
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Identification of known parameters, both replays side by side.

    python benchmarks/bench_identify.py [--noise 2e-4]

A log made by the package from known parameters (the scenario run in
Drake's Simulator on the nonlinear arm, the record's input played as the
run plays it), with the gauge's noise added (and, from the voltage, a
4096-count encoder on theta), fitted from the shipped figures by
drake_flex.identify with each replay (drake_flex.identify.replays): the
relative error of each fitted value, its distance in standard errors,
the fit's wall time and its number of replays, and the wall time of one
replay (after a first, which builds the compiled replay's function).
Two routes: the recorded voltage (scenario rotflex_replay: EI 10%
stiffer, 1.2% damping, 0.025 N m s/rad of friction; theta and alpha
fitted, train 0-2.5 s) and the recorded servo angle as prescribed hub
motion (rotflex_motion: EI and damping; alpha fitted).
"""

import argparse
import sys
import time

import numpy as np

from drake_flex.analysis.replay_fit import arm_signals
from drake_flex.base import interrupts
from drake_flex.base.tables import Table, load_table
from drake_flex.identify import identify, replay
from drake_flex.models.sensing import encoder_resolution, quantise
from drake_flex.run import run
from drake_flex.scenario.catalog import load_named
from drake_flex.scenario.overrides import apply

E = "rotflex.beam.youngs_modulus"
ZETA = "rotflex.beam.damping_ratios"
FRICTION = "actuators.motor.viscous_friction"
ROUTES = {  # scenario: (its input column, the truth's keys, fitted signals)
    "rotflex_replay": ("voltage_V", (E, ZETA, FRICTION), ("theta", "alpha")),
    "rotflex_motion": ("theta_rad", (E, ZETA), ("alpha",)),
}


def route(name: str, noise: float) -> None:
    column, keys, signals = ROUTES[name]
    scenario = load_named(name)
    E0 = scenario.plant_params().beam.youngs_modulus
    truth = {E: 1.1 * E0, ZETA: [0.012], FRICTION: 0.025}
    truth = {k: truth[k] for k in keys}
    record = load_table(scenario.input.path(), [column], "t_s")
    start = time.perf_counter()
    made = arm_signals(run(apply(scenario, truth)), record.time)
    made_in = time.perf_counter() - start
    rng = np.random.default_rng(7)
    log = Table(record.time, {
        column: record.columns[column],
        "theta": quantise(made["theta"], encoder_resolution(4096)),
        "alpha": made["alpha (gauge)"]
        + noise * rng.standard_normal(record.time.size)})
    print(f"\n{name}: the log from Drake's Simulator in {made_in:.1f} s; "
          f"fitted {', '.join(signals)} on 0-2.5 s")
    print(f"{'replay':10} {'key':34} {'error [%]':>10} {'in SE':>7} "
          f"{'fit [s]':>8} {'replays':>8} {'one [ms]':>9}")
    t = record.time - record.time[0]
    for how in ("nonlinear", "linear"):
        replay(scenario, t, record.signals([column]), how)  # built once
        start = time.perf_counter()
        replay(scenario, t, record.signals([column]), how)
        one = time.perf_counter() - start
        start = time.perf_counter()
        found = identify(scenario, log, {s: s for s in signals},
                         list(keys), (0.0, 2.5), (2.5, 5.0), how=how)
        took = time.perf_counter() - start
        for key in keys:
            true = truth[key][0] if isinstance(truth[key], list) \
                else truth[key]
            value = found.parameters[key]
            print(f"{how:10} {key:34} {100 * (value / true - 1):10.3f} "
                  f"{(value - true) / found.standard_errors[key]:7.1f} "
                  f"{took:8.1f} {found.replays:8d} {1e3 * one:9.0f}")


@interrupts.entry_point("bench_identify.py")
def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--noise", type=float, default=2e-4,
                   help="the gauge's noise [rad] (default 2e-4)")
    args = p.parse_args(argv)
    for name in ROUTES:
        route(name, args.noise)
    return 0


if __name__ == "__main__":
    sys.exit(main())

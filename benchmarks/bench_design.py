#!/usr/bin/env python3
"""The sampled design rule's margins: the return ratio by the Schur form
against a dense linear solve per frequency, side by side.

    python benchmarks/bench_design.py [--repeat N]

For each design below (the loop the rule accepts, on the beam refined to
12 modes per link at 0.5% damping), prints the loop's size, the time of
the margins at every actuator input by each method (best of
``--repeat``), their ratio, the largest difference of L_j(e^(j omega h))
relative to max(1, |L_j|) where |L_j| < 1e3, and the largest difference
of the margins (dB, deg, peak sensitivity); then the wall time of the
run's diagram, the design included, with the rule's margins by each
method (best of ``--repeat`` too, after an untimed first build).
"""

import argparse
import sys
import time

import numpy as np

from drake_flex.base import interrupts
from drake_flex.scenario import load_scenario
from drake_flex.scenario.catalog import load_named
from drake_flex.scenario.overrides import apply
from drake_flex.systems.controllers import design_margins as dm
from drake_flex.systems.controllers.design_sampled import (
    sampled_loop,
    with_damping,
)

CASES = [  # (label, scenario, overrides)
    ("main, 1 kHz", "main", {"control.sample_period": 0.001}),
    ("main, 500 Hz, delay", "main", {"control.sample_period": 0.002,
                                     "control.delay_periods": 1}),
    ("flex1, 1 kHz", None, {"control.sample_period": 0.001}),
    ("flex2 geared, 1 kHz", "flex2_geared_1khz", {}),
]
# |L_j| below which the two are compared: the margins' region (an open
# joint's double pole makes |L_j| ~ 1 / (omega h)^2 below it, where
# either method's forward error is that of a near-singular system)
GAIN_TOP = 1e3
FLEX1 = "plant: flex1\ncontroller: dynamic\nduration: 1.0\n"


def best_of(repeat: int, fn):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - start)
    return min(times), value


def measure(s, repeat: int) -> str:
    """One row of the table for the scenario ``s``."""
    from drake_flex.diagram import build_diagram
    from drake_flex.systems.controllers.design import refined

    whole_schur, built = best_of(repeat, lambda: build_diagram(s))
    schur_ratio = dm.return_ratio
    dm.return_ratio = dm.solved_return_ratio  # the rule on the solves
    try:
        whole_solve, _ = best_of(repeat, lambda: build_diagram(s))
    finally:
        dm.return_ratio = schur_ratio
    law = built.controller
    found = law.design.sampled
    loop = sampled_loop(law.design,
                        with_damping(refined(law.model), found.damping_floor),
                        found.period, found.delay_periods,
                        acceleration=law.acceleration)
    omega = dm.frequency_grid(loop)
    inputs = range(loop.H.shape[0])
    t_schur, schur = best_of(repeat, lambda: [
        dm.return_ratio(loop, j, omega) for j in inputs])
    t_solve, solved = best_of(repeat, lambda: [
        dm.solved_return_ratio(loop, j, omega) for j in inputs])
    diff = max(float(np.max((np.abs(a - b) / np.maximum(1.0, np.abs(b)))
                            [np.abs(b) < GAIN_TOP]))
               for a, b in zip(schur, solved, strict=True))
    rows = [[dm.channel_margins(L) for L in ratios]
            for ratios in (schur, solved)]
    margin_diff = float(np.max(np.abs(np.subtract(*rows))))
    return (f"{loop.M.shape[0]:6d} {t_schur:8.4f}s {t_solve:8.4f}s "
            f"{t_solve / t_schur:6.1f} {diff:9.1e} {margin_diff:9.1e} "
            f"{whole_schur:7.2f}s {whole_solve:7.2f}s")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(f"{'design':24s} {'states':>6s} {'schur':>9s} {'solve':>9s} "
          f"{'ratio':>6s} {'L diff':>9s} {'margins':>9s} {'built':>8s} "
          f"{'(solve)':>8s}")
    from drake_flex.diagram import build_diagram

    scenarios = [apply(load_scenario(data=FLEX1) if name is None
                       else load_named(name), overrides)
                 for _, name, overrides in CASES]
    build_diagram(scenarios[0])  # untimed: the first build's imports
    for (label, _, _), s in zip(CASES, scenarios, strict=True):
        print(f"{label:24s} {measure(s, args.repeat)}")
    return 0


if __name__ == "__main__":
    with interrupts.handled():
        sys.exit(main())

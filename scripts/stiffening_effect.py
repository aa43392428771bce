#!/usr/bin/env python3
"""How much geometric stiffening changes the thesis's scenarios.

    python scripts/stiffening_effect.py [NAME ...]

Runs each shipped flex1 and flex2 scenario (or the NAMEd ones) with the
flexible link's ``beam.geometric_stiffening`` off (the thesis's model)
and on, and prints the largest relative change of its settling time,
final error and peak torque (those it has: a tracking run settles to no
step), and its peak joint speed. flex2_lqg runs on
the Python systems (its noise has no symbolic form), stiffened for many
minutes.
"""

import argparse
import copy
import sys

import numpy as np

from drake_flex.run import run
from drake_flex.scenario import load_scenario
from drake_flex.scenario.catalog import resolve, scenario_names

KEYS = ("settling_time", "final_error", "max_abs_torque")


def _defined(value) -> bool:
    return value is not None and all(
        v is not None for v in np.atleast_1d(np.asarray(value, object)))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", metavar="NAME",
                    help="scenarios to run (default: every flex1 and "
                    "flex2 scenario)")
    args = ap.parse_args()
    print(f"{'scenario':<24} {'law':<8} {'max relative change':>20} "
          f"{'peak joint speed [rad/s]':>25}")
    for name in args.names or scenario_names():
        scenario = load_scenario(filename=str(resolve(name)))
        if scenario.plant not in ("flex1", "flex2"):
            continue
        stiff = copy.deepcopy(scenario)
        getattr(stiff, scenario.plant).beam.geometric_stiffening = True
        plain, other = run(scenario), run(stiff)
        change = max(
            float(np.max(np.abs(np.subtract(other.metrics[k],
                                            plain.metrics[k]))
                         / np.maximum(np.abs(plain.metrics[k]), 1e-300)))
            for k in KEYS if _defined(plain.metrics.get(k)))
        model = plain.built.plant.model
        speed = float(np.max(np.abs(plain.signals["state"][1][
            model.n_q:model.n_q + model.n_u])))
        print(f"{name:<24} {scenario.law_label():<8} {change:>20.2e} "
              f"{speed:>25.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

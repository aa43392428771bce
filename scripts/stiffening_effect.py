#!/usr/bin/env python3
"""How much geometric stiffening changes the thesis's flex1 scenarios.

    python scripts/stiffening_effect.py

Runs each shipped flex1 scenario with ``flex1.beam.geometric_stiffening``
off (the thesis's model) and on, and prints the largest relative change
of its settling time, final error and peak torque, and its peak hub
speed. (flex2 refuses the option: see docs/models.md.)
"""

import copy
import sys

import numpy as np

from drake_flex.catalog import resolve, scenario_names
from drake_flex.run import run
from drake_flex.scenario import load_scenario

KEYS = ("settling_time", "final_error", "max_abs_torque")


def main() -> int:
    print(f"{'scenario':<24} {'law':<8} {'max relative change':>20} "
          f"{'peak hub speed [rad/s]':>23}")
    for name in scenario_names():
        scenario = load_scenario(filename=str(resolve(name)))
        if scenario.plant != "flex1":
            continue
        stiff = copy.deepcopy(scenario)
        stiff.flex1.beam.geometric_stiffening = True
        plain, other = run(scenario), run(stiff)
        change = max(
            float(np.max(np.abs(np.subtract(other.metrics[k],
                                            plain.metrics[k]))
                         / np.maximum(np.abs(plain.metrics[k]), 1e-300)))
            for k in KEYS)
        n_q = plain.built.plant.model.n_q
        speed = float(np.max(np.abs(plain.signals["state"][1][n_q])))
        print(f"{name:<24} {scenario.law_label():<8} {change:>20.2e} "
              f"{speed:>23.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

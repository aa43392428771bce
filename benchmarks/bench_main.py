#!/usr/bin/env python3
"""Wall time of whole runs: the main command's scenario (flex2 + dynamic,
K1 = 100, 10 s; also with the exact acceleration instead of the filter)
beside rigid2 + PD and flex2 + computed torque, in one run.

    python benchmarks/bench_main.py [--repeats 3]

Prints the median wall time of ``drake_flex.run.run`` (diagram build and
simulation; no file output) and the ratio to rigid2 + PD.
"""

import argparse
import statistics
import time

from drake_flex.run import run
from drake_flex.scenario import Scenario

CASES = {
    "rigid2 + pd": ("rigid2", "pd", {}),
    "flex2 + ct": ("flex2", "ct", {}),
    "flex2 + dynamic (main)": ("flex2", "dynamic", {}),
    "flex2 + dynamic, exact": ("flex2", "dynamic",
                               {"acceleration": "exact"}),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    base = None
    print(f"{'case':24} {'median wall [s]':>16} {'ratio':>6}")
    for name, (plant, ctrl, dynamic) in CASES.items():
        times = []
        for _ in range(args.repeats):
            scenario = Scenario.for_plant(plant, ctrl)
            for key, value in dynamic.items():
                setattr(scenario.dynamic, key, value)
            start = time.perf_counter()
            result = run(scenario)
            times.append(time.perf_counter() - start)
            assert result.metrics["stable"], name
        t = statistics.median(times)
        base = base or t
        print(f"{name:24} {t:16.2f} {t / base:6.2f}")


if __name__ == "__main__":
    main()

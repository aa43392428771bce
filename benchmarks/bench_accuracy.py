#!/usr/bin/env python3
"""The accuracy each backend delivers, against the accuracy asked for.

    python benchmarks/bench_accuracy.py [--loops flex2_dynamic,flex2_ct]

For each of bench.py's loops at its accuracy a (1e-6): the largest
difference over the whole run (every logged state, not only the last)
from a reference solution (native dopri5 at a = 1e-10), for native
dopri5 at a, for CVODES at rtol = atol = a (the casadi backend with its
TOLERANCE set to 1) and at a / 10 (its default), with each run's wall
time (one run after a warm-up) and CVODES's steps. The ratio column is
the error divided by a.
"""

import argparse
import copy
import time

import bench
import numpy as np

import drake_flex.compiled.backends.casadi as casadi_backend
from drake_flex.run import run


def _run(scenario, backend: str, accuracy: float, tolerance: float = 0.1):
    s = copy.deepcopy(scenario)
    s.fast_path_backend = backend
    s.simulator_config.accuracy = accuracy
    casadi_backend.TOLERANCE = tolerance
    try:
        run(copy.deepcopy(s))
        start = time.perf_counter()
        result = run(s)
        wall = time.perf_counter() - start
    finally:
        casadi_backend.TOLERANCE = 0.1
    return result, wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--loops", default=None,
                    help="comma-separated names of bench.py's loops")
    args = ap.parse_args()
    loops = bench.loops()
    names = args.loops.split(",") if args.loops else list(loops)
    print("| loop | integrator | rtol = atol | wall [s] | steps | "
          "largest state error | error / accuracy |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for name in names:
        scenario = loops[name]
        a = scenario.simulator_config.accuracy
        ref, _ = _run(scenario, "native", 1e-10)
        x_ref = ref.signals["state"][1]
        for label, backend, tolerance in (
                ("dopri5 (native)", "native", 0.1),
                ("CVODES (casadi)", "casadi", 1.0),
                ("CVODES (casadi, default)", "casadi", 0.1)):
            result, wall = _run(scenario, backend, a, tolerance)
            x = result.signals["state"][1]
            error = float(np.max(np.abs(x - x_ref)))
            tol = a if backend == "native" else tolerance * a
            steps = result.metrics["integrator"]["num_steps_taken"]
            print(f"| {name} | {label} | {tol:g} | {wall:.3f} | "
                  f"{steps:,} | {error:.2g} | {error / a:.2g} |",
                  flush=True)


if __name__ == "__main__":
    main()

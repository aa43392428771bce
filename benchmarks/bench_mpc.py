#!/usr/bin/env python3
"""The model-predictive law's solve times against its period.

    python benchmarks/bench_mpc.py [--quick]

Runs the shipped scenarios flex1_nmpc (two modes, 100 Hz) and flex2_nmpc
in Drake's Simulator and prints, per run, the wall-clock time of the
solves (mean, 99th percentile and worst, from the run's own log), the
period, the real-time factor (the period over the worst solve: at least 1
when every solve fitted in its period on this machine), the failed
quadratic programs, and what the run did (settling time, peak torque and
peak tip deflection against their bounds). On flex1 the horizon (10, 20,
40 samples), the Gauss-Newton iterations per sample (1, the real-time
iteration, against 3) and the quadratic-program solver (DAQP against
OSQP) are varied one at a time, and on flex2 the prediction on CasADi's
virtual machine instead of compiled (what a machine without a C compiler
runs), each with its ratio to the shipped
setting's mean solve, run side by side on the same machine.
"""

import argparse
import sys
import time

import numpy as np

from drake_flex.base import interrupts
from drake_flex.run import run
from drake_flex.scenario.catalog import load_named
from drake_flex.scenario.overrides import apply

VARIANTS = [  # (scenario, label, overrides)
    ("flex1_nmpc", "shipped", {}),
    ("flex1_nmpc", "horizon 10", {"nmpc.horizon": 10}),
    ("flex1_nmpc", "horizon 40", {"nmpc.horizon": 40}),
    ("flex1_nmpc", "3 iterations", {"nmpc.iterations": 3}),
    ("flex1_nmpc", "osqp", {"nmpc.qp_solver": "osqp"}),
    ("flex2_nmpc", "shipped", {}),
    ("flex2_nmpc", "no compiler", {"nmpc.compiled": False}),
]


def one(name: str, overrides: dict) -> dict:
    scenario = apply(load_named(name), overrides)
    start = time.perf_counter()
    result = run(scenario)
    wall = time.perf_counter() - start
    cfg, m = scenario.law_config(), result.metrics
    spent = result.signals["solve_time"][1][0]
    spent = spent[np.isfinite(spent)]
    return {"wall": wall, "mean": m["solve_time_mean"],
            "p99": float(np.percentile(spent, 99)),
            "worst": m["solve_time_worst"], "rtf": m["real_time_factor"],
            "period": scenario.control.sample_period or cfg.period,
            "failures": m["solve_failures"],
            "settling": max(m["settling_time"]),
            "torque": max(np.divide(m["max_abs_torque"], cfg.max_torque)),
            "deflection": m["max_tip_deflection"] / cfg.max_tip_deflection}


@interrupts.entry_point("bench_mpc.py")
def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true",
                   help="the shipped settings only")
    args = p.parse_args(argv)
    variants = [v for v in VARIANTS if not args.quick or v[1] == "shipped"]
    print(f"{'scenario':11} {'setting':13} {'mean':>6} {'p99':>6} "
          f"{'worst':>6} {'period':>6} {'RTF':>5} {'x mean':>6} "
          f"{'fail':>4} {'t_s':>5} {'tau/max':>7} {'w/max':>6} {'wall':>5}")
    print(f"{'':25} {'[ms]':>6} {'[ms]':>6} {'[ms]':>6} {'[ms]':>6} "
          f"{'':>5} {'':>6} {'':>4} {'[s]':>5} {'':>7} {'':>6} {'[s]':>5}")
    base = {}
    for name, label, overrides in variants:
        r = one(name, overrides)
        base.setdefault(name, r["mean"])
        print(f"{name:11} {label:13} {1e3 * r['mean']:6.2f} "
              f"{1e3 * r['p99']:6.2f} {1e3 * r['worst']:6.2f} "
              f"{1e3 * r['period']:6.1f} {r['rtf']:5.2f} "
              f"{r['mean'] / base[name]:6.2f} {r['failures']:4d} "
              f"{r['settling']:5.2f} {r['torque']:7.3f} "
              f"{r['deflection']:6.3f} {r['wall']:5.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Rounding against stiffness: why some loops cost millions of steps on
every integrator, and what the ``auto`` backend reads before a run
(drake_flex.backends.choice).

    python benchmarks/bench_rounding.py [--window 0.1]

For each loop: the choice's estimates at the start (dopri5's stability
bound in steps, the rounding index) and its pick; then, at the state the
loop reaches at half its run, the largest change of a derivative when one
state moves by one rounding step (nextafter), and CVODES's steps over a
``--window`` of simulated time at accuracy 1e-4, 1e-6 and 1e-8. A smooth
loop's step count grows by about 100^(1/(q+1)) per 100x tighter accuracy
(q <= 5, the method's order); a loop whose derivatives carry rounding
grows by about 100x: its steps follow the rounding, not the dynamics.
"""

import argparse
import copy

import bench
import numpy as np

from drake_flex.backends import compile_loop
from drake_flex.backends.choice import estimate, prefer_casadi
from drake_flex.diagram import build_diagram
from drake_flex.run import initialize
from drake_flex.scenario import Scenario
from drake_flex.simulate import log_times


def loops() -> dict[str, Scenario]:
    """bench.py's flex2 + dynamic loops with the thesis's filter at three
    gains (its pinned design: K0 = B(0)^-1, mu = 0.01, filter_mu = mu /
    (2 sqrt(K1))), and the design rule's default (the law integrated
    once, no filter) at the highest, two modes each."""
    pinned = bench.loops()
    out = {f"thesis filter, K1 = {k}": pinned[name] for k, name in (
        ("100", "flex2_dynamic"), ("1000", "flex2_dynamic_K1_1000"),
        ("1e4", "flex2_dynamic_K1_10000"))}
    s = Scenario.for_plant("flex2", "dynamic")
    s.n_modes = 2
    s.dynamic.K1 = [1e4, 1e4]
    out["design rule (integrated), K1 = 1e4"] = s
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--window", type=float, default=0.1,
                    help="simulated time of each CVODES count [s]")
    args = ap.parse_args()
    print("| loop | dopri5 bound [steps] | rounding index | auto | "
          "max df per rounding step | CVODES steps at 1e-4 / 1e-6 / "
          "1e-8 |")
    print("| --- | --- | --- | --- | --- | --- |")
    for name, scenario in loops().items():
        built = build_diagram(scenario)
        context = built.diagram.CreateDefaultContext()
        initialize(built, scenario, context)
        x0 = context.get_continuous_state_vector().CopyToVector()
        loop = compile_loop(built.diagram, built.loggers, "casadi",
                            accuracy=scenario.simulator_config.accuracy)
        rhs = loop._rhs

        def f(t, x, rhs=rhs):
            return np.array(rhs(t, x)).ravel()

        accuracy = scenario.simulator_config.accuracy
        e = estimate(f, 0.0, x0, scenario.duration, accuracy)
        casadi, _ = prefer_casadi(f, 0.0, x0, scenario.duration, accuracy)
        # the state at half the run
        t_mid = scenario.duration / 2
        loop.prepare(log_times(t_mid, scenario.log_period),
                     np.full(x0.size, 1e9), [str(i) for i in range(x0.size)])
        loop.set_state(x0)
        loop.advance(t_mid)
        x = loop.kept()[1][-1]
        base = f(t_mid, x)
        change = 0.0
        for j in range(x.size):
            xj = copy.copy(x)
            xj[j] = np.nextafter(xj[j], np.inf)
            change = max(change, float(np.max(np.abs(f(t_mid, xj) - base))))
        counts = [loop.steps_over(x, t_mid, args.window, a)
                  for a in (1e-4, 1e-6, 1e-8)]
        print(f"| {name} | {e.steps:.2g} | {e.index:.2g} | "
              f"{'casadi' if casadi else 'native'} | {change:.2g} | "
              f"{counts[0]:,} / {counts[1]:,} / {counts[2]:,} |", flush=True)


if __name__ == "__main__":
    main()

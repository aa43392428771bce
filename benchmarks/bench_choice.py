#!/usr/bin/env python3
"""What the ``auto`` backend reads before a run, and whether it picks the
faster backend (drake_flex.compiled.backends.choice), over the configurations a
user will try: the thesis's filter at three gains, the design rule with
more modes, a heavier payload, gravity and a high gain, and the other
arms' dynamic loops.

    python benchmarks/bench_choice.py [--window 0.05] [--shipped]
        [--value-coordinates]

For each loop (10 s, accuracy 1e-6): the choice's estimates at the start
(dopri5's stability bound in steps, the rounding index) and its pick;
the wall time of a run on each backend (``run()``, the median of three
after a warm-up, one run past a second) and which was the faster; then,
at the state the loop reaches at half its run, the largest change of a
derivative when one state moves by one rounding step (nextafter), and
CVODES's steps over ``--window`` of simulated time at accuracy 1e-4, 1e-6
and 1e-8. A smooth loop's step count grows by about 100^(1/(q+1)) per
100x tighter accuracy (q <= 5, the method's order); a loop whose
derivatives carry rounding grows by about 100x: its steps follow the
rounding, not the dynamics. ``--shipped`` then does the same for every
scenario shipped in diagrams/ that compiles (the stability bound, the
pick and wall times only, one run each after a warm-up).
``--value-coordinates`` runs the loops with every state as the diagram
has it (no error coordinates, drake_flex.compiled.error_coordinates), timing the
compiled loop's run alone: the thesis filter's rounding at K1 = 1e4.
"""

import argparse
import copy
import statistics
import time

import bench
import numpy as np

from drake_flex.compiled.backends import compile_loop
from drake_flex.compiled.backends.choice import estimate_for, prefer_casadi
from drake_flex.diagram import build_diagram
from drake_flex.run import initial_state, python_systems_reason, run
from drake_flex.scenario import Scenario, load_scenario
from drake_flex.scenario.catalog import scenario_dir
from drake_flex.simulate import log_times


def loops() -> dict[str, Scenario]:
    """bench.py's flex2 + dynamic loops with the thesis's filter at three
    gains (its pinned design: K0 = B(0)^-1, mu = 0.01, filter_mu = mu /
    (2 sqrt(K1)), two modes), the design rule's flex2 loop (the law
    integrated once, the main command's) varied, and the other arms'."""
    pinned = bench.loops()
    out = {f"flex2, thesis filter, K1 = {k}": pinned[name] for k, name in (
        ("100", "flex2_dynamic"), ("1000", "flex2_dynamic_K1_1000"),
        ("1e4", "flex2_dynamic_K1_10000"))}

    def rule(label: str, plant: str = "flex2", **changes) -> None:
        s = Scenario.for_plant(plant, "dynamic")
        for path, value in changes.items():
            target = s
            *parents, last = path.split("__")
            for parent in parents:
                target = getattr(target, parent)
            setattr(target, last, value)
        out[label] = s

    rule("flex2, design rule (main command)")
    rule("flex2, design rule, 5 modes", n_modes=5)
    rule("flex2, design rule, payload 1 kg",
         flex2__beam__payload_mass=1.0)
    rule("flex2, design rule, gravity", flex2__gravity=9.81)
    rule("flex2, design rule, K1 = 1e4", n_modes=2,
         dynamic__K1=[1e4, 1e4])
    rule("flex2, design rule, K1 = 1e4, 5 modes", n_modes=5,
         dynamic__K1=[1e4, 1e4])
    rule("flex1, design rule", plant="flex1")
    rule("rigid2, design rule", plant="rigid2")
    rule("flexflex, design rule", plant="flexflex")
    return out


def wall(scenario: Scenario, backend: str) -> float:
    """The median wall time of run() on ``backend`` (module doc)."""
    s = copy.deepcopy(scenario)
    s.fast_path_backend, s.fast_path_integrator = backend, "auto"
    run(copy.deepcopy(s))
    times = []
    while len(times) < 3 and sum(times) < 1.0:
        start = time.perf_counter()
        run(copy.deepcopy(s))
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def wall_loop(scenario: Scenario, backend: str, errors: bool) -> float:
    """The median wall time of the compiled loop's run alone (trace,
    build, integrate, collect; as ``wall``, without run()'s metrics),
    its filter in error coordinates or as the diagram has it."""
    times = []
    while len(times) < 4 and sum(times[1:]) < 1.0:
        start = time.perf_counter()
        built = build_diagram(scenario)
        x0 = initial_state(built, scenario)
        loop = compile_loop(built.diagram, built.loggers, backend,
                            accuracy=scenario.simulator_config.accuracy,
                            errors=errors)
        grid = log_times(scenario.duration, scenario.log_period)
        loop.prepare(grid, np.full(x0.size, 1e9), [""] * x0.size)
        loop.set_state(x0)
        loop.advance(scenario.duration)
        loop.collect(grid)
        times.append(time.perf_counter() - start)
    return statistics.median(times[1:] or times)


def shipped() -> None:
    """auto's pick against both backends' times on the shipped scenarios
    that compile (module doc)."""
    print()
    print("| shipped scenario | dopri5 bound [steps] | auto | native [s] | "
          "casadi [s] | faster |")
    print("| --- | --- | --- | --- | --- | --- |")
    for path in sorted(scenario_dir().glob("*.yaml")):
        scenario = load_scenario(filename=str(path))
        if python_systems_reason(scenario) is not None:
            continue
        built = build_diagram(scenario)
        accuracy = scenario.simulator_config.accuracy
        e = estimate_for(compile_loop(built.diagram, built.loggers,
                                      "native", accuracy=accuracy),
                         initial_state(built, scenario), scenario.duration,
                         accuracy)
        s = copy.deepcopy(scenario)
        pick = run(s).metrics["backend"]
        times = {}
        for backend in ("native", "casadi"):
            s = copy.deepcopy(scenario)
            s.fast_path_backend = backend
            run(copy.deepcopy(s))
            start = time.perf_counter()
            run(s)
            times[backend] = time.perf_counter() - start
        faster = min(times, key=times.get)
        bound = f"{e.steps:.2g}" if e is not None else "-"
        print(f"| {path.stem} | {bound} | {pick} | {times['native']:.3f} | "
              f"{times['casadi']:.3f} | {faster} |", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--window", type=float, default=0.05,
                    help="simulated time of each CVODES count [s]")
    ap.add_argument("--shipped", action="store_true",
                    help="also every shipped scenario that compiles")
    ap.add_argument("--value-coordinates", action="store_true",
                    help="the loops without error coordinates (every "
                    "state as the diagram has it; times of the loop's "
                    "run alone): the thesis filter's rounding")
    args = ap.parse_args()
    errors = not args.value_coordinates
    print("| loop | dopri5 bound [steps] | rounding index | auto | "
          "native [s] | casadi [s] | faster | max df per rounding step | "
          "CVODES steps at 1e-4 / 1e-6 / 1e-8 |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, scenario in loops().items():
        built = build_diagram(scenario)
        x0 = initial_state(built, scenario)
        accuracy = scenario.simulator_config.accuracy
        loop = compile_loop(built.diagram, built.loggers, "casadi",
                            accuracy=accuracy, errors=errors)
        f = loop.derivatives  # of the loop's own state
        e = estimate_for(loop, x0, scenario.duration, accuracy)
        casadi, _ = prefer_casadi(e)
        if errors:
            native_s, casadi_s = (wall(scenario, b) for b in ("native",
                                                              "casadi"))
        else:
            native_s, casadi_s = (wall_loop(scenario, b, False)
                                  for b in ("native", "casadi"))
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
              f"{'casadi' if casadi else 'native'} | {native_s:.3f} | "
              f"{casadi_s:.3f} | "
              f"{'casadi' if casadi_s < native_s else 'native'} | "
              f"{change:.2g} | {counts[0]:,} / {counts[1]:,} / "
              f"{counts[2]:,} |", flush=True)
    if args.shipped:
        shipped()


if __name__ == "__main__":
    main()

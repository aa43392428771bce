#!/usr/bin/env python3
"""The learning environments' throughput, against Drake's Simulator.

    python benchmarks/bench_env.py [--steps 2000]

Per environment (drake_flex.envs: flex1 and flex2 as registered, and the
rotary link's voltage drive), the steps per second of a random policy
(episodes restarted at their time limit; a reset's wall time is in the
figure), beside the same arm stepped period by period by Drake's
Simulator (the plant with the torque fixed on its input for each period,
its default integrator at its default accuracy, AdvanceTo per step: what
an environment written on the Python systems would do), run side by side
on this machine, with their ratio.
"""

import argparse
import sys
import time

import gymnasium
import numpy as np
from pydrake.systems.analysis import Simulator

from drake_flex.base import interrupts
from drake_flex.diagram import make_plant
import drake_flex.envs  # noqa: F401  (registers the ids)
from drake_flex.envs.arm_env import ArmEnv

CASES = [("flex1", lambda: gymnasium.make("drake_flex/flex1-v0")),
         ("flex2", lambda: gymnasium.make("drake_flex/flex2-v0")),
         ("rotflex (voltage)", lambda: ArmEnv("rotflex"))]


def compiled(env, steps: int) -> float:
    env.reset(seed=0)
    env.action_space.seed(0)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def drake(env, steps: int) -> float:
    """The plant alone (no motors) stepped by the Simulator."""
    base = env.unwrapped
    plant = make_plant(base.scenario)
    sim = Simulator(plant)
    context = sim.get_mutable_context()
    port = plant.GetInputPort("actuation")
    rng = np.random.default_rng(0)
    limit = base.max_command if not base.voltage else np.ones(base.n)
    start = time.perf_counter()
    for k in range(steps):
        port.FixValue(context, rng.uniform(-1, 1, base.n) * limit)
        sim.AdvanceTo((k + 1) * base.h)
    return steps / (time.perf_counter() - start)


@interrupts.entry_point("bench_env.py")
def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=2000,
                   help="steps per figure (default 2000)")
    args = p.parse_args(argv)
    print(f"{'environment':18} {'period':>7} {'compiled':>9} "
          f"{'Simulator':>9} {'ratio':>6}")
    print(f"{'':18} {'[ms]':>7} {'[1/s]':>9} {'[1/s]':>9}")
    for name, make in CASES:
        env = make()
        fast = compiled(env, args.steps)
        slow = drake(env, max(50, args.steps // 10))
        print(f"{name:18} {1e3 * env.unwrapped.h:7.1f} {fast:9.0f} "
              f"{slow:9.0f} {fast / slow:6.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

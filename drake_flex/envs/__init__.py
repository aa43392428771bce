"""Gymnasium environments on the package's arms (drake_flex.envs.arm_env),
registered as ``drake_flex/<arm>-v0`` when this module is imported (and
by ``import drake_flex`` when Gymnasium is already imported)::

    import gymnasium
    import drake_flex.envs
    env = gymnasium.make("drake_flex/flex1-v0")
    env = gymnasium.make("drake_flex/flex2-v0", scenario="my_arm.yaml")

Each id starts from the arm's LQR scenario (its arm, modes, sensors and
duration) with the limits of SCENARIOS; ``scenario`` takes any other.
"""

from __future__ import annotations

# each id: the shipped scenario it starts from and its torque limits
# [N m] (about the peaks of the arm's LQR step: beyond them a random
# policy bends a light link past its model at once)
SCENARIOS = {"flex1": ("flex1_lqr", [10.0]),
             "flex2": ("flex2_lqr", [2.0, 1.0]),
             "flexflex": ("flexflex_pd", [1.0, 1.0]),
             "rigid2": ("table3-1", [50.0, 50.0])}


def register() -> None:
    """Register every id with Gymnasium (again: a no-op)."""
    import gymnasium

    for arm, (scenario, torque) in SCENARIOS.items():
        env_id = f"drake_flex/{arm}-v0"
        if env_id not in gymnasium.registry:
            gymnasium.register(
                env_id, entry_point="drake_flex.envs.arm_env:ArmEnv",
                kwargs={"scenario": scenario, "max_command": torque})


register()

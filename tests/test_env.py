"""The Gymnasium environments (drake_flex.envs): Gymnasium's own checker
passes, a seed fixes an episode, a random policy's episode runs to its
time limit on the compiled step, and that step is the arm's physics:
Drake's Simulator on the same plant under the same held torques reaches
the same state, with the payload the episode drew."""

import subprocess
import sys

import gymnasium
from gymnasium.utils.env_checker import check_env
import numpy as np
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial
import pytest

from drake_flex.diagram import make_plant
import drake_flex.envs  # noqa: F401  (registers the ids)
from drake_flex.envs.arm_env import ArmEnv


@pytest.mark.parametrize("arm", ["flex1", "flex2"])
def test_gymnasiums_checker_passes(arm):
    env = gymnasium.make(f"drake_flex/{arm}-v0")
    check_env(env.unwrapped, skip_render_check=True)


def _episode(env, seed: int, steps: int):
    obs, info = env.reset(seed=seed)
    env.action_space.seed(seed)
    out = [obs]
    rewards = []
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = env.step(
            env.action_space.sample())
        out.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            break
    return np.array(out), np.array(rewards), info


def test_a_seed_fixes_the_episode():
    a = _episode(gymnasium.make("drake_flex/flex1-v0", payload_max=0.2),
                 7, 50)
    b = _episode(gymnasium.make("drake_flex/flex1-v0", payload_max=0.2),
                 7, 50)
    c = _episode(gymnasium.make("drake_flex/flex1-v0", payload_max=0.2),
                 8, 50)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    assert a[2]["payload"] == b[2]["payload"] != c[2]["payload"]
    assert not np.array_equal(a[2]["target"], c[2]["target"])


def test_a_random_policys_episode_runs_to_its_time_limit():
    env = gymnasium.make("drake_flex/flex1-v0")
    obs, rewards, _ = _episode(env, 0, 10**6)
    steps = env.unwrapped.steps_per_episode
    assert len(rewards) == steps == 1000  # 10 s at 100 Hz
    assert np.all(np.isfinite(obs)) and np.all(rewards <= 0)


def test_the_step_is_the_arms_physics_with_the_drawn_payload():
    env = ArmEnv("flex1_lqr", max_command=[10.0], payload_max=0.3)
    _, info = env.reset(seed=3)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (40, 1))
    for a in actions:
        env.step(a)
    # the same plant in Drake's Simulator, the torques held per period
    scenario = env.scenario
    beam = scenario.plant_params().beam
    beam.payload_mass = info["payload"]
    assert info["payload"] > 0
    builder = DiagramBuilder()
    plant = builder.AddSystem(make_plant(scenario))
    h = env.h
    times = h * np.arange(len(actions) + 1)
    torque = np.vstack([actions * 10.0, actions[-1:] * 10.0]).T
    source = builder.AddSystem(TrajectorySource(
        PiecewisePolynomial.ZeroOrderHold(times, torque)))
    builder.Connect(source.get_output_port(),
                    plant.GetInputPort("actuation"))
    log = LogVectorOutput(plant.GetOutputPort("state"), builder, h)
    sim = Simulator(builder.Build())
    ResetIntegratorFromFlags(sim, "runge_kutta5", h)
    sim.get_mutable_integrator().set_target_accuracy(1e-10)
    sim.AdvanceTo(times[-1])
    x = log.FindLog(sim.get_context()).data()[:, -1]
    scale = np.max(np.abs(log.FindLog(sim.get_context()).data()), axis=1)
    assert np.max(np.abs(env.x - x) / np.maximum(scale, 1e-12)) < 1e-5


def test_a_voltage_drive_takes_volts():
    env = ArmEnv("rotflex")
    assert env.voltage and env.max_command.tolist() == [10.0]
    env.reset(seed=0)
    _, reward, terminated, _, _ = env.step(np.ones(1, np.float32))
    assert np.isfinite(reward) and not terminated


def test_importing_the_package_after_gymnasium_registers_the_ids():
    code = ("import gymnasium, drake_flex; "
            "print('drake_flex/flex2-v0' in gymnasium.registry)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True,
                         text=True, check=True)
    assert out.stdout.strip() == "True"

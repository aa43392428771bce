"""A Gymnasium environment on any scenario's arm, stepped on the compiled
path: the arm traced once per episode and its period with the torque held
integrated by CasADi's Runge-Kutta steps (drake_flex.compiled.rollout).

Each step applies the action a in [-1, 1] per joint, the command a
``max_command`` (the joint torques [N m]; with the scenario's DC motors,
``actuators``, the command their drive takes: the torque, or the voltage
[V] of a voltage drive, its limit the motor's), held for one period h
(``control.sample_period``, 0.01 s when the scenario has none), and
observes what a lab arm's sensors read at the
sample (drake_flex.models.sensing): each joint's encoder, quantised to
``sensors.encoder_counts`` counts per revolution, each flexible link's
root strain gauge with white noise of ``sensors.strain_std``, then the
target. The reward is minus the step's cost,

    h [sum_i (r_i - theta_i)^2 + effort sum_i a_i^2
       + deflection sum_j (w_j(l_j) / l_j)^2],

theta_i the angle of joint i's link tip from the joint's line before it,
q_i + w_i(l_i) / l_i (the redefined output y of the thesis with alpha =
1; q_i on a rigid link): what the arm is to put at r. An episode ends
(terminated) when a tip leaves the assumed-modes model's range (its
deflection beyond ``MAX_DEFLECTION`` of the link's length) or the state
stops being finite, and is cut (truncated) at the scenario's duration.
Each reset draws, from its seed, the payload (uniform in [0,
``payload_max``] kg on the arm's payload beam) and the targets (uniform in
``target_range`` per joint).
"""

from __future__ import annotations

import copy
import math

import gymnasium as gym
import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import PassThrough

from drake_flex.compiled.rollout import Rollout
from drake_flex.diagram import make_plant
from drake_flex.models.sensing import (
    encoder_resolution,
    sensor_matrix,
    tip_angle_matrix,
)
from drake_flex.scenario.catalog import load_named

MAX_DEFLECTION = 1.0  # a tip its link's length off its line: no beam
DEFAULT_PERIOD = 0.01


class ArmEnv(gym.Env):
    """The environment of the module doc.

    Args:
        scenario: a Scenario, a shipped scenario's name or a YAML file.
        max_command: per joint, the command of a = 1 [N m, or V] (None:
            the scenario's ``saturation.limit``, or a voltage drive's
            limit).
        payload_max: the largest payload drawn [kg] (0: the scenario's).
        target_range: (low, high) of each joint's target [rad].
        effort, deflection: the cost's weights (module doc).
    """

    metadata = {"render_modes": []}

    def __init__(self, scenario="flex1_lqr", max_command=None,
                 payload_max: float = 0.0,
                 target_range: tuple[float, float] = (-1.0, 1.0),
                 effort: float = 0.01, deflection: float = 100.0) -> None:
        if isinstance(scenario, str):
            scenario = load_named(scenario)
        self.scenario = scenario
        kind = scenario.plant_kind()
        self.n = kind.num_joints
        self.h = float(scenario.control.sample_period or DEFAULT_PERIOD)
        self.steps_per_episode = max(1, round(scenario.duration / self.h))
        actuators = scenario.actuators
        self.voltage = actuators.kind == "dc_motor" and \
            actuators.drive == "voltage"
        limit = max_command
        if limit is None:
            limit = [m.voltage_limit for m in actuators.per_joint(self.n)] \
                if self.voltage else scenario.saturation.limit
        self.max_command = np.broadcast_to(np.asarray(limit, float),
                                           (self.n,)).copy()
        self.payload_max = float(payload_max)
        if self.payload_max and not kind.flexible:
            raise ValueError(f"payload_max: {kind.name} carries no payload")
        self.target_range = tuple(float(v) for v in target_range)
        self.weights = (float(effort), float(deflection))
        plant = make_plant(scenario)
        model = plant.model
        self._payload = 0.0
        self.C = sensor_matrix(model)
        self.tip = tip_angle_matrix(model) if model.n_q > model.n_u else \
            np.zeros((0, 2 * model.n_q))
        self.resolution = encoder_resolution(scenario.sensors.encoder_counts)
        self.strain_std = scenario.sensors.strain_std
        k = self.C.shape[0]
        high = np.full(k + self.n, np.inf, np.float32)
        self.observation_space = gym.spaces.Box(-high, high,
                                                dtype=np.float32)
        one = np.ones(self.n, np.float32)
        self.action_space = gym.spaces.Box(-one, one, dtype=np.float32)
        self._plant(plant)
        self.target = np.zeros(self.n)

    def _system(self, plant):
        """The arm, behind its motors when the scenario has them (their
        command the input)."""
        if self.scenario.actuators.kind != "dc_motor":
            return plant
        from drake_flex.systems.motor import add_motor_drive

        builder = DiagramBuilder()
        builder.AddNamedSystem("plant", plant)
        actuators = self.scenario.actuators
        n = self.n
        source = builder.AddNamedSystem("command", PassThrough(n))
        motors = add_motor_drive(builder, plant, actuators.per_joint(n),
                                 actuators.drive, source.get_output_port())
        builder.Connect(motors.GetOutputPort("actuation"),
                        plant.GetInputPort("actuation"))
        builder.ExportInput(source.get_input_port(), "command")
        builder.ExportOutput(plant.GetOutputPort("state"), "state")
        return builder.Build()

    def _plant(self, plant) -> None:
        """The episode's arm, its step compiled."""
        rollout = Rollout(self._system(plant))
        if rollout.n != 2 * plant.model.n_q:
            raise RuntimeError("the environment's state is the arm's: its "
                               "actuators must hold no state")
        substeps = rollout.substeps_for(self.h, rollout.x0,
                                        np.zeros(self.n))
        self._step = rollout.discrete(self.h, substeps, jacobians=False)
        self.model = plant.model
        self.x0 = rollout.x0
        self.x = self.x0.copy()

    def _observe(self) -> np.ndarray:
        m = self.C @ self.x
        m[:self.n] = self.resolution * np.round(
            m[:self.n] / self.resolution) if self.resolution else m[:self.n]
        if m.size > self.n:
            m[self.n:] += self.strain_std * self.np_random.standard_normal(
                m.size - self.n)
        return np.concatenate([m, self.target]).astype(np.float32)

    def tip_angles(self) -> np.ndarray:
        """theta: each joint's angle plus its link's tip deflection w(l)/l
        (the joints' own angles on a rigid arm)."""
        theta = self.x[:self.n].copy()
        links = getattr(self.model, "flexible_links", [])
        for row, (joint, _, _) in enumerate(links):
            theta[joint] += self.tip[row] @ self.x
        return theta

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        rng = self.np_random
        low, high = self.target_range
        self.target = rng.uniform(low, high, self.n)
        if self.payload_max:
            scenario = copy.deepcopy(self.scenario)
            kind = scenario.plant_kind()
            beam = getattr(scenario.plant_params(), kind.payload_beam)
            self._payload = float(rng.uniform(0.0, self.payload_max))
            beam.payload_mass = self._payload
            self._plant(make_plant(scenario))
        self.x = self.x0.copy()
        self.t = 0
        return self._observe(), {"payload": self.payload(),
                                 "target": self.target.copy()}

    def payload(self) -> float:
        """The episode's payload drawn [kg] (0: the scenario's own)."""
        return self._payload

    def step(self, action):
        a = np.clip(np.asarray(action, float), -1.0, 1.0)
        self.x = np.array(self._step(self.x, a * self.max_command),
                          float).ravel()
        self.t += 1
        finite = bool(np.all(np.isfinite(self.x)))
        w = self.tip @ self.x if finite else np.full(len(self.tip), np.inf)
        error = self.target - self.tip_angles() if finite else \
            np.full(self.n, np.inf)
        effort, bend = self.weights
        cost = self.h * (float(error @ error) + effort * float(a @ a)
                         + bend * float(w @ w))
        terminated = not finite or bool(np.any(np.abs(w) > MAX_DEFLECTION))
        if terminated:
            self.x = np.where(np.isfinite(self.x), self.x, 0.0)
            cost = self.h * self.steps_per_episode * 10.0 \
                if not math.isfinite(cost) else cost
        truncated = self.t >= self.steps_per_episode
        info = {"tip_error": error, "tip_deflection": w}
        return self._observe(), -cost, terminated, truncated, info


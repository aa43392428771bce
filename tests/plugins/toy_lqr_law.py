"""A toy law registered from outside the package, in one file: joint-space
LQR from Drake's LinearQuadraticRegulator on the plant's Linearize about
the step's target, as a Diagram of Drake primitives with the ports a law
needs (inputs ``reference`` and ``estimated_state``, output
``actuation``)."""

import dataclasses

import numpy as np
from pydrake.systems.controllers import LinearQuadraticRegulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, Linearize, MatrixGain

from drake_flex.base.checks import check_positive
from drake_flex.kinds import LawKind, LawSystems, register_law


@dataclasses.dataclass
class LqrConfig:
    """Weights: q on the joint angles, q_rest on every other state (modes,
    velocities), r on the torques."""

    q: float = 100.0
    q_rest: float = 1.0
    r: float = 1.0
    target: list[float] = dataclasses.field(default_factory=lambda: [0.0])

    def validate(self, arm) -> None:
        for name in ("q", "q_rest", "r"):
            check_positive(f"toy_lqr.{name}", getattr(self, name))


def make(cfg: LqrConfig, plant, model, scenario) -> LawSystems:
    n, nq = model.n_u, model.n_q
    target = np.asarray(scenario.reference.target, float)
    context = plant.CreateDefaultContext()
    x0 = np.zeros(2 * nq)
    x0[:n] = target
    context.SetContinuousState(x0)
    plant.get_input_port(0).FixValue(context, np.zeros(n))
    linear = Linearize(plant, context, plant.GetInputPort(
        "actuation").get_index(), plant.GetOutputPort("state").get_index())
    Q = np.diag([cfg.q] * n + [cfg.q_rest] * (2 * nq - n))
    K, _ = LinearQuadraticRegulator(linear.A(), linear.B(), Q,
                                    cfg.r * np.eye(n))
    S = np.zeros((2 * nq, 3 * n))  # [r, rdot, rddot] -> the target state
    S[:n, :n] = np.eye(n)
    S[nq:nq + n, n:2 * n] = np.eye(n)
    builder = DiagramBuilder()
    on_state = builder.AddSystem(MatrixGain(-K))
    on_ref = builder.AddSystem(MatrixGain(K @ S))
    adder = builder.AddSystem(Adder(2, n))
    builder.Connect(on_state.get_output_port(), adder.get_input_port(0))
    builder.Connect(on_ref.get_output_port(), adder.get_input_port(1))
    builder.ExportInput(on_ref.get_input_port(), "reference")
    builder.ExportInput(on_state.get_input_port(), "estimated_state")
    builder.ExportOutput(adder.get_output_port(), "actuation")
    controller = builder.Build()
    controller.K = K
    return LawSystems(controller)


KIND = register_law(LawKind(
    name="toy_lqr", config=LqrConfig, make=make,
    description="joint-space LQR about the target (toy)",
))

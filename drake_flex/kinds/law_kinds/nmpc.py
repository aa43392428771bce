"""Nonlinear model-predictive control (drake_flex.compiled.mpc) on the
arm's own model: the LQR's weights over a horizon, the torque, the joints'
range and the tips' deflection bounded, sampled at its own period."""

import dataclasses
import math

import numpy as np

from drake_flex.base.checks import check_choice, check_vector
from drake_flex.kinds import LawKind, LawSystems, register_law
from drake_flex.kinds.law_kinds.lqr import FLEX2, LqrConfig

QP_SOLVERS = ("daqp", "osqp")  # drake_flex.compiled.mpc.QP_SOLVERS


@dataclasses.dataclass
class NmpcConfig(LqrConfig):
    """The LQR's weights (q_joint, q_deflection, q_rate, r) over
    ``horizon`` samples of ``period`` s (``control.sample_period`` when
    set: the sensors' and the law's one clock), with the LQR's Riccati
    cost beyond. Bounds (null: none): ``max_torque`` per joint [N m],
    ``joint_min`` and ``joint_max`` per joint [rad], ``max_tip_deflection``
    of each flexible link (|w(l)| / l, as ``metrics.json`` measures it);
    the state bounds hold at ``points`` times per period, tightened by
    ``constraint_margin`` of their size. ``iterations`` Gauss-Newton
    steps per sample (1: the real-time iteration), each a quadratic
    program of ``qp_solver``; ``substeps`` Runge-Kutta steps per period
    (null: from the arm's fastest mode). ``compiled``: the prediction's
    steps built in C with the machine's compiler (cached; without one,
    CasADi's virtual machine runs them and the run says so)."""

    period: float = 0.01
    horizon: int = 20
    max_torque: list[float] | None = None
    joint_min: list[float] | None = None
    joint_max: list[float] | None = None
    max_tip_deflection: float | None = None
    constraint_margin: float = 0.01
    points: int = 4
    iterations: int = 1
    qp_solver: str = "daqp"
    substeps: int | None = None
    slack_weight: float = 1.0e4
    compiled: bool = True

    def validate(self, arm) -> None:
        """ValueError naming the first invalid field."""
        super().validate(arm)
        n = arm.num_joints
        if not (isinstance(self.period, (int, float)) and
                math.isfinite(self.period) and 1e-4 <= self.period <= 1.0):
            raise ValueError("nmpc.period must be in [1e-4, 1] s, got "
                             f"{self.period!r:.30}")
        for name, low, top in (("horizon", 1, 500), ("points", 1, 32),
                               ("iterations", 1, 50), ("substeps", 1, 64)):
            value = getattr(self, name)
            if value is None and name == "substeps":
                continue
            if isinstance(value, bool) or not isinstance(value, int) or \
                    not low <= value <= top:
                raise ValueError(f"nmpc.{name} must be a whole number in "
                                 f"[{low}, {top}], got {value!r:.30}")
        if self.max_torque is not None:
            check_vector("nmpc.max_torque", self.max_torque, n,
                         positive=True)
        for name in ("joint_min", "joint_max"):
            if getattr(self, name) is not None:
                check_vector(f"nmpc.{name}", getattr(self, name), n)
        if self.joint_min is not None and self.joint_max is not None and \
                not np.all(np.less(self.joint_min, self.joint_max)):
            raise ValueError("nmpc.joint_min must be below nmpc.joint_max "
                             "for every joint")
        if self.max_tip_deflection is not None:
            if not arm.flexible:
                raise ValueError("nmpc.max_tip_deflection bounds a "
                                 f"flexible link; {arm.name} has none")
            if not 0.0 < self.max_tip_deflection <= 1.0:
                raise ValueError("nmpc.max_tip_deflection must be in (0, "
                                 "1] (of the link's length), got "
                                 f"{self.max_tip_deflection!r:.30}")
        if not 0.0 <= self.constraint_margin < 0.5:
            raise ValueError("nmpc.constraint_margin must be in [0, 0.5), "
                             f"got {self.constraint_margin!r:.30}")
        if not 1.0 <= self.slack_weight <= 1e8:
            raise ValueError("nmpc.slack_weight must be in [1, 1e8], got "
                             f"{self.slack_weight!r:.30}")
        check_choice("nmpc.qp_solver", self.qp_solver, QP_SOLVERS)


def state_bounds(cfg: NmpcConfig, model) -> tuple:
    """(G, g_min, g_max): the rows of the joints' range and of each
    flexible link's relative tip deflection w_i(l_i) / l_i on [q, v]."""
    n, nq = model.n_u, model.n_q
    rows, low, high = [], [], []
    if cfg.joint_min is not None or cfg.joint_max is not None:
        lo = cfg.joint_min if cfg.joint_min is not None else [-np.inf] * n
        hi = cfg.joint_max if cfg.joint_max is not None else [np.inf] * n
        for j in range(n):
            row = np.zeros(2 * nq)
            row[j] = 1.0
            rows.append(row)
            low.append(lo[j])
            high.append(hi[j])
    if cfg.max_tip_deflection is not None:
        lengths = [link.length for _, link, _ in model.flexible_links]
        tips = np.array([model.tip_deflections(e) for e in
                         np.eye(nq - n)]).T / np.array(lengths)[:, None]
        for tip in tips:
            row = np.zeros(2 * nq)
            row[n:nq] = tip
            rows.append(row)
            low.append(-cfg.max_tip_deflection)
            high.append(cfg.max_tip_deflection)
    if not rows:
        return None, None, None
    return np.array(rows), np.array(low, float), np.array(high, float)


def make(cfg: NmpcConfig, plant, model, scenario) -> LawSystems:
    """The controller on the law's model, about the target."""
    from drake_flex.compiled.mpc import ModelPredictiveController
    from drake_flex.systems.controllers.lqr import (
        design_plant,
        reference_selection,
        weights,
    )
    from drake_flex.systems.linear import equilibrium

    if model.n_q != plant.model.n_q:
        raise ValueError("nmpc feeds back the plant's whole state: its "
                         "model needs the plant's modes "
                         "(model_error.n_modes)")
    n, nq = model.n_u, model.n_q
    Q, R = weights(model, cfg.q_joint, cfg.q_deflection, cfg.q_rate, cfg.r)
    target = np.asarray(list(scenario.reference.target)[:n], float)
    q_eq, u_eq = equilibrium(model, target)
    torque = None if cfg.max_torque is None else np.asarray(cfg.max_torque,
                                                            float)
    G, g_min, g_max = state_bounds(cfg, model)
    period = scenario.control.sample_period or cfg.period
    controller = ModelPredictiveController(
        design_plant(plant, model), period, cfg.horizon, Q, R,
        np.concatenate([q_eq, np.zeros(nq)]), u_eq,
        reference_map=reference_selection(n, nq),
        reference_target=np.concatenate([target, np.zeros(2 * n)]),
        u_min=None if torque is None else -torque, u_max=torque,
        G=G, g_min=g_min, g_max=g_max, margin=cfg.constraint_margin,
        slack_weight=cfg.slack_weight, iterations=cfg.iterations,
        qp_solver=cfg.qp_solver, points=cfg.points,
        delay_periods=scenario.control.delay_periods,
        substeps=cfg.substeps, compiled=cfg.compiled)
    controller.set_name("nmpc")
    return LawSystems(controller)


KIND = register_law(LawKind(
    name="nmpc", config=NmpcConfig, make=make,
    description="nonlinear model-predictive control (multiple shooting, "
    "real-time iteration) with torque, joint and tip-deflection bounds",
    symbolic=lambda cfg: "the nmpc law solves a quadratic program each "
    "sample: it runs on the Python systems",
    defaults={"flex1": {"q_joint": [100.0], "r": [1.0]},
              "flex2": FLEX2},
))

"""Computed torque (thesis 3.10-3.12) on the joints of a rigid arm and on
the redefined output y = q + alpha w(l)/l of a flexible one."""

import dataclasses
import math

import numpy as np

from drake_flex.base.checks import check_vector, per_joint
from drake_flex.kinds import LawKind, LawSystems, register_law


def thesis_ct_gains(T: float) -> tuple[float, float]:
    """Computed-torque gains of thesis section 3.2.1 for a prefilter time
    constant T: the loop ten times faster, lambda = 10/T, xi = 0.7,
    (Kp, Kd) = (lambda^2, 2 xi lambda)."""
    lam = 10.0 / T
    return lam**2, 2.0 * 0.7 * lam


@dataclasses.dataclass
class ComputedTorqueConfig:
    """Computed torque (3.10-3.12); default: thesis design (b), T = 0.5.

    Attributes:
        kp: error-dynamics stiffness [1/s^2], one per joint.
        kd: error-dynamics damping [1/s], one per joint.
    """

    kp: list[float] = per_joint(400.0, 400.0)
    kd: list[float] = per_joint(28.0, 28.0)

    def validate(self, arm) -> None:
        """ValueError naming the first invalid field."""
        check_vector("ct.kp", self.kp, arm.num_joints, nonnegative=True)
        check_vector("ct.kd", self.kd, arm.num_joints, nonnegative=True)


def make(cfg: ComputedTorqueConfig, plant, model, scenario) -> LawSystems:
    """ComputedTorqueController on the law's model."""
    from drake_flex.systems.controllers.computed_torque import (
        ComputedTorqueController,
    )

    return LawSystems(ComputedTorqueController(
        model, kp=cfg.kp, kd=cfg.kd,
        damping_floor=scenario.design.damping_floor,
        actuator_lag=scenario.actuators.lags(model.n_u),
        observer=scenario.sensors.observer_spec(scenario.reference.target),
        **scenario.control.law_arguments()))


def target_poles(cfg: ComputedTorqueConfig, n: int) -> np.ndarray:
    """The error dynamics' roots, s^2 + kd s + kp per joint."""
    return np.concatenate([np.roots([1.0, kd, kp]) for kp, kd in
                           zip(cfg.kp, cfg.kd, strict=True)])


def design_flag(text: str) -> dict:
    """``--T``: thesis section 3.2.1's design for prefilter constant T."""
    T = float(text)
    if not (math.isfinite(T) and T > 0):
        raise ValueError(f"--T must be > 0 s, got {T:g}")
    try:
        kp, kd = thesis_ct_gains(T)
    except OverflowError:
        kp = math.inf
    if not math.isfinite(kp):
        raise ValueError(f"--T {T:g} s gives gains (Kp = (10/T)^2) beyond "
                         "floating point; take T >= 1e-150 s")
    return {"ct.kp": kp, "ct.kd": kd, "reference.prefilter.T": T,
            "reference.prefilter.enabled": True}


KIND = register_law(LawKind(
    name="ct", config=ComputedTorqueConfig, make=make,
    description="computed torque (3.10-3.12) on y",
    defaults={"flex1": {"kp": [100.0], "kd": [100.0]},
              "flex2": {"kp": [100.0, 100.0], "kd": [100.0, 100.0]}},
    target_poles=target_poles,
    target_name="error dynamics s^2 + kd s + kp",
    # a step goes through the prefilter, the loop ten times faster (3.2.1)
    cli_defaults={"reference.prefilter.enabled": True},
    flags={"T": ("ct: the thesis's design for prefilter time constant T "
                 "[s] (Kp = (10/T)^2, Kd = 14/T, prefilter on; default "
                 "design (b), T = 0.5)", design_flag)},
))

"""LQR and LQG (drake_flex.systems.controllers.lqr, .lqg): Drake's regulator on
the arm linearised about its target, on the true state (lqr) or on the
state a steady-state Kalman filter estimates from hub encoders and a
strain gauge at each flexible link's root (lqg)."""

import dataclasses

from drake_flex.base.checks import check_positive, check_vector, per_joint
from drake_flex.kinds import LawKind, LawSystems, register_law


@dataclasses.dataclass
class LqrConfig:
    """The regulator's weights on the deviation from the target:
    ``q_joint`` per joint [1/rad^2], ``q_deflection`` per modal amplitude
    [1/m^2], ``q_rate`` per rate (joints and modes), ``r`` per torque
    [1/(N m)^2]. Large deflection weights make the law damp the beam, not
    only move the hub."""

    q_joint: list[float] = per_joint(100.0, 100.0)
    q_deflection: float = 1.0e4
    q_rate: float = 1.0
    r: list[float] = per_joint(1.0, 1.0)

    def validate(self, arm) -> None:
        """ValueError naming the first invalid field."""
        name = type(self).__name__.removesuffix("Config").lower()
        check_vector(f"{name}.q_joint", self.q_joint, arm.num_joints,
                     positive=True)
        check_vector(f"{name}.r", self.r, arm.num_joints, positive=True)
        for field in ("q_deflection", "q_rate"):
            check_positive(f"{name}.{field}", getattr(self, field))


@dataclasses.dataclass
class LqgConfig(LqrConfig):
    """LQR on a Kalman filter's estimate (drake_flex.systems.controllers.lqg):
    encoders of ``encoder_std`` [rad] and a root strain gauge per
    flexible link of ``strain_std`` (strain), their noise sampled every
    ``noise_period`` [s] from ``seed``; the filter's process noise, a
    torque disturbance of intensity ``process_noise`` [(N m)^2 s] per
    joint."""

    encoder_std: float = 1.0e-4
    strain_std: float = 1.0e-6
    # 5 kHz sampling: the noise stays white well beyond the filter's
    # fastest poles (flex2's three-mode filter is the fastest shipped)
    noise_period: float = 2.0e-4
    process_noise: float = 1.0e-6
    seed: int = 0
    # false: the filter is the same, the sensors read without noise (a
    # noise-free loop compiles and linearises)
    sensor_noise: bool = True

    def validate(self, arm) -> None:
        """ValueError naming the first invalid field."""
        super().validate(arm)
        for field in ("encoder_std", "strain_std", "noise_period",
                      "process_noise"):
            check_positive(f"lqg.{field}", getattr(self, field))
        # beyond these no sensor is modelled, and the Python systems would
        # sample noise for hours (1e-9 s) or integrate noise of 1e308
        for field, top, what in (
                ("noise_period", 1.0, "s (the sensors' sampling: 1e-6 s "
                 "is 1 MHz)"),
                ("encoder_std", 0.1, "rad"),
                ("strain_std", 1e-2, "(strain: 1e-2 is 1%, past any "
                 "gauge's range)")):
            low = 1e-6 if field == "noise_period" else 0.0
            value = getattr(self, field)
            if not low <= value <= top:
                raise ValueError(f"lqg.{field} must be in [{low:g}, {top:g}] "
                                 f"{what}, got {value!r:.30}")
        if isinstance(self.seed, bool) or not 0 <= self.seed < 2**32:
            raise ValueError(f"lqg.seed must be in [0, 2^32), got "
                             f"{self.seed!r}")


def _regulator(cfg: LqrConfig, plant, model, scenario):
    from drake_flex.systems.controllers.lqr import design_lqr, weights

    if model.n_q != plant.model.n_q:
        raise ValueError("lqr and lqg feed back the plant's whole state: "
                         "their model needs the plant's modes "
                         "(model_error.n_modes)")
    Q, R = weights(model, cfg.q_joint, cfg.q_deflection, cfg.q_rate, cfg.r)
    target = list(scenario.reference.target)[:model.n_u]
    return design_lqr(plant, model, target, Q, R)


def make_lqr(cfg: LqrConfig, plant, model, scenario) -> LawSystems:
    """Drake's LQR on the law's model, linearised about the target."""
    from drake_flex.systems.controllers.lqr import state_feedback

    return LawSystems(state_feedback(
        _regulator(cfg, plant, model, scenario),
        **scenario.control.law_arguments()))


def make_lqg(cfg: LqgConfig, plant, model, scenario) -> LawSystems:
    """The LQR on the Kalman filter's estimate, the sensors inside."""
    import numpy as np

    from drake_flex.systems.controllers.lqg import design_lqg, lqg_controller

    if not getattr(model, "flexible_links", None):
        raise ValueError("lqg's strain gauges need a flexible link")
    design = design_lqg(_regulator(cfg, plant, model, scenario), model,
                        cfg.encoder_std, cfg.strain_std, cfg.noise_period,
                        cfg.process_noise)
    x0 = np.zeros(2 * model.n_q)
    q0 = list(scenario.initial_condition.q)[:model.n_u]
    x0[:len(q0)] = q0
    return LawSystems(lqg_controller(design, x0, cfg.seed,
                                     cfg.sensor_noise,
                                     **scenario.control.law_arguments()))


# flex2's 0.9 mm link: lighter joint weights, a heavier deflection weight
# and dearer torque keep its 1 rad step within 5% tip deflection (the
# thesis-like weights, 100 and 1, bend it to 45% of its length)
FLEX2 = {"q_joint": [10.0, 10.0], "q_deflection": 1.0e5, "r": [30.0, 30.0]}

LQR = register_law(LawKind(
    name="lqr", config=LqrConfig, make=make_lqr,
    description="LQR (Drake's LinearQuadraticRegulator) on the arm "
    "linearised about its target",
    defaults={"flex1": {"q_joint": [100.0], "r": [1.0]},
              "flex2": FLEX2},
))

LQG = register_law(LawKind(
    name="lqg", config=LqgConfig, make=make_lqg,
    plants=("flex1", "flex2", "flexflex"),
    description="LQR on a steady-state Kalman filter's estimate from hub "
    "encoders and a strain gauge per flexible link",
    symbolic=lambda cfg: "the lqg law's sampled sensor noise has no "
    "symbolic form (lqg.sensor_noise: false compiles)"
    if cfg.sensor_noise else None,
    defaults={"flex1": {"q_joint": [100.0], "r": [1.0]},
              "flex2": FLEX2},
))

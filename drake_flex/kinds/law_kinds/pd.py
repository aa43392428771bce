"""The joint PD law (thesis 3.2), optionally with gravity compensation
(3.9), on the joint angles of any arm."""

import dataclasses

from drake_flex.base.checks import check_vector, per_joint
from drake_flex.kinds import LawKind, LawSystems, register_law


@dataclasses.dataclass
class PdConfig:
    """Joint PD (3.2): per-joint gains, optional gravity compensation (3.9).

    Attributes:
        kp: proportional gains [N m/rad], one per joint.
        kd: derivative gains [N m s/rad], one per joint.
        gravity_compensation: add the model's g(q) (rigid arms).
    """

    kp: list[float] = per_joint(100.0, 100.0)
    kd: list[float] = per_joint(20.0, 20.0)
    gravity_compensation: bool = False

    def validate(self, arm) -> None:
        """ValueError naming the first invalid field."""
        check_vector("pd.kp", self.kp, arm.num_joints, nonnegative=True)
        check_vector("pd.kd", self.kd, arm.num_joints, nonnegative=True)
        if self.gravity_compensation and arm.flexible:
            raise ValueError("pd.gravity_compensation needs a rigid arm "
                             "(g(q) of the joints alone), got the flexible "
                             f"{arm.name}")


def make(cfg: PdConfig, plant, model, scenario) -> LawSystems:
    """PdController on the joints; g(q) from the plant's own model."""
    from drake_flex.systems.controllers.pd import PdController

    gravity_model = plant.model if cfg.gravity_compensation else None
    return LawSystems(PdController(
        kp=cfg.kp, kd=cfg.kd, gravity_model=gravity_model,
        num_joints=plant.model.n_u, **scenario.control.law_arguments()))


KIND = register_law(LawKind(
    name="pd", config=PdConfig, make=make, state="joints",
    description="joint PD (3.2), optional gravity compensation (3.9)",
    defaults={"flex1": {"kp": [5.0], "kd": [2.0]},
              "flex2": {"kp": [2.0, 2.0], "kd": [1.0, 1.0]}},
))

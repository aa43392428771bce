"""The localization law (thesis 3.17-3.22) on a rigid arm, with its
differentiating filter."""

import dataclasses

from drake_flex.base.checks import (
    check_choice,
    check_positive,
    check_vector,
    per_joint,
)
from drake_flex.kinds import LawKind, LawSystems, register_law
from drake_flex.systems.controllers.reference_model import reference_model_poles


@dataclasses.dataclass
class LocalizationConfig:
    """Localization (3.17-3.22). ``K`` are the thesis's gain pairs (K1, K2),
    read as per-joint gains after the accordance matrix: k = D(q) diag(K).
    The differentiating filter uses the thesis's mu = 0.2, d = 3.

    Attributes:
        K: per-joint gains of the law (3.21).
        Td, xi: the reference model (3.17) [s, -].
        accordance: ``mass_matrix`` (k1 = D(y)) or ``identity``.
        filter_mu, filter_d: the differentiating filter (3.22).
    """

    K: list[float] = per_joint(100.0, 200.0)
    Td: float = 1.0
    xi: float = 1.0
    accordance: str = "mass_matrix"
    filter_mu: float = 0.2
    filter_d: float = 3.0

    def validate(self, arm) -> None:
        """ValueError naming the first invalid field."""
        check_vector("loc.K", self.K, arm.num_joints, nonnegative=True)
        for name in ("Td", "xi", "filter_mu", "filter_d"):
            check_positive(f"loc.{name}", getattr(self, name))
        from drake_flex.systems.controllers.localization import ACCORDANCE

        check_choice("loc.accordance", self.accordance, ACCORDANCE)


def make(cfg: LocalizationConfig, plant, model, scenario) -> LawSystems:
    """LocalizationController on the plant's model, and its filter."""
    from drake_flex.systems.controllers.localization import (
        LocalizationController,
    )
    from drake_flex.systems.filters import DifferentiatingFilter

    n, control = plant.model.n_u, scenario.control
    return LawSystems(
        LocalizationController(plant.model, K=cfg.K, Td=cfg.Td, xi=cfg.xi,
                               accordance=cfg.accordance,
                               **control.law_arguments()),
        DifferentiatingFilter(n, cfg.filter_mu, cfg.filter_d,
                              control.sample_period))


KIND = register_law(LawKind(
    name="loc", config=LocalizationConfig, make=make, plants=("rigid2",),
    description="localization (3.17-3.22) with a differentiating filter",
    target_poles=lambda cfg, n: reference_model_poles(cfg.Td, cfg.xi, n),
))

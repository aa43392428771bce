"""The two-time-scale dynamic law (thesis 3.33-3.35, 4.30-4.38) with its
differentiating filter, designed by drake_flex.systems.controllers.design."""

import dataclasses
import math

import numpy as np

from drake_flex.base.checks import (
    check_choice,
    check_positive,
    check_vector,
    per_joint,
)
from drake_flex.kinds import LawKind, LawSystems, register_law
from drake_flex.systems.controllers.dynamic import (
    ACCELERATIONS,
    DynamicController,
)
from drake_flex.systems.controllers.reference_model import reference_model_poles

DESIGNS = ("model", "rigid")


@dataclasses.dataclass
class DynamicConfig:
    """Dynamic control (3.33-3.35) with the reference model
    Td^2 xdd + 2 xi Td xd + x = b1 rd + b0 r (thesis: 1, 1, 2, 1).

    Null fields follow the design rule (drake_flex.systems.controllers.design):
    ``mu`` null is the thesis's 0.01, lowered on flexible arms so that the
    fast loop's lag 2 mu / sqrt(K1) stays within 2 ms Td; ``D1`` null is
    2 sqrt(K1); ``K0`` null is M_jj(nominal_q), the joints' rigid-body
    inertia (= B^-1 for the rigid arm). ``acceleration`` is ``none`` (the
    law integrated once, on [v, z]: it needs y and ydot only, and its loop
    is the one with the exact ydd), ``filter`` (the thesis's realization:
    ydd from a differentiating filter on y; ``filter_mu`` null is mu / (2
    sqrt(max K1)) on the rigid arm and, on flexible arms, the slowest
    filter that keeps the loop on the 12-mode model stable within a gain
    margin of 1.5) or ``exact`` (the plant's ``controlled_acceleration``
    port).
    ``D0`` > 0 gives (4.48)'s finite disturbance sensitivity instead of
    the integral action of D0 = 0. ``gravity_compensation`` adds the
    model's g(y) to the law where the arm has gravity (else the fast loop's
    lag leaves tau_f d(K0^-1 g)/dt in the slow motion).

    ``design`` is ``model`` (the rule above, on the law's model) or
    ``rigid`` (thesis 4.4: designed on the rigid model of a flexible arm,
    deflections frozen, y = q: K0 = the joint block of M at the zero
    configuration, mu null 0.01 and filter_mu null mu / (2 sqrt(max K1)),
    the rigid arm's rule, and the fast subsystem unchecked); its alias
    ``rigid-dynamic`` also takes the thesis's filter.
    """

    K1: list[float] = per_joint(40.0, 40.0)
    mu: float | None = None
    D1: list[float] | None = None
    D0: list[float] = per_joint(0.0, 0.0)
    K0: list[list[float]] | None = None
    nominal_q: list[float] | None = None
    Td: float = 1.0
    xi: float = 1.0
    b1: float = 2.0
    b0: float = 1.0
    acceleration: str = "none"
    filter_mu: float | None = None
    filter_d: float = 1.0
    # add the model's g(y) to u = K0 v when the arm has gravity
    gravity_compensation: bool = True
    design: str = "model"

    def validate(self, arm) -> None:
        """ValueError naming the first invalid field."""
        n = arm.num_joints
        check_vector("dynamic.K1", self.K1, n, positive=True)
        check_vector("dynamic.D0", self.D0, n, nonnegative=True)
        if self.D1 is not None:
            check_vector("dynamic.D1", self.D1, n, positive=True)
        if self.K0 is not None:
            if len(self.K0) != n:
                raise ValueError(f"dynamic.K0 must be {n} rows of {n}, "
                                 f"got {len(self.K0)} rows")
            for row in self.K0:
                check_vector("dynamic.K0 rows", row, n)
        if self.nominal_q is not None:
            check_vector("dynamic.nominal_q", self.nominal_q, n)
        for name in ("Td", "xi", "filter_d"):
            check_positive(f"dynamic.{name}", getattr(self, name))
        for name in ("mu", "filter_mu"):
            if getattr(self, name) is not None:
                check_positive(f"dynamic.{name}", getattr(self, name))
        for name in ("b1", "b0"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"dynamic.{name} must be finite")
        check_choice("dynamic.acceleration", self.acceleration,
                     ACCELERATIONS)
        if self.filter_mu is not None and self.acceleration != "filter":
            raise ValueError(
                "dynamic.filter_mu sizes the differentiating filter of "
                "dynamic.acceleration: filter, but this law runs "
                f"acceleration {self.acceleration}; set "
                "dynamic.acceleration=filter or leave filter_mu null")
        check_choice("dynamic.design", self.design, DESIGNS)
        if self.design == "rigid" and not arm.flexible:
            raise ValueError("dynamic.design rigid is the rigid-model "
                             "design of a flexible arm; the rigid arm "
                             f"{arm.name} takes design model")

    def rigid_design_mu(self) -> tuple[float, float]:
        """(mu, filter_mu) of a design on the rigid model (thesis 4.4):
        mu null is 0.01, filter_mu null is mu / (2 sqrt(max K1))."""
        mu = 0.01 if self.mu is None else self.mu
        fm = (mu / (2.0 * math.sqrt(max(self.K1))) if self.filter_mu is None
              else self.filter_mu)
        return mu, fm


def adjust_plant(cfg: DynamicConfig, params):
    """The rigid design controls the joint angle, y = q: alpha = 0."""
    if cfg.design == "rigid":
        params.alpha = (0.0 if np.ndim(params.alpha) == 0
                        else [0.0] * len(params.alpha))
    return params


def make(cfg: DynamicConfig, plant, model, scenario) -> LawSystems:
    """DynamicController on the law's model, and its filter when the
    acceleration is estimated."""
    mu, K0, filter_mu = cfg.mu, cfg.K0, cfg.filter_mu
    if cfg.design == "rigid":
        # deflections frozen (delta = 0): K0 = B_rigid^-1 = the joint block
        # of M at the zero configuration (for flex2 rigid2 with the same
        # masses), and the rigid arm's filter rule
        n = plant.model.n_u
        K0 = np.asarray(plant.model.mass_matrix(
            np.zeros(plant.model.n_q)), float)[:n, :n]
        mu, filter_mu = cfg.rigid_design_mu()
    gravity_model = (model if cfg.gravity_compensation
                     and scenario.plant_params().gravity else None)
    controller = DynamicController(
        K1=cfg.K1, mu=mu, D1=cfg.D1, D0=cfg.D0, K0=K0, model=model,
        nominal_q=cfg.nominal_q, Td=cfg.Td, xi=cfg.xi, b1=cfg.b1, b0=cfg.b0,
        check_fast=cfg.design == "model", filter_mu=filter_mu,
        filter_d=cfg.filter_d, acceleration=cfg.acceleration,
        gravity_model=gravity_model,
        damping_floor=scenario.design.damping_floor,
        actuator_lag=scenario.actuators.lags(plant.model.n_u),
        observer=scenario.sensors.observer_spec(scenario.reference.target),
        **scenario.control.law_arguments())
    diff_filter = None
    if cfg.acceleration == "filter":
        from drake_flex.systems.filters import DifferentiatingFilter

        diff_filter = DifferentiatingFilter(
            plant.model.n_u, controller.design.filter_mu, cfg.filter_d,
            scenario.control.sample_period)
    return LawSystems(controller, diff_filter)


KIND = register_law(LawKind(
    name="dynamic", config=DynamicConfig, make=make,
    description="two-time-scale dynamic control (3.33-3.35) on y",
    defaults={"flex1": {"K1": [100.0], "D0": [0.0]},
              "flex2": {"K1": [100.0, 100.0], "D0": [0.0, 0.0]}},
    aliases={"rigid-dynamic": {"design": "rigid", "acceleration": "filter"}},
    label=lambda cfg: "rigid-dynamic" if cfg.design == "rigid"
    else "dynamic",
    target_poles=lambda cfg, n: reference_model_poles(cfg.Td, cfg.xi, n),
    adjust_plant=adjust_plant,
))

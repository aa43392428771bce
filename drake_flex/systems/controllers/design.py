"""The design rule of the dynamic controller, thesis (4.35)-(4.48).

The law mu^2 v'' + mu D1 v' + D0 v = K1 (F - yddot), u = K0 v acts on a
plant whose output gain is not one number: ydd responds to u with the
instantaneous gain B = H11 + psi H21 of (4.24) well above the bending
modes, but with the rigid-body gain M_jj^-1 (the joint block of M) below
the first one, where the deflections follow the joints quasi-statically.
For the rigid arm the two are the same, D^-1. For a flexible link with a
light hub they are not: eig(B M_jj) is 4.2 for flex1 and grows from 45
(1 mode) to about 580 (12 modes) for flex2, whose joint 2 drives a link
of 0.116 kg m^2 from a hub of 1.1e-4 kg m^2 (J1, at the elbow).

The rule, from the two time scales:

- slow motion (4.48): the reference model is realised where the loop gain
  is high, i.e. below the bending modes, so K0 = M_jj(q_nom) (the
  low-frequency inverse of the output gain; for the rigid arm D(q_nom) =
  B^-1, the thesis's K0 ~ B^-1). It satisfies Remark 4.2: K0 B has real
  eigenvalues lambda >= 1. D0 = 0 makes (4.48) the reference model itself
  and gives the integral action that absorbs gravity and constant
  disturbances without a model of either. K0 = B^-1 instead divides the
  slow loop gain by lambda (234 on flex2), which is what made the slow
  poles leave the reference model.
- the fast loop's lag: at low frequency e_F = (mu^2 v'' + mu D1 v')/K1
  ~ tau_f v' with tau_f = mu D1 / K1, so the output lags the reference
  model by about tau_f; D1 = 2 sqrt(K1) (critical damping of the unit-gain
  channel) gives tau_f = 2 mu / sqrt(K1). The thesis's mu = 0.01 is kept
  unless that lag exceeds ``TAU_F_MAX`` Td (flexible arms: mu is lowered to
  TAU_F_MAX Td sqrt(min K1) / 2, so K1 = 50 keeps the same 2 ms lag as
  K1 = 100).
- fast subsystem (4.38): its stiffness is K1 B K0, whose eigenvalues are
  K1 lambda; the channel with the largest lambda rings at
  sqrt(K1 lambda)/mu with damping 1/sqrt(lambda), so the acceleration
  estimate must be much faster than that. lambda grows with the number of
  modes, so the filter is chosen on the model refined to
  ``REFINE_MODES`` modes (the modes a truncated design model lacks): the
  largest filter_mu for which that closed loop is stable with the loop
  gain scaled by 1 / ``GAIN_MARGIN`` to ``GAIN_MARGIN``. For the rigid arm
  the rule stays mu / (2 sqrt(max K1)).

Where it stops holding: the filter is as fast as the ratio lambda demands
(flex2: about 5e5 rad/s, an idealised acceleration measurement), and a
non-collocated output (flex1 at alpha = 0.7) has pole-zero pairs above
the second mode in the wrong order, which only the beam's own damping
stabilises; ``required_damping`` gives the modal damping ratio a design
needs on the refined plant.
"""

from __future__ import annotations

from collections.abc import Sequence
import dataclasses
import math

import numpy as np

from drake_flex.systems.controllers.actuator_lag import check_lag
from drake_flex.systems.controllers.design_loop import (
    REFINE_MODES,
    at_rest,
    design_filter_mu,
    is_flexible,
    refined,
)
from drake_flex.systems.controllers.gains import as_gain_vector

MU_THESIS = 0.01
TAU_F_MAX = 2.0e-3  # the fast loop's lag, as a fraction of Td


@dataclasses.dataclass
class DynamicDesign:
    """The parameters of one dynamic controller and what they rest on."""

    K1: np.ndarray
    mu: float
    D1: np.ndarray
    D0: np.ndarray
    K0: np.ndarray
    filter_mu: float
    filter_d: float
    Td: float = 1.0
    xi: float = 1.0
    lam: np.ndarray | None = None  # eig(B K0), design model
    lam_refined: np.ndarray | None = None  # eig(B K0), refined model
    filter_on_refined: bool = True  # False: chosen on the design model
    sampled: object = None  # design_sampled.SampledDesign at a period

    @property
    def tau_f(self) -> np.ndarray:
        """The fast loop's lag mu D1 / K1 per channel [s]."""
        return self.mu * self.D1 / self.K1


def joint_inertia(model, q=None) -> np.ndarray:
    """M_jj(q): the joint block of the mass matrix, the inverse of the
    output's low-frequency (rigid-body) gain."""
    q = np.zeros(model.n_q) if q is None else np.asarray(q, float)
    n = model.n_u
    return np.asarray(model.mass_matrix(q), float)[:n, :n]


def gain_eigenvalues(model, K0: np.ndarray, q=None) -> np.ndarray:
    """eig(B(q) K0), sorted by real part: the fast subsystem's channel
    gains (4.38). Raises ValueError unless all have a positive real part
    (Remark 4.2: K0 nonsingular with K0 B positive definite)."""
    q = np.zeros(model.n_q) if q is None else np.asarray(q, float)
    B = np.asarray(model.output_gain(q), float)
    lam = np.linalg.eigvals(B @ K0)
    if not np.all(np.isfinite(lam)) or np.min(lam.real) <= 0.0:
        raise ValueError(
            "DynamicController.K0: eig(B K0) must have positive real parts "
            "(Remark 4.2: K0 nonsingular, K0 ~ B^-1 or M_jj), got "
            f"{np.round(np.sort_complex(lam), 4).tolist()}")
    return np.sort(lam.real)


def fast_subsystem_matrix(mu, D0, D1, K1, B, K0) -> np.ndarray:
    """State matrix of the fast subsystem (4.38) in v_bar = [v, v']."""
    n = len(K1)
    I, Z = np.eye(n), np.zeros((n, n))
    stiffness = np.diag(D0) + np.diag(K1) @ B @ K0
    return np.block([[Z, I], [-stiffness / mu**2, -np.diag(D1) / mu]])


def law_gains(K1, D1, D0, n: int):
    """(K1, D1, D0) of the law as vectors of size n, validated; D1 None is
    2 sqrt(K1), critical damping of the unit-gain fast channel."""
    K1v = as_gain_vector(K1, n, "K1")
    if np.any(K1v <= 0.0):
        raise ValueError(f"DynamicController.K1 must be > 0, got "
                         f"{K1v.tolist()}")
    D1v = 2.0 * np.sqrt(K1v) if D1 is None else as_gain_vector(D1, n, "D1")
    return K1v, D1v, as_gain_vector(D0, n, "D0")


def design_dynamic(model, K1: float | Sequence[float],
                   mu: float | None = None,
                   D1: float | Sequence[float] | None = None,
                   D0: float | Sequence[float] = 0.0, K0=None,
                   nominal_q=None, Td: float = 1.0, xi: float = 1.0,
                   filter_mu: float | None = None, filter_d: float = 1.0,
                   acceleration: str = "filter",
                   sample_period: float | None = None,
                   delay_periods: int = 0,
                   damping_floor: float | None = None,
                   actuator_lag=None, observer=None) -> DynamicDesign:
    """The rule of the module docstring; every argument given is kept.
    With a ``sample_period`` (and ``acceleration`` none) mu null is the
    smallest that gives the sampled loop its margins on the refined beam
    at ``damping_floor``, behind the actuators' ``actuator_lag``
    (design_sampled.design_mu, actuator_lag), the law reading the sensors
    through ``observer`` (a design_observed.ObserverSpec; None: the exact
    y and ydot)."""
    n = model.n_u
    K1v, D1v, D0v = law_gains(K1, D1, D0, n)
    q_nom = (np.zeros(model.n_q) if nominal_q is None
             else np.asarray(nominal_q, float))
    flexible = is_flexible(model)
    mu_free = mu is None
    if mu is None:
        mu = MU_THESIS
        if flexible:
            mu = min(mu, TAU_F_MAX * Td * math.sqrt(K1v.min()) / 2.0)
    K0m = (joint_inertia(model, q_nom) if K0 is None
           else np.array(np.atleast_2d(K0), dtype=float))
    if K0m.shape != (n, n):
        raise ValueError(f"DynamicController.K0 must be {n} x {n}, "
                         f"got {K0m.shape}")
    design = DynamicDesign(
        K1=K1v, mu=float(mu), D1=D1v, D0=D0v,
        K0=K0m, filter_mu=math.nan, filter_d=float(filter_d), Td=Td, xi=xi,
        lam=gain_eigenvalues(model, K0m, q_nom))
    fine = refined(model)
    q_fine = at_rest(fine, q_nom)
    design.lam_refined = gain_eigenvalues(fine, K0m, q_fine)
    if filter_mu is not None:
        design.filter_mu = float(filter_mu)
    if sample_period is not None and acceleration in ("none", "filter"):
        from drake_flex.systems.controllers import design_sampled

        floor = (design_sampled.DAMPING_FLOOR if damping_floor is None
                 else damping_floor)
        lag = check_lag(actuator_lag, n)
        loop_of = None
        if observer is not None:  # the law reads the sensors' observer
            from drake_flex.systems.controllers.design_observed import (
                trial_loops,
            )

            loop_of = trial_loops(model, observer.observer_map(
                model, sample_period, floor), lag, fine, floor)
        chosen, design.sampled = design_sampled.design_mu(
            design, fine, sample_period, delay_periods, floor, mu_free,
            acceleration, lag, loop_of)
        design.sampled.actuator_lag = None if lag is None else lag.tolist()
        design.sampled.observer = observer is not None
        design.mu, design.filter_mu = chosen.mu, chosen.filter_mu
        if acceleration == "filter":
            return design
    if filter_mu is not None:
        design.filter_mu = float(filter_mu)
    elif not flexible:
        design.filter_mu = design.mu / (2.0 * math.sqrt(K1v.max()))
    elif acceleration == "filter":
        try:
            design.filter_mu = design_filter_mu(design, fine, q_fine)
        except ValueError:  # a beam too lightly damped for any filter:
            # the design model's own modes (required_damping says more)
            design.filter_mu = design_filter_mu(design, model, q_nom)
            design.filter_on_refined = False
    else:
        design.filter_mu = design.mu / (2.0 * math.sqrt(K1v.max()))
    return design


# eig(B K0) growing more than this from half the refinement's modes to all
# of them: the refined model has not converged for the filter rule
GAIN_GROWTH = 2.0


def gain_growth_warning(design: DynamicDesign, model,
                        q=None) -> str | None:
    """A one-line warning when the filter rule's refined model has not
    converged: the largest eig(B K0) (the output's high-frequency gain)
    grows by more than GAIN_GROWTH from REFINE_MODES / 2 modes per link to
    REFINE_MODES. Then the rule's filter is set by the refinement's
    truncation, not by the arm (e.g. a flexible link carrying a joint,
    whose tip rotation answers the joint's moment ever faster in higher
    modes); None when it has converged, or on a rigid arm."""
    if not is_flexible(model) or design.lam_refined is None:
        return None
    half = refined(model, REFINE_MODES // 2)
    lam_half = gain_eigenvalues(half, design.K0, at_rest(half, q))
    growth = float(design.lam_refined[-1] / lam_half[-1])
    if growth <= GAIN_GROWTH:
        return None
    return (f"the output's high-frequency gain eig(B K0) grows with the "
            f"modes ({lam_half[-1]:.3g} with {REFINE_MODES // 2}, "
            f"{design.lam_refined[-1]:.3g} with {REFINE_MODES} per link): "
            f"a filter sized on the refined model (filter_mu = "
            f"{design.filter_mu:.3g} s) follows the refinement, not the "
            "arm; dynamic.acceleration: none avoids it")

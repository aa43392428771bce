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
import copy
import dataclasses
import math

import numpy as np
from pydrake.forwarddiff import jacobian

from drake_flex.controllers.gains import as_gain_vector

MU_THESIS = 0.01
TAU_F_MAX = 2.0e-3  # the fast loop's lag, as a fraction of Td
REFINE_MODES = 12
GAIN_MARGIN = 1.5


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

    @property
    def tau_f(self) -> np.ndarray:
        """The fast loop's lag mu D1 / K1 per channel [s]."""
        return self.mu * self.D1 / self.K1


def is_flexible(model) -> bool:
    """Whether ``model`` has deflection coordinates."""
    return model.n_q > model.n_u


def joint_inertia(model, q=None) -> np.ndarray:
    """M_jj(q): the joint block of the mass matrix, the inverse of the
    output's low-frequency (rigid-body) gain."""
    q = np.zeros(model.n_q) if q is None else np.asarray(q, float)
    n = model.n_u
    return np.asarray(model.mass_matrix(q), float)[:n, :n]


def refined(model, n_modes: int = REFINE_MODES):
    """The same flexible arm with ``n_modes`` modes (its own damping rule);
    the model itself when it is rigid or already has as many."""
    if not is_flexible(model) or model.n_modes >= n_modes:
        return model
    return type(model)(copy.deepcopy(model.params), n_modes)


def with_damping(model, zeta: float):
    """The same flexible arm with every mode damped by the ratio ``zeta``."""
    params = copy.deepcopy(model.params)
    params.beam.damping_ratios = [float(zeta)]
    return type(model)(params, model.n_modes)


def at_rest(model, q) -> np.ndarray:
    """The configuration of ``model`` with the joints of ``q`` (any model
    of the same arm) and no deflection."""
    out = np.zeros(model.n_q)
    if q is not None:
        out[:model.n_u] = np.asarray(q, float)[:model.n_u]
    return out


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


def linear_plant(model, q=None):
    """(A, B, S) of the arm linearised at rest at q (delta = 0): x = [q, v],
    xdot = A x + B u, y = S q (S = [I, psi]; I for the rigid arm).
    Gravity enters through the Jacobian of g(q)."""
    nq, n = model.n_q, model.n_u
    q = np.zeros(nq) if q is None else np.asarray(q, float)
    M = np.asarray(model.mass_matrix(q), float)
    stiffness = jacobian(lambda z: np.asarray(model.gravity(z)), q)
    E = np.zeros((nq, nq))
    if is_flexible(model):
        stiffness = stiffness + np.block([
            [np.zeros((n, n)), np.zeros((n, nq - n))],
            [np.zeros((nq - n, n)), model.K]])
        E[:n, :n] = np.diag(model.E1)
        E[n:, n:] = model.E2
        S = np.hstack([np.eye(n), model.psi()])
    else:
        S = np.eye(n)
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((nq, nq)), np.eye(nq)],
                  [-Minv @ stiffness, -Minv @ E]])
    Bu = np.vstack([np.zeros((nq, n)), Minv[:, :n]])
    return A, Bu, S


def closed_loop_matrix(design: DynamicDesign, model, q=None,
                       acceleration: str = "filter",
                       gain: float = 1.0, plant=None) -> np.ndarray:
    """State matrix of plant + dynamic controller (+ filter), linearised at
    rest at q, with the reference held; ``gain`` scales K0 (a gain
    margin); ``plant`` is ``linear_plant(model, q)`` when already at hand.
    States: plant [q, v], controller [v, v'], filter [y_hat, y_hat']."""
    A, Bu, S = plant if plant is not None else linear_plant(model, q)
    nq, n = model.n_q, model.n_u
    mu, K1, D1, D0 = design.mu, design.K1, design.D1, design.D0
    K0 = gain * design.K0
    Cy = np.hstack([S, np.zeros((n, nq))])  # y
    Cyd = np.hstack([np.zeros((n, nq)), S])  # ydot
    Cydd = S @ A[nq:]  # ydd = Cydd x + S (Bu u)[nq:]
    Dydd = S @ Bu[nq:] @ K0  # ydd's dependence on v
    A1d, A0d = 2.0 * design.xi / design.Td, 1.0 / design.Td**2
    F = -A1d * Cyd - A0d * Cy  # F's dependence on the plant state
    nf = 2 * n if acceleration == "filter" else 0
    N = 2 * nq + 2 * n + nf
    Acl = np.zeros((N, N))
    p, c, f = slice(0, 2 * nq), slice(2 * nq, 2 * nq + n), 2 * nq + n
    cd = slice(f, f + n)
    Acl[p, p] = A
    Acl[p, c] = Bu @ K0
    Acl[c, cd] = np.eye(n)
    rows = cd
    K1m, D1m, D0m = np.diag(K1), np.diag(D1), np.diag(D0)
    # mu^2 v'' = K1 (F - ydd_hat) - mu D1 v' - D0 v
    Acl[rows, p] = K1m @ F / mu**2
    Acl[rows, cd] = -D1m / mu
    Acl[rows, c] = -D0m / mu**2
    if acceleration == "filter":
        fy = slice(f + n, f + 2 * n)
        fyd = slice(f + 2 * n, f + 3 * n)
        fm, d = design.filter_mu, design.filter_d
        # y_hat'' = (y - 2 mu_f d y_hat' - y_hat) / mu_f^2 = ydd_hat
        Acl[fy, fyd] = np.eye(n)
        Acl[fyd, p] = Cy / fm**2
        Acl[fyd, fy] = -np.eye(n) / fm**2
        Acl[fyd, fyd] = -2.0 * d * np.eye(n) / fm
        Acl[rows, :] -= K1m @ Acl[fyd, :] / mu**2
    else:
        Acl[rows, p] -= K1m @ Cydd / mu**2
        Acl[rows, c] -= K1m @ Dydd / mu**2
    return Acl


def max_real_part(design: DynamicDesign, model, q=None,
                  acceleration: str = "filter", gain: float = 1.0,
                  plant=None) -> float:
    """The largest real part of the linearised closed loop's poles."""
    Acl = closed_loop_matrix(design, model, q, acceleration, gain, plant)
    return float(np.max(np.linalg.eigvals(Acl).real))


def _stable_with_margin(design, model, q, plant) -> bool:
    return all(max_real_part(design, model, q, "filter", g, plant) < 0.0
               for g in (1.0 / GAIN_MARGIN, 1.0, GAIN_MARGIN))


def design_filter_mu(design: DynamicDesign, model, q=None,
                     lo: float = 1e-7, hi: float = 1e-1) -> float:
    """The largest filter_mu (slowest filter) for which the loop on
    ``model`` is stable for the loop gain scaled by 1/GAIN_MARGIN to
    GAIN_MARGIN: halving from ``hi`` to the first stable value, then
    bisection on log(filter_mu) to 2%."""
    trial = dataclasses.replace(design)
    plant = linear_plant(model, q)  # the same for every filter tried

    def ok(fm: float) -> bool:
        trial.filter_mu = fm
        return _stable_with_margin(trial, model, q, plant)

    upper = hi
    while not ok(upper / 2.0):
        upper /= 2.0
        if upper < lo:
            raise ValueError(
                "no differentiating filter down to filter_mu = "
                f"{lo:g} stabilises this dynamic-controller design; use "
                "acceleration: exact, or a smaller K1 or a larger mu")
    lower = upper / 2.0
    if upper == hi and ok(hi):
        return hi
    while math.log(upper / lower) > 0.02:
        mid = math.sqrt(lower * upper)
        lower, upper = (mid, upper) if ok(mid) else (lower, mid)
    return lower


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
                   acceleration: str = "filter") -> DynamicDesign:
    """The rule of the module docstring; every argument given is kept."""
    n = model.n_u
    K1v, D1v, D0v = law_gains(K1, D1, D0, n)
    q_nom = (np.zeros(model.n_q) if nominal_q is None
             else np.asarray(nominal_q, float))
    flexible = is_flexible(model)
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


def required_damping(design: DynamicDesign, model, q=None,
                     acceleration: str = "filter", hi: float = 0.5,
                     tol: float = 1e-4) -> float:
    """The smallest modal damping ratio (every mode of ``model``, usually
    the refined plant) for which the closed loop is stable: 0 when the
    undamped beam is; ``inf`` when even ``hi`` is not enough."""
    if not is_flexible(model):
        return 0.0

    def ok(zeta: float) -> bool:
        plant = with_damping(model, zeta)
        return max_real_part(design, plant, q, acceleration) < 0.0

    if ok(0.0):
        return 0.0
    if not ok(hi):
        return math.inf
    lo = 0.0
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    return hi


def modal_damping_ratios(model) -> np.ndarray:
    """zeta_i = E2_ii / (2 omega_i (M_dd)_ii) of a flexible model."""
    link = model.link
    return np.diag(model.E2) / (2.0 * link.omega * np.diag(link.M_dd))


def damping_warning(design: DynamicDesign, plant_model) -> str | None:
    """A one-line warning when the design is unstable on the plant refined
    to REFINE_MODES modes with the plant's own damping (the modes a
    truncated plant leaves out would go unstable), with the modal damping
    ratio it needs; None when it is stable there."""
    if not is_flexible(plant_model):
        return None
    fine = refined(plant_model)
    if max_real_part(design, fine, at_rest(fine, None)) < 0.0:
        return None
    need = required_damping(design, fine)
    have = float(np.min(modal_damping_ratios(plant_model)))
    needs = ("no modal damping up to 50% makes it stable" if
             math.isinf(need) else f"it needs a modal damping ratio of at "
             f"least {100 * need:.2f}%")
    return (f"the dynamic design is unstable on this beam refined to "
            f"{fine.n_modes} modes: {needs} (this beam's smallest: "
            f"{100 * have:.2f}%); see --poles")

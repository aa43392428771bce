"""The dynamic law's closed loop as numpy matrices, for its design rule
(drake_flex.systems.controllers.design): the plant linearised at rest, the law
and the differentiating filter, on the design model or on a model refined
to more modes; the filter search and the damping a design needs."""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

import numpy as np
from pydrake.forwarddiff import jacobian

if TYPE_CHECKING:
    from drake_flex.systems.controllers.design import DynamicDesign

REFINE_MODES = 12
GAIN_MARGIN = 1.5


def is_flexible(model) -> bool:
    """Whether ``model`` has deflection coordinates."""
    return model.n_q > model.n_u


def refined(model, n_modes: int = REFINE_MODES):
    """The same flexible arm with ``n_modes`` modes (its own damping rule);
    the model itself when it is rigid or already has as many."""
    if not is_flexible(model) or model.modes_per_link >= n_modes:
        return model
    return model.with_modes(n_modes)


def with_damping(model, zeta: float):
    """The same flexible arm with every mode damped by the ratio ``zeta``."""
    return model.with_damping_ratio(zeta)


def at_rest(model, q) -> np.ndarray:
    """The configuration of ``model`` with the joints of ``q`` (any model
    of the same arm) and no deflection."""
    out = np.zeros(model.n_q)
    if q is not None:
        out[:model.n_u] = np.asarray(q, float)[:model.n_u]
    return out


def static_gravity_torque(model, y, sag_constants=None):
    """g_joints of ``model`` at the static configuration whose output is
    y: the beam's sag delta from K delta = -g_delta(q) and q_joints =
    y - psi delta (two fixed-point passes from delta = 0, exact to second
    order in the sag); ``sag_constants`` (K^-1, psi) of a flexible model,
    computed once by its caller."""
    n = model.n_u
    q = np.concatenate([y, np.zeros(model.n_q - n)])
    if model.n_q > n:
        K_inv, psi = sag_constants
        for _ in range(2):
            delta = -K_inv @ np.asarray(model.gravity(q))[n:]
            q = np.concatenate([y - psi @ delta, delta])
    return np.asarray(model.gravity(q))[:n]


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
                "acceleration: none, or a smaller K1 or a larger mu")
    lower = upper / 2.0
    if upper == hi and ok(hi):
        return hi
    while math.log(upper / lower) > 0.02:
        mid = math.sqrt(lower * upper)
        lower, upper = (mid, upper) if ok(mid) else (lower, mid)
    return lower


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


def damping_warning(design: DynamicDesign, plant_model,
                    acceleration: str = "filter") -> str | None:
    """A one-line warning when the design (with its ``acceleration``) is
    unstable on the plant refined to REFINE_MODES modes with the plant's
    own damping (the modes a truncated plant leaves out would go
    unstable), with the modal damping ratio it needs; None when it is
    stable there."""
    if not is_flexible(plant_model):
        return None
    fine = refined(plant_model)
    if max_real_part(design, fine, at_rest(fine, None), acceleration) < 0.0:
        return None
    need = required_damping(design, fine, acceleration=acceleration)
    have = float(np.min(plant_model.modal_damping_ratios()))
    needs = ("no modal damping up to 50% makes it stable" if
             math.isinf(need) else f"it needs a modal damping ratio of at "
             f"least {100 * need:.2f}%")
    return (f"the dynamic design is unstable on this beam refined to "
            f"{fine.modes_per_link} modes: {needs} (this beam's smallest: "
            f"{100 * have:.2f}%); see --poles")

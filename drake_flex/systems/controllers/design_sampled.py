"""The dynamic law's sampled-data loop as numpy matrices, for its design
rule at a sample period (drake_flex.systems.controllers.design): the arm
linearised at rest and discretised exactly with its torque held (zero-
order hold), the law (3.33) integrated once on [v, z] and discretised as
its sampled form runs it (drake_flex.systems.sampling), an optional
computation delay of one period; the loop's poles (``sampled_poles``)
and its margins loop at a time at each actuator input (``margins``).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_flex.systems.controllers import fast_lag
from drake_flex.systems.controllers.actuator_lag import behind_actuators, place
from drake_flex.systems.controllers.design_loop import (
    linear_plant,
    with_damping,
)
from drake_flex.systems.controllers.design_margins import (
    Margins,
    channel_margins,
    frequency_grid,
    margins,
    return_ratio,
)
from drake_flex.systems.controllers.sampled_record import (
    GAIN_MARGIN_DB,
    PHASE_MARGIN_DEG,
    SampledDesign,
)
from drake_flex.systems.sampling import zoh_gamma


def zoh(A: np.ndarray, B: np.ndarray, h: float):
    """(Phi, Gamma B) of x' = A x + B u with u held over h: Phi = e^(A h)
    = I + Gamma A (drake_flex.systems.sampling.zoh_gamma)."""
    gamma = zoh_gamma(A, h)
    return np.eye(A.shape[0]) + gamma @ A, gamma @ B


def law_matrices(design, S: np.ndarray, nq: int):
    """(Ac, Bc, Cc) of the law integrated once, x_c = [v, z], reading the
    plant's state [q, v_p] through y = S q, ydot = S v_p (reference held):
    x_c' = Ac x_c + Bc x_p, u = Cc x_c."""
    n, mu = design.K1.size, design.mu
    K1, D1, D0 = (np.diag(design.K1), np.diag(design.D1),
                  np.diag(design.D0))
    A1d, A0d = 2.0 * design.xi / design.Td, 1.0 / design.Td**2
    Z, I, Zp = np.zeros((n, n)), np.eye(n), np.zeros((n, nq))
    Ac = np.block([[-D1 / mu, -I / mu**2], [D0, Z]])
    Bc = np.block([[Zp, -K1 @ S / mu**2],
                   [A0d * K1 @ S, A1d * K1 @ S]])
    Cc = np.hstack([design.K0, Z])
    return Ac, Bc, Cc


@dataclasses.dataclass
class SampledLoop:
    """The loop's one-period map: z[k+1] = M z[k] + G d[k], o[k] = H z[k],
    with d a torque added at the actuator inputs and o the law's torque
    (so the loop closes as d = o, and L = -H (zI - M_open)^-1 G)."""

    M_open: np.ndarray  # the loop open at every input
    G: np.ndarray
    H: np.ndarray
    period: float
    # the states that start where the arm's joints do (an observer's
    # estimate of them), for a step response (fast_lag.loop_deviation)
    estimate_rows: np.ndarray | None = None
    # the same loop on beams damped otherwise, judged with it (the worst)
    others: tuple = ()

    @property
    def M(self) -> np.ndarray:
        """The closed loop's one-period map."""
        return self.M_open + self.G @ self.H

    def poles(self) -> np.ndarray:
        return np.linalg.eigvals(self.M)

    def spectral_radius(self) -> float:
        return float(np.max(np.abs(self.poles())))


def controller_map(design, S: np.ndarray, nq: int, period: float,
                   acceleration: str = "none"):
    """(Mkk, Mkp, Ck) of the digital controller's one-period map,
    x_k[k+1] = Mkk x_k[k] + Mkp x_p[k], u = Ck x_k, as the sampled systems
    run it. ``none``: x_k = [v, z], the law integrated once. ``filter``:
    x_k = [v, v', y_hat, y_hat'], the law (3.33) reading y, ydot and the
    filter's yddot_hat = (y_hat'[k+1] - y_hat'[k]) / h (its mean over the
    period, drake_flex.systems.filters) at the sample, each discretised on
    its own with its inputs held (the filter and the law update from the
    same sample)."""
    if acceleration == "none":
        Ac, Bc, Cc = law_matrices(design, S, nq)
        Phic, Gc = zoh(Ac, Bc, period)
        return Phic, Gc, Cc
    n, mu, fm, d = design.K1.size, design.mu, design.filter_mu, \
        design.filter_d
    K1, D1, D0 = (np.diag(design.K1), np.diag(design.D1),
                  np.diag(design.D0))
    A1d, A0d = 2.0 * design.xi / design.Td, 1.0 / design.Td**2
    Z, I, Zp = np.zeros((n, n)), np.eye(n), np.zeros((n, nq))
    Cy, Cyd = np.hstack([S, Zp]), np.hstack([Zp, S])
    Af = np.block([[Z, I], [-I / fm**2, -2.0 * d * I / fm]])
    Phif, Gf = zoh(Af, np.vstack([Z, I / fm**2]) @ Cy, period)
    Hf = (Phif - np.eye(2 * n))[n:] / period  # yddot_hat: x_f part
    Hp = Gf[n:] / period  # and the plant's (through y)
    Ac = np.block([[Z, I], [-D0 / mu**2, -D1 / mu]])
    F = -A1d * Cyd - A0d * Cy
    Bp = np.vstack([np.zeros((n, 2 * nq)), K1 @ (F - Hp) / mu**2])
    Bf = np.vstack([np.zeros((n, 2 * n)), -K1 @ Hf / mu**2])
    Phic, G = zoh(Ac, np.hstack([Bp, Bf]), period)
    Mkk = np.block([[Phic, G[:, 2 * nq:]], [np.zeros((2 * n, 2 * n)), Phif]])
    Mkp = np.vstack([G[:, :2 * nq], Gf])
    return Mkk, Mkp, np.hstack([design.K0, Z, Z, Z])


def sampled_loop(design, model, period: float, delay_periods: int = 0,
                 q=None, plant=None, acceleration: str = "none",
                 lag: np.ndarray | None = None) -> SampledLoop:
    """The arm (``model`` linearised at rest at q) and the law sampled every
    ``period`` s, the torque ``delay_periods`` (0 or 1) samples late and
    reaching each joint through its actuator's ``lag`` (actuator_lag).
    States: plant [q, v], the controller's (``controller_map``), with a
    delay the torque held, and the lagged joints' torques."""
    A, Bu, S = plant if plant is not None else linear_plant(model, q)
    nq, n = model.n_q, model.n_u
    A, Bu, m = behind_actuators(A, Bu, lag)
    Phi, Gp = zoh(A, Bu, period)
    Mkk, Mkp, Ck = controller_map(design, S, nq, period, acceleration)
    nx, nc = 2 * nq, Mkk.shape[0]
    N = nx + nc + (n if delay_periods else 0) + m
    M, G, H = np.zeros((N, N)), np.zeros((N, n)), np.zeros((n, N))
    p, c = slice(0, nx), slice(nx, nx + nc)
    place(M, G, Phi, Gp, nx, m)
    M[c, p], M[c, c] = Mkp, Mkk
    if delay_periods:
        w = slice(nx + nc, nx + nc + n)
        M[w, c] = Ck  # the torque computed now, applied next period
        H[:, w] = np.eye(n)
    else:
        H[:, c] = Ck
    return SampledLoop(M, G, H, period)


DAMPING_FLOOR = 0.005  # the modal damping a design must survive
MU_MAX = 2.0  # the slowest fast loop tried [s]
MU_STEPS = 24  # mu candidates from the continuous rule's to MU_MAX


def with_lag(design, found: SampledDesign, loop: SampledLoop,
             S: np.ndarray, acceleration: str = "none") -> SampledDesign:
    """``found`` with the lag of ``design``'s fast loop, the deviation it
    leaves after settling (``fast_lag.loop_deviation`` of ``loop``, the
    sampled loop whose plant output is y = S q) and the fastest Td it
    follows within 1e-3 rad (deviation and Td in proportion), its report
    when too slow. The lag is tau_f; with ``acceleration`` filter,
    tau_f - 2 d mu_f: the law acts on yddot_hat ~ yddot (1 - 2 d mu_f s),
    so the fast loop's ydd + tau_f yddd = F becomes ydd + (tau_f - 2 d
    mu_f) yddd = F."""
    lag = float(np.max(design.tau_f))
    if acceleration == "filter":
        lag = abs(lag - 2.0 * design.filter_d * design.filter_mu)
    n, nq = S.shape
    y_rows = np.zeros((n, loop.M.shape[0]))
    y_rows[:, :nq] = S
    filter_rows = (2 * nq + 2 * n + np.arange(n) if acceleration == "filter"
                   else np.zeros(0, int))
    if loop.estimate_rows is not None:  # an observer's joints start there
        filter_rows = np.r_[filter_rows, loop.estimate_rows]
    found.lag = lag
    found.settled_deviation = fast_lag.loop_deviation(
        loop.M, loop.period, y_rows, filter_rows, design.Td, design.xi)
    tol = fast_lag.TRACKING_TOLERANCE
    found.fastest_Td = design.Td * found.settled_deviation / tol
    found.report = found.report or fast_lag.lag_report(
        lag, design.Td, found.settled_deviation)
    return found


FILTER_RATIOS = (1.0, 2.0, 4.0, 8.0)  # filter's 1 / mu_f over sqrt(K1) / mu
# the fastest filter a period h carries: 1 / mu_f <= FILTER_SAMPLES / h. A
# faster one settles within a period on the held y, its yhat' stays near
# zero and yddot_hat with it: the loop is stable but the law sees no
# acceleration and the slow motion is not the reference model
FILTER_SAMPLES = 0.5


def _candidates(design, search: bool, acceleration: str, period: float):
    """(mu, filter_mu) pairs, slowest fast loop last; the filter from
    FILTER_RATIOS times the fast loop's sqrt(max K1) / mu unless given,
    no faster than FILTER_SAMPLES / period, and that fastest filter
    (where a ratio asks for a faster one, it instead)."""
    mus = (np.geomspace(design.mu, max(MU_MAX, design.mu), MU_STEPS)
           if search else [design.mu])
    fastest = period / FILTER_SAMPLES
    for mu in mus:
        if acceleration != "filter" or np.isfinite(design.filter_mu):
            yield float(mu), design.filter_mu
            continue
        filters = {max(float(mu / (c * np.sqrt(design.K1.max()))), fastest)
                   for c in FILTER_RATIOS} | {fastest}
        for filter_mu in sorted(filters, reverse=True):
            yield float(mu), filter_mu


def margin_score(found: Margins) -> float:
    """The worst margin in units of the one required."""
    return min(float(np.min(found.phase_deg)) / PHASE_MARGIN_DEG,
               float(np.min(found.gain_db)) / GAIN_MARGIN_DB)


def design_mu(design, fine, period: float, delay_periods: int,
              damping_floor: float = DAMPING_FLOOR, search: bool = True,
              acceleration: str = "none", lag: np.ndarray | None = None,
              loop_of=None) -> tuple[object, SampledDesign]:
    """The design with the smallest mu, from the continuous rule's
    ``design.mu`` up to MU_MAX on a logarithmic grid (with ``acceleration``
    filter, and filter_mu not given, each with the filters of
    FILTER_RATIOS), whose sampled loop on ``fine`` (the arm refined, every
    mode damped at ``damping_floor``) is stable with GAIN_MARGIN_DB and
    PHASE_MARGIN_DEG at every actuator input. When none is: the stable
    one whose worst margin, in units of the one required (dB /
    GAIN_MARGIN_DB or deg / PHASE_MARGIN_DEG), is the largest, and a
    one-line report (or ``design`` itself when none is stable).
    ``search`` False: mu is ``design.mu``. ``lag``: the actuators'
    (actuator_lag), in every loop judged. ``loop_of(trial, arm, period,
    delay, plant, acceleration)``: the loop judged instead of sampled_loop
    (design_observed.trial_loops: the law reading an observer)."""
    flexible = fine.n_q > fine.n_u
    plant_model = with_damping(fine, damping_floor) if flexible else fine
    plant = linear_plant(plant_model, None)
    best = None
    for mu, filter_mu in _candidates(design, search, acceleration,
                                     period):
        trial = dataclasses.replace(design, mu=mu, filter_mu=filter_mu)
        loop = (loop_of(trial, plant_model, period, delay_periods, plant,
                        acceleration) if loop_of is not None else
                sampled_loop(trial, plant_model, period, delay_periods,
                             plant=plant, acceleration=acceleration, lag=lag))
        if any(one.spectral_radius() >= 1.0 for one in (loop, *loop.others)):
            continue
        found = margins(loop)
        if loop.others:  # the worst over them, unless it cannot count
            if best is not None and margin_score(found) <= best[0] and \
                    not found.meets(GAIN_MARGIN_DB, PHASE_MARGIN_DEG):
                continue
            found = min((found, *map(margins, loop.others)),
                        key=margin_score)
        if found.meets(GAIN_MARGIN_DB, PHASE_MARGIN_DEG):
            return trial, with_lag(trial, SampledDesign(
                period, delay_periods, damping_floor, found, True), loop,
                plant[2], acceleration)
        worst = margin_score(found)
        if best is None or worst > best[0]:
            best = (worst, trial, found, loop)
    where = (f"at a period of {period:g} s (delay {delay_periods}) on the "
             f"beam refined to {fine.modes_per_link} modes at "
             f"{100 * damping_floor:g}"
             f"{f'-{400 * damping_floor:g}' if loop_of and flexible else ''}% "
             "damping")
    if lag is not None:
        where += f" behind a torque lag of {1e3 * lag.max():.3g} ms"
    if loop_of is not None:
        where += ", reading its sensors through the observer"
    tried = (f"no mu up to {MU_MAX:g} s" if search
             else f"mu = {design.mu:.3g} s")
    if acceleration == "filter":
        tried += " with its differentiating filter"
    if best is None:
        if acceleration == "filter" and not np.isfinite(design.filter_mu):
            design = dataclasses.replace(design, filter_mu=float(
                design.mu / (FILTER_RATIOS[1] * np.sqrt(design.K1.max()))))
        return design, SampledDesign(
            period, delay_periods, damping_floor, None, False,
            f"{tried} keeps the dynamic loop stable {where}" if search
            else f"{tried} leaves the dynamic loop unstable {where}")
    _, trial, found, loop = best
    return trial, with_lag(trial, SampledDesign(
        period, delay_periods, damping_floor, found, False,
        f"{tried} {'gives' if search else 'falls short of'} "
        f"{GAIN_MARGIN_DB:g} dB and {PHASE_MARGIN_DEG:g} deg "
        f"{where}; mu = {trial.mu:.3g} s has {np.min(found.gain_db):.1f} dB"
        f" and {np.min(found.phase_deg):.1f} deg"), loop, plant[2],
        acceleration)


__all__ = ["DAMPING_FLOOR", "GAIN_MARGIN_DB", "PHASE_MARGIN_DEG", "Margins",
           "SampledDesign", "SampledLoop", "channel_margins", "design_mu",
           "frequency_grid", "law_matrices", "margins", "return_ratio",
           "sampled_loop", "with_damping", "with_lag", "zoh"]

"""Computed torque at a sample period: its sampled loop's margins on the
beam refined to 12 modes at a modal damping floor, as the dynamic rule
checks its own (design_sampled), and a one-line report when they fall
short of 6 dB and 30 degrees.

Linearised at rest, computed torque is a static state feedback
u = K x_law (Drake's linearisation of the continuous law about its
input at rest: K = du/dx). On the refined beam the law reads the modes
it models: x_law = P x, the joints and each flexible link's first modes
(the same shapes in both models). Sampled with the torque held (and
``delay_periods`` late), the loop's one-period map is

    x[k+1] = e^(A h) x[k] + Gamma B u[k],   u[k] = K P x[k]

(design_sampled.SampledLoop, its margins loop at a time at each
actuator input). The law inverts the output's dynamics, u = B^-1 (v -
a(x)), so its loop gain at the bending modes is set by B^-1 and a(x),
not by kp and kd: slower error dynamics do not buy margins there.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.systems.primitives import Linearize

from drake_flex.systems.controllers.actuator_lag import (
    behind_actuators,
    place,
)
from drake_flex.systems.controllers.design_loop import (
    is_flexible,
    linear_plant,
    refined,
    with_damping,
)
from drake_flex.systems.controllers.design_margins import margins
from drake_flex.systems.controllers.design_sampled import (
    DAMPING_FLOOR,
    GAIN_MARGIN_DB,
    PHASE_MARGIN_DEG,
    SampledDesign,
    SampledLoop,
    margin_score,
    zoh,
)


@dataclasses.dataclass
class CtDesign:
    """A sampled computed-torque law's gains and its margins' check."""

    kp: np.ndarray
    kd: np.ndarray
    sampled: SampledDesign


def ct_gain(law) -> np.ndarray:
    """K = du/dx of the continuous computed-torque law ``law`` (a
    ComputedTorqueController) at rest at zero with a zero reference."""
    model = law.model
    context = law.CreateDefaultContext()
    law.get_input_port(0).FixValue(context, np.zeros(2 * model.n_q))
    law.get_input_port(1).FixValue(context, np.zeros(3 * model.n_u))
    linear = Linearize(law, context,
                       input_port_index=law.get_input_port(0).get_index(),
                       output_port_index=law.get_output_port(0).get_index())
    return np.asarray(linear.D())


def projection(law_model, fine) -> np.ndarray:
    """P: the law model's state [q, v] from the refined model's: the
    joints, then each flexible link's first modes."""
    n, nq_l, nq_f = law_model.n_u, law_model.n_q, fine.n_q
    rows = list(range(n))
    cols = list(range(n))
    if is_flexible(law_model):
        for (_, _, mine), (_, _, theirs) in zip(
                law_model.flexible_links, fine.flexible_links, strict=True):
            count = mine.stop - mine.start
            rows += [n + mine.start + i for i in range(count)]
            cols += [n + theirs.start + i for i in range(count)]
    P = np.zeros((2 * nq_l, 2 * nq_f))
    for r, c in zip(rows, cols, strict=True):
        P[r, c] = P[nq_l + r, nq_f + c] = 1.0
    return P


def ct_loop(K: np.ndarray, fine, P: np.ndarray, period: float,
            delay_periods: int, plant=None,
            lag: np.ndarray | None = None) -> SampledLoop:
    """The sampled loop of the module doc on the refined model ``fine``,
    the torque reaching each joint through its actuator's ``lag``
    (actuator_lag: the lagged joints' torques the last states)."""
    A, Bu, _ = plant if plant is not None else linear_plant(fine)
    nx, n = A.shape[0], Bu.shape[1]
    A, Bu, m = behind_actuators(A, Bu, lag)
    Phi, Gp = zoh(A, Bu, period)
    N = nx + (n if delay_periods else 0) + m
    M, G, H = np.zeros((N, N)), np.zeros((N, n)), np.zeros((n, N))
    place(M, G, Phi, Gp, nx, m)
    if delay_periods:
        M[nx:nx + n, :nx] = K @ P  # computed now, applied next period
        H[:, nx:nx + n] = np.eye(n)
    else:
        H[:, :nx] = K @ P
    return SampledLoop(M, G, H, period)


def check_ct(law, period: float, delay_periods: int,
             damping_floor: float | None = None,
             lag: np.ndarray | None = None,
             observer=None) -> SampledDesign:
    """The margins of ``law`` (computed torque with its kp, kd) sampled
    at ``period`` on its model refined to 12 modes at ``damping_floor``,
    behind the actuators' ``lag`` (actuator_lag), reading the sensors
    through ``observer`` (a design_observed.ObserverSpec; None: the exact
    state), and the report when they fall short."""
    if damping_floor is None:
        damping_floor = DAMPING_FLOOR
    model = law.model
    K = ct_gain(type(law)(model, kp=law.kp, kd=law.kd,  # continuous
                          _checked=True))
    fine = refined(model)
    if is_flexible(fine):
        fine = with_damping(fine, damping_floor)
    spread = ""  # with an observer: the other dampings judged too
    if observer is not None and is_flexible(fine):
        spread = f"-{400 * damping_floor:g}"
    where = (f"at a period of {period:g} s (delay {delay_periods}) on the "
             f"beam refined to {fine.modes_per_link} modes at "
             f"{100 * damping_floor:g}{spread}% damping")
    if lag is not None:
        where += f" behind a torque lag of {1e3 * lag.max():.3g} ms"
    if observer is None:
        loop = ct_loop(K, fine, projection(model, fine), period,
                       delay_periods, lag=lag)
    else:  # a static gain on the observer's estimate
        from drake_flex.systems.controllers.design_observed import (
            observed_arms,
            observed_loops,
        )

        n = model.n_u
        loop = observed_loops(
            (np.zeros((0, 0)), np.zeros((0, 2 * model.n_q)),
             np.zeros((n, 0)), K), observed_arms(refined(model),
                                                 damping_floor),
            observer.observer_map(model, period, damping_floor), period,
            delay_periods, lag)
        where += ", reading its sensors through the observer"
    loops = (loop, *loop.others)
    if any(one.spectral_radius() >= 1.0 for one in loops):
        return SampledDesign(period, delay_periods, damping_floor, None,
                             False, f"computed torque's sampled loop is "
                             f"unstable {where}")
    found = min(map(margins, loops), key=margin_score)  # the worst
    if found.meets(GAIN_MARGIN_DB, PHASE_MARGIN_DEG):
        return SampledDesign(period, delay_periods, damping_floor, found,
                             True)
    return SampledDesign(
        period, delay_periods, damping_floor, found, False,
        f"computed torque's sampled loop has {np.min(found.gain_db):.1f} dB"
        f" and {np.min(found.phase_deg):.1f} deg {where}, short of "
        f"{GAIN_MARGIN_DB:g} dB and {PHASE_MARGIN_DEG:g} deg")


__all__ = ["CtDesign", "check_ct", "ct_gain", "ct_loop", "projection"]

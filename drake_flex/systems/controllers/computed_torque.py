"""Computed torque (input-output linearization), thesis eq. (3.10)-(3.12)
on the joints of a rigid arm and (4.9)-(4.11) on the redefined output
y = q + psi(alpha) delta of a flexible arm.

With ydd = a(x) + B(x) u (rigid: a = -D^-1 (C qd + g), B = D^-1; flexible:
(4.23)-(4.25) with the corrected a of design 3.6), the law

    u = B^-1 (v - a),   v = rddot + Kd (rdot - ydot) + Kp (r - y)

makes the output error obey e'' + Kd e' + Kp e = 0 exactly on the model
(3.13, 3.16 with Kp = lambda^2, Kd = 2 xi lambda). On a flexible arm the
remaining (zero) dynamics must be stable: the controller refuses an alpha
at or above its model's alpha*.
"""

from collections.abc import Sequence
import math

import numpy as np
from pydrake.systems.framework import LeafSystem_

from drake_flex.base.linalg import solve_small
from drake_flex.systems.controllers.actuator_lag import check_lag
from drake_flex.systems.controllers.gains import as_gain_vector
from drake_flex.systems.documented import template_system
from drake_flex.systems.sampling import LawOutput, Sampling, check_sampling


def check_minimum_phase(model) -> None:
    """Raise ValueError when a flexible link's alpha is at or above its
    alpha* (the others at the model's alpha): the zero dynamics (design
    3.5) would not be stable. Each link's scan stops at its own alpha."""
    if model.n_q == model.n_u:
        return
    from drake_flex.models.zero_dynamics import alpha_star, is_minimum_phase

    links = model.flexible_links
    for j, _, _ in links:
        alpha = float(model.alpha[j])
        a_star = alpha_star(model, damped=True, alpha_max=alpha, link=j)
        if math.isinf(a_star) and not is_minimum_phase(model, alpha,
                                                       link=j):
            a_star = alpha_star(model, damped=True, link=j)  # just below
        if not alpha < a_star:
            which = f" of link {j + 1}" if len(links) > 1 else ""
            raise ValueError(
                f"ComputedTorqueController: alpha{which} = {alpha:g} is at "
                f"or above alpha* = {a_star:.4f} of this model: the zero "
                f"dynamics are unstable; choose alpha in [0, {a_star:.4f})"
            )


@template_system("ComputedTorqueController_", __name__)
def ComputedTorqueController_(T):
    """Computed torque on a model's controlled output.

    ``model`` is a plant's ``model`` (or a deliberately different one, for
    robustness studies). Inputs: ``estimated_state`` (the model's full
    state, 2 n_q), ``reference`` = [r, rdot, rddot] (3n). Output:
    ``actuation`` (n).

    Args:
        model: the model of the law (``output_dynamics``); a flexible
            model's alpha must lie below alpha* (ValueError otherwise).
        kp: error-dynamics stiffness [1/s^2], a scalar or one per joint.
        kd: error-dynamics damping [1/s], likewise.
        sample_period: the digital law's period h [s] (None:
            continuous): the torque is computed at the samples and held
            (drake_flex.systems.sampling).
        delay_periods: the samples by which it is applied late.
        damping_floor: with a period, the modal damping of the refined
            beam its margins are checked on (ct_sampled; null: 0.5%);
            ``design.sampled`` holds what that check found.
        actuator_lag: each joint's torque lag behind u [s] in that check
            (actuator_lag; null: ideal torque).
        observer: the sensors and observer the law reads through in that
            check (design_observed.ObserverSpec; null: the exact state).
    """

    class Impl(Sampling, LeafSystem_[T]):
        def _construct(
            self,
            model,
            kp: float | Sequence[float] = 400.0,
            kd: float | Sequence[float] = 28.0,
            sample_period: float | None = None,
            delay_periods: int = 0,
            damping_floor: float | None = None,
            actuator_lag: float | Sequence[float] | None = None,
            observer=None,
            converter=None,
            _checked: bool = False,
        ):
            LeafSystem_[T].__init__(self, converter=converter)
            sample_period, delay_periods = check_sampling(
                "ComputedTorqueController", sample_period, delay_periods)
            if not _checked:  # a scalar-converted copy was checked already
                check_minimum_phase(model)
            n = model.n_u
            self.model = model
            self.num_joints = n
            self.kp = as_gain_vector(kp, n, "kp")
            self.kd = as_gain_vector(kd, n, "kd")
            self.DeclareVectorInputPort("estimated_state", 2 * model.n_q)
            self.DeclareVectorInputPort("reference", 3 * n)
            self.declare_law(T, 0, [LawOutput(
                "actuation", n, self.actuation_value)], None,
                sample_period, delay_periods)
            self.damping_floor, self.design = damping_floor, None
            self.actuator_lag, self.observer = actuator_lag, observer
            if sample_period is not None and not _checked:
                from drake_flex.systems.controllers import ct_sampled

                lag = check_lag(actuator_lag, n)
                self.design = ct_sampled.CtDesign(
                    self.kp, self.kd, ct_sampled.check_ct(
                        self, sample_period, delay_periods, damping_floor,
                        lag, observer))
                self.design.sampled.actuator_lag = (
                    None if lag is None else lag.tolist())
                self.design.sampled.observer = observer is not None

        def _construct_copy(self, other, converter=None):
            Impl._construct(
                self, other.model, other.kp, other.kd, other.sample_period,
                other.delay_periods, other.damping_floor, other.actuator_lag,
                other.observer, converter=converter, _checked=True,
            )
            self.design = other.design

        def actuation_value(self, context, x):
            """The law's torque from its inputs (x: no state)."""
            n = self.num_joints
            state = self.get_input_port(0).Eval(context)
            ref = self.get_input_port(1).Eval(context)
            yo = self.model.controlled_output(state)
            y, ydot = yo[:n], yo[n:]
            v = (
                ref[2 * n:]
                + self.kd * (ref[n:2 * n] - ydot)
                + self.kp * (ref[:n] - y)
            )
            a, B = self.model.output_dynamics(state)
            return np.asarray(solve_small(B, v - a))

    return Impl


ComputedTorqueController = ComputedTorqueController_[None]

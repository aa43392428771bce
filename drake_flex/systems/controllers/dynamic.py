"""The two-time-scale dynamic controller, thesis (3.33)-(3.35), (4.35)-(4.37).

Reference model (3.30): ydd = F = -A1d yd - A0d y + B1d rd + B0d r, here
from Td^2 xdd + 2 xi Td xd + x = b1 rd + b0 r (A1d = 2 xi / Td,
A0d = 1 / Td^2, B1d = b1 / Td^2, B0d = b0 / Td^2). The law:

    mu^2 v'' + mu D1 v' + D0 v = K1 e_F,   e_F = F - ydd,   u = K0 v

The law is linear in ydd, so it also holds integrated once: with
z = int (D0 v - K1 F) dt,

    mu^2 v' = -K1 yd - z - mu D1 v,   z' = D0 v - K1 F

is the same law on [v, z] (differentiate the first line), and it needs
y and yd only (``acceleration: none``): the loop is the one with the exact
ydd, with neither a filter nor its fast poles. At rest z = -mu D1 v, and
z(0) = -K1 yd(0) - mu D1 v(0) - mu^2 v'(0) (``state_at``).

Choosing the parameters: ``drake_flex.systems.controllers.design`` (the rule and
its limits). With ydd = a + B u the fast subsystem is
    mu^2 v'' + mu D1 v' + (D0 + K1 B K0) v = K1 (F - a)            (4.38)
and, once it has settled, the slow motion is
    ydd = F + K1^-1 D0 (K1^-1 D0 + B K0)^-1 (a - F)                 (4.48)
so D0 = 0 makes the slow motion the reference model and gives the law an
integral action (D0 > 0 trades it for the finite disturbance sensitivity
of 4.48). K0 defaults to M_jj(q_nominal), the joints' rigid-body inertia:
the inverse of the output gain below the bending modes, where the slow
motion lives (for the rigid arm it is D = B^-1, the thesis's K0 ~ B^-1).
D1 = 2 sqrt(K1) and mu = 0.01 (lowered for flexible arms so that the lag
tau_f = mu D1 / K1 stays within 2 ms Td). The construction checks that
(4.38) is stable for the nominal B (Remark 4.2: K0 B with eigenvalues of
positive real part).
"""

from collections.abc import Sequence

import numpy as np
from pydrake.systems.framework import LeafSystem_

from drake_flex.base.checks import check_positive
from drake_flex.systems.controllers.design import (
    design_dynamic,
    fast_subsystem_matrix,
    law_gains,
)
from drake_flex.systems.controllers.design_loop import static_gravity_torque
from drake_flex.systems.documented import template_system
from drake_flex.systems.sampling import LawOutput, Sampling, check_sampling

# how the law gets ydd: a differentiating filter on y, the plant's
# controlled_acceleration port, or not at all (the law integrated once)
ACCELERATIONS = ("filter", "exact", "none")


@template_system("DynamicController_", __name__)
def DynamicController_(T):
    """Dynamic controller with continuous state [v, v'] (2n), or [v, z]
    with ``acceleration="none"`` (the law integrated once, module doc).

    Inputs: ``controlled_output`` = [y, ydot] (2n), ``reference`` =
    [r, rdot, rddot] (3n), ``yddot`` (n: from a ``DifferentiatingFilter`` or
    the plant's exact ``controlled_acceleration``; no such port with
    ``acceleration="none"``). Output ``actuation`` =
    K0 v (state-only, so ``yddot`` may depend on the actuation without an
    algebraic loop).

    With a ``model``, the parameters not given follow the design rule
    (``drake_flex.systems.controllers.design.design_dynamic``; ``design``
    holds the result, including the filter_mu the rule picks for the filter that
    feeds ``yddot``): K0 = M_jj(q_nominal), the joint block of the mass
    matrix; ``nominal_q`` defaults to the model's zero configuration.
    ``gravity_model`` (a model with ``gravity(q)``) adds the static
    gravity torque at y (``gravity_torque``) to u = K0 v: without it the
    integral action still holds the arm, but v must then follow the
    gravity torque, and the fast loop's lag tau_f makes that a slow-motion
    error of about tau_f d(K0^-1 g)/dt (8e-3 rad on flex1 in a vertical
    plane). ``check_fast=False`` skips the construction check (to study a
    deliberately mismatched design such as thesis section 4.4).

    Args:
        K1: slow-loop gain, a scalar or one per joint (4.48).
        mu: fast time scale [s] (null: the design rule).
        D1: fast-loop damping (null: 2 sqrt(K1)).
        D0: fast-loop stiffness (0: integral action; > 0 a finite
            disturbance sensitivity).
        K0: n x n input matrix, u = K0 v (null: M_jj(nominal_q)).
        model: the model the design uses (its ``output_gain``,
            ``mass_matrix``); required unless K0 is given.
        nominal_q: configuration of the design (null: zero).
        Td, xi, b1, b0: the reference model
            Td^2 xdd + 2 xi Td xd + x = b1 rd + b0 r (3.35).
        num_joints: n when neither model nor K0 gives it.
        check_fast: refuse a design whose fast subsystem (4.38) is
            unstable at the nominal output gain.
        filter_mu, filter_d: the differentiating filter this design is
            meant for (null filter_mu: the design rule).
        acceleration: ``filter`` or ``exact`` (what feeds ``yddot``), or
            ``none`` (no ``yddot``: the state is [v, z]). The system's
            default keeps the thesis's ports and state [v, v']; the
            scenarios' default (drake_flex.kinds.law_kinds.dynamic) is ``none``.
        gravity_model: a model whose static gravity torque is added.
        sample_period: the digital law's period h [s] (None: continuous):
            the state is then discrete, carried by the exact zero-order-
            hold discretisation of the law, and u is held between samples
            (drake_flex.systems.sampling).
        delay_periods: the samples by which u is applied late (0 or 1: a
            computation delay of one period).
        damping_floor: the modal damping ratio a design at a period must
            survive on the refined beam (null: 0.5%, design_sampled).
        actuator_lag: each joint's torque lag behind u [s] (a motor's L /
            R) in a design at a period (actuator_lag; null: ideal torque).
        observer: the sensors and observer the law reads through
            (design_observed.ObserverSpec), judged in a design at a period.
    """

    class Impl(Sampling, LeafSystem_[T]):
        def _construct(
            self,
            K1: float | Sequence[float] = 40.0,
            mu: float | None = None,
            D1: float | Sequence[float] | None = None,
            D0: float | Sequence[float] = 0.0,
            K0=None,
            model=None,
            nominal_q=None,
            Td: float = 1.0,
            xi: float = 1.0,
            b1: float = 2.0,
            b0: float = 1.0,
            num_joints: int | None = None,
            check_fast: bool = True,
            filter_mu: float | None = None,
            filter_d: float = 1.0,
            acceleration: str = "filter",
            gravity_model=None,
            sample_period: float | None = None,
            delay_periods: int = 0,
            damping_floor: float | None = None,
            actuator_lag: float | Sequence[float] | None = None,
            observer=None,
            converter=None,
            _design=None,
        ):
            LeafSystem_[T].__init__(self, converter=converter)
            sample_period, delay_periods = check_sampling(
                "DynamicController", sample_period, delay_periods)
            if acceleration not in ACCELERATIONS:
                raise ValueError("DynamicController.acceleration must be "
                                 f"one of {', '.join(ACCELERATIONS)}, got "
                                 f"{acceleration!r}")
            n = (model.n_u if model is not None else
                 np.atleast_2d(K0).shape[0] if K0 is not None else
                 num_joints or np.atleast_1d(K1).size)
            for name, value in (("mu", mu), ("Td", Td), ("xi", xi)):
                if value is not None:
                    check_positive(f"DynamicController.{name}", value)
            self.design, self.B_nominal = None, None
            if _design is not None:  # a scalar-converted copy's design
                self.design = _design
            elif model is not None:
                self.design = design_dynamic(
                    model, K1, mu=mu, D1=D1, D0=D0, K0=K0,
                    nominal_q=nominal_q, Td=Td, xi=xi, filter_mu=filter_mu,
                    filter_d=filter_d, acceleration=acceleration,
                    sample_period=sample_period,
                    delay_periods=delay_periods, damping_floor=damping_floor,
                    actuator_lag=actuator_lag, observer=observer)
            if model is not None:
                mu, K0 = self.design.mu, self.design.K0
                q_nom = (np.zeros(model.n_q) if nominal_q is None
                         else np.asarray(nominal_q, float))
                self.B_nominal = np.asarray(model.output_gain(q_nom), float)
            elif K0 is None:
                raise ValueError("DynamicController needs K0 or a model "
                                 "to design K0 from")
            mu = 0.01 if mu is None else mu
            self.n, self.mu, self.model = n, float(mu), model
            self.K1, self.D1, self.D0 = law_gains(K1, D1, D0, n)
            self.Td, self.xi, self.b1, self.b0 = Td, xi, b1, b0
            self.A1d = np.full(n, 2.0 * xi / Td)
            self.A0d = np.full(n, 1.0 / Td**2)
            self.B1d = np.full(n, b1 / Td**2)
            self.B0d = np.full(n, b0 / Td**2)
            self.nominal_q, self.acceleration = nominal_q, acceleration
            self.filter_mu, self.filter_d = filter_mu, filter_d
            self.K0 = np.array(np.atleast_2d(K0), dtype=float)
            if self.K0.shape != (n, n):
                raise ValueError(f"DynamicController.K0 must be {n} x {n}, "
                                 f"got {self.K0.shape}")
            self.check_fast, self.damping_floor = check_fast, damping_floor
            self.actuator_lag, self.gravity_model = actuator_lag, gravity_model
            self.observer = observer
            if self.B_nominal is not None and check_fast:
                self.check_fast_subsystem(self.B_nominal)
            if gravity_model is not None and gravity_model.n_q > n:
                # K^-1 and psi of gravity_torque, once (not per evaluation)
                self._sag_constants = (np.linalg.inv(gravity_model.K),
                                       gravity_model.psi())
            self.DeclareVectorInputPort("controlled_output", 2 * n)
            self.DeclareVectorInputPort("reference", 3 * n)
            if acceleration != "none":
                self.DeclareVectorInputPort("yddot", n)
            self.declare_law(T, 2 * n, [LawOutput(
                "actuation", n, self.actuation_value,
                inputs=() if gravity_model is None else (0,))],
                self.state_matrix(),
                sample_period, delay_periods)

        def _construct_copy(self, other, converter=None):
            Impl._construct(
                self, other.K1, other.mu, other.D1, other.D0, other.K0,
                other.model, other.nominal_q, other.Td, other.xi, other.b1,
                other.b0, other.n, other.check_fast,
                (other.design.filter_mu if other.design is not None
                 else other.filter_mu),
                other.filter_d, other.acceleration, other.gravity_model,
                other.sample_period, other.delay_periods, other.damping_floor,
                other.actuator_lag, other.observer, converter=converter,
                _design=other.design)

        def fast_subsystem_eigenvalues(self, B) -> np.ndarray:
            """Eigenvalues of (4.38) for the output gain B."""
            A = fast_subsystem_matrix(self.mu, self.D0, self.D1, self.K1,
                                      np.asarray(B, float), self.K0)
            return np.linalg.eigvals(A)

        def check_fast_subsystem(self, B) -> None:
            """Raise ValueError when (4.38) is not stable for B."""
            eig = self.fast_subsystem_eigenvalues(B)
            if np.max(eig.real) >= 0.0:
                raise ValueError(
                    "DynamicController: the fast subsystem (4.38) is "
                    "unstable for the nominal B (eigenvalue real parts up "
                    f"to {np.max(eig.real):.3g}); K0 B must be positive "
                    "definite (K0 ~ B^-1) and D1 > 0"
                )

        def reference_model(self, y, ydot, r, rdot):
            """F of eq. (3.30)."""
            return (-self.A1d * ydot - self.A0d * y + self.B1d * rdot
                    + self.B0d * r)

        def gravity_torque(self, y):
            """g_joints at the static configuration whose output is y
            (design_loop.static_gravity_torque); the rest (the dynamic
            deflection) is taken up by the integral action of D0 = 0."""
            return static_gravity_torque(self.gravity_model, y,
                                         getattr(self, "_sag_constants",
                                                 None))

        def actuation_value(self, context, x):
            """u = K0 v (3.34), plus the gravity torque at y."""
            u = self.K0 @ x[:self.n]
            if self.gravity_model is not None:
                y = self.get_input_port(0).Eval(context)[:self.n]
                u = u + self.gravity_torque(y)
            return u

        def state_matrix(self) -> np.ndarray:
            """A of the law's own dynamics x' = A x + b(y, ydot, r,
            yddot): on [v, v'] (3.33), or on [v, z] (integrated once)."""
            n, mu = self.n, self.mu
            I, Z = np.eye(n), np.zeros((n, n))
            if self.acceleration == "none":
                return np.block([[-np.diag(self.D1) / mu, -I / mu**2],
                                 [np.diag(self.D0), Z]])
            return np.block([[Z, I], [-np.diag(self.D0) / mu**2,
                                      -np.diag(self.D1) / mu]])

        def state_at(self, v, vdot, ydot) -> np.ndarray:
            """The state of this realization for v, v' and the output's
            rate ydot: [v, v'], or [v, z] with acceleration none."""
            v, vdot = np.asarray(v, float), np.asarray(vdot, float)
            if self.acceleration != "none":
                return np.concatenate([v, vdot])
            z = (-self.K1 * np.asarray(ydot, float) - self.mu * self.D1 * v
                 - self.mu**2 * vdot)
            return np.concatenate([v, z])

        def rates(self, context, x):
            """x' of (3.33), or of (3.33) integrated once."""
            n, mu = self.n, self.mu
            yo = self.get_input_port(0).Eval(context)
            ref = self.get_input_port(1).Eval(context)
            F = self.reference_model(yo[:n], yo[n:], ref[:n], ref[n:2 * n])
            if self.acceleration == "none":  # (3.33) integrated once
                v, z = x[:n], x[n:]
                vdot = (-self.K1 * yo[n:] - z - mu * self.D1 * v) / mu**2
                return np.concatenate([vdot, self.D0 * v - self.K1 * F])
            v, vdot = x[:n], x[n:]
            yddot = self.get_input_port(2).Eval(context)
            e_F = F - yddot  # (3.31)
            vddot = (self.K1 * e_F - mu * self.D1 * vdot
                     - self.D0 * v) / mu**2  # (3.33)
            return np.concatenate([vdot, vddot])

    return Impl


DynamicController = DynamicController_[None]

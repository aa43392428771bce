"""The single flexible link, q = [theta, delta] (thesis 3.46, corrected;
design 3.3).

    M11 = J_h + I0 + delta^T N delta,  M1d = w^T,  Mdd = M_dd
    h_theta = 2 thetad delta^T N deltad,  h_delta = -thetad^2 N delta
    G_theta = g (s cos th - (v^T delta) sin th),  G_delta = g v cos th

The thesis's (3.46) drops the beam's own int Phi Phi^T from M (design 3.6).
Tip: p = L [cos th, sin th] + w_e [-sin th, cos th], w_e = Phi(1)^T delta.
"""

import numpy as np

from drake_flex.models.chain_arm import ChainArmModel
from drake_flex.models.chains import flex1_chain
from drake_flex.models.flexible import FlexibleArmModel, chain_when_stiffened
from drake_flex.params import FlexibleLinkParams


class FlexibleLinkModel(FlexibleArmModel):
    """Model of the single flexible link (``flex1``)."""

    n_u = 1
    n_links = 1

    def __init__(self, params: FlexibleLinkParams | None = None,
                 n_modes: int = 2, shapes=None) -> None:
        self.params = params if params is not None else FlexibleLinkParams()
        self.params.validate()
        p = self.params
        super().__init__(p.beam, n_modes, p.gravity, p.hub_damping, p.alpha,
                         shapes)
        # with geometric stiffening the arm is the planar chain's
        # (drake_flex.models.chain_stiffening): its whole kinetic energy
        self.stiffened = ChainArmModel(flex1_chain(p, n_modes, shapes),
                                       p.alpha) if self.stiffening else None
        self.check_conditioning()

    @chain_when_stiffened
    def mass_matrix(self, q) -> np.ndarray:
        """M(q), design 3.3."""
        _, delta = self.split(q)
        L = self.link
        m11 = self.params.hub_inertia + L.I0 + delta @ L.N @ delta
        top = np.concatenate([[m11], L.w])
        bottom = np.column_stack([L.w, L.M_dd])
        return np.vstack([top, bottom])

    @chain_when_stiffened
    def bias(self, q, v) -> np.ndarray:
        """h(q, qd): Coriolis and centrifugal terms."""
        _, delta = self.split(q)
        thd, deltad = v[0], np.asarray(v)[1:]
        N = self.link.N
        h_theta = 2.0 * thd * (delta @ N @ deltad)
        h_delta = -thd * thd * (N @ delta)
        return np.concatenate([[h_theta], h_delta])

    @chain_when_stiffened
    def gravity(self, q) -> np.ndarray:
        """G(q) = dV_g/dq."""
        th, delta = q[0], np.asarray(q)[1:]
        L, g = self.link, self.g
        c, s = np.cos(th), np.sin(th)
        return np.concatenate([
            [g * (L.s * c - (L.v @ delta) * s)], g * L.v * c])

    @chain_when_stiffened
    def gravity_potential(self, q):
        """V_g = g (s sin th + (v^T delta) cos th)."""
        th, delta = q[0], np.asarray(q)[1:]
        L = self.link
        return self.g * (L.s * np.sin(th) + (L.v @ delta) * np.cos(th))

    @chain_when_stiffened
    def forward_kinematics(self, q) -> np.ndarray:
        """Tip position including the deflection."""
        th, delta = q[0], np.asarray(q)[1:]
        L = self.link
        w_e = L.phi_tip @ delta
        c, s = np.cos(th), np.sin(th)
        x_e = L.length
        return np.array([x_e * c - w_e * s, x_e * s + w_e * c])

    def joint_positions(self, q) -> np.ndarray:
        """The hub (1 x 2, for drawing)."""
        return np.zeros((1, 2))

    @chain_when_stiffened
    def link_points(self, q, samples: int = 21) -> np.ndarray:
        """Points along the deflected link (for drawing), float."""
        th = float(q[0])
        xi = np.linspace(0.0, 1.0, samples)
        w = self.deflection(q, xi)
        x = self.link.length * xi
        c, s = np.cos(th), np.sin(th)
        return np.column_stack([x * c - w * s, x * s + w * c])

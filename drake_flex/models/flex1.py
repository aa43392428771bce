"""The single flexible link, q = [theta, delta] (thesis 3.46, corrected;
design 3.3).

    M11 = J_h + I0 + delta^T N delta,  M1d = w^T,  Mdd = M_dd
    h_theta = 2 thetad delta^T N deltad,  h_delta = -thetad^2 N delta
    G_theta = g (s cos th - (v^T delta) sin th),  G_delta = g v cos th

The thesis's (3.46) drops the beam's own int Phi Phi^T from M (design 3.6).
Tip: p = L [cos th, sin th] + w_e [-sin th, cos th], w_e = Phi(1)^T delta.
"""

import numpy as np

from drake_flex.models.flexible import FlexibleArmModel
from drake_flex.models.stiffening import (
    check_positive_mass,
    stiffening_bias,
    stiffening_gravity,
    stiffening_mass,
    stiffening_potential,
    tip_shortening,
)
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
        self.check_conditioning()
        if self.stiffening:
            check_positive_mass(self)

    def mass_matrix(self, q) -> np.ndarray:
        """M(q), design 3.3."""
        _, delta = self.split(q)
        L = self.link
        m11 = self.params.hub_inertia + L.I0 + delta @ L.N @ delta
        top = np.concatenate([[m11], L.w])
        bottom = np.column_stack([L.w, L.M_dd])
        M = np.vstack([top, bottom])
        return M + stiffening_mass(self, q) if self.stiffening else M

    def bias(self, q, v) -> np.ndarray:
        """h(q, qd): Coriolis and centrifugal terms."""
        _, delta = self.split(q)
        thd, deltad = v[0], np.asarray(v)[1:]
        N = self.link.N
        h_theta = 2.0 * thd * (delta @ N @ deltad)
        h_delta = -thd * thd * (N @ delta)
        h = np.concatenate([[h_theta], h_delta])
        return h + stiffening_bias(self, q, v) if self.stiffening else h

    def gravity(self, q) -> np.ndarray:
        """G(q) = dV_g/dq."""
        th, delta = q[0], np.asarray(q)[1:]
        L, g = self.link, self.g
        c, s = np.cos(th), np.sin(th)
        G = np.concatenate([
            [g * (L.s * c - (L.v @ delta) * s)], g * L.v * c])
        return G + stiffening_gravity(self, q) if self.stiffening else G

    def gravity_potential(self, q):
        """V_g = g (s sin th + (v^T delta) cos th)."""
        th, delta = q[0], np.asarray(q)[1:]
        L = self.link
        V = self.g * (L.s * np.sin(th) + (L.v @ delta) * np.cos(th))
        return V + stiffening_potential(self, q) if self.stiffening else V

    def forward_kinematics(self, q) -> np.ndarray:
        """Tip position including the deflection."""
        th, delta = q[0], np.asarray(q)[1:]
        L = self.link
        w_e = L.phi_tip @ delta
        c, s = np.cos(th), np.sin(th)
        x_e = L.length - (tip_shortening(self, q) if self.stiffening else 0)
        return np.array([x_e * c - w_e * s, x_e * s + w_e * c])

    def link_points(self, q, samples: int = 21) -> np.ndarray:
        """Points along the deflected link (for drawing), float."""
        th = float(q[0])
        xi = np.linspace(0.0, 1.0, samples)
        w = self.deflection(q, xi)
        x = self.link.length * xi
        c, s = np.cos(th), np.sin(th)
        return np.column_stack([x * c - w * s, x * s + w * c])

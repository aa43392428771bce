"""Rigid link 1 + flexible link 2, q = [q1, q2, delta], theta = q1 + q2
(design 3.4, thesis 4.3.2).

    I1 = J_h + m1 l1^2/3 + (M1 + m_b + M_l) l1^2,  I2 = I0 + J1
    a = I2 + delta^T N delta,  b = l1 (s cos q2 - (v^T delta) sin q2),
    u = w + l1 cos q2 v
    M11 = I1 + a + 2b, M12 = a + b, M22 = a, M1d = u^T, M2d = w^T, Mdd = M_dd
    beta_c = l1 (s sin q2 + (v^T delta) cos q2), sigma = l1 sin q2,
    nu = delta^T N deltad
    h1 = 2 thd nu - beta_c q2d (2 q1d + q2d) - 2 sigma thd v^T deltad
    h2 = 2 thd nu + beta_c q1d^2
    h_delta = -thd^2 N delta + sigma q1d^2 v
    G1 = g[(m1 l1/2 + (M1 + m_b + M_l) l1) cos q1 + s cos th
           - (v^T delta) sin th]
    G2 = g[s cos th - (v^T delta) sin th],  G_delta = g v cos th
"""

import numpy as np

from drake_flex.models.chains import flex2_chain
from drake_flex.models.closed_form import ClosedFormArmModel, closed_form
from drake_flex.models.params import RigidFlexibleParams


class RigidFlexibleTwoLinkModel(ClosedFormArmModel):
    """Model of the rigid + flexible two-link arm (``flex2``): the planar
    chain of a uniform rigid bar and a flexible link, in closed form."""

    n_u = 2
    n_links = 2

    def __init__(self, params: RigidFlexibleParams | None = None,
                 n_modes: int = 2, shapes=None) -> None:
        self.params = params if params is not None else RigidFlexibleParams()
        self.params.validate()
        p = self.params
        chain = flex2_chain(p, n_modes, shapes)
        L = chain.modal[-1]
        # mass carried at the elbow by link 1: M1 + the whole link 2 + M_l
        self.elbow_load = p.elbow_mass + L.mass + L.payload_mass
        self.I1 = (p.hub_inertia + p.m1 * p.l1**2 / 3.0
                   + self.elbow_load * p.l1**2)
        self.I2 = L.I0 + p.elbow_inertia
        super().__init__(chain, p.alpha, n_modes)

    @closed_form
    def mass_matrix(self, q) -> np.ndarray:
        """M(q), design 3.4."""
        q2, delta = q[1], np.asarray(q)[2:]
        L, l1 = self.link, self.params.l1
        a = self.I2 + delta @ L.N @ delta
        b = l1 * (L.s * np.cos(q2) - (L.v @ delta) * np.sin(q2))
        u = L.w + l1 * np.cos(q2) * L.v
        row1 = np.concatenate([[self.I1 + a + 2.0 * b, a + b], u])
        row2 = np.concatenate([[a + b, a], L.w])
        rest = np.column_stack([u, L.w, L.M_dd])
        return self.with_armature(np.vstack([row1, row2, rest]))

    @closed_form
    def bias(self, q, v) -> np.ndarray:
        """h(q, qd): Coriolis and centrifugal terms."""
        q2, delta = q[1], np.asarray(q)[2:]
        v = np.asarray(v)
        q1d, q2d, deltad = v[0], v[1], v[2:]
        L, l1 = self.link, self.params.l1
        thd = q1d + q2d
        beta_c = l1 * (L.s * np.sin(q2) + (L.v @ delta) * np.cos(q2))
        sigma = l1 * np.sin(q2)
        nu = delta @ L.N @ deltad
        h1 = (2.0 * thd * nu - beta_c * q2d * (2.0 * q1d + q2d)
              - 2.0 * sigma * thd * (L.v @ deltad))
        h2 = 2.0 * thd * nu + beta_c * q1d * q1d
        h_delta = -thd * thd * (L.N @ delta) + sigma * q1d * q1d * L.v
        return np.concatenate([[h1, h2], h_delta])

    def _link1_moment(self) -> float:
        p = self.params
        return p.m1 * p.l1 / 2.0 + self.elbow_load * p.l1

    @closed_form
    def gravity(self, q) -> np.ndarray:
        """G(q) = dV_g/dq."""
        q1, th, delta = q[0], q[0] + q[1], np.asarray(q)[2:]
        L, g = self.link, self.g
        c, s = np.cos(th), np.sin(th)
        G2 = g * (L.s * c - (L.v @ delta) * s)
        G1 = g * self._link1_moment() * np.cos(q1) + G2
        return np.concatenate([[G1, G2], g * L.v * c])

    @closed_form
    def gravity_potential(self, q):
        """V_g = g [m1 l1/2 + ...) sin q1 + s sin th + (v^T delta) cos th]."""
        q1, th, delta = q[0], q[0] + q[1], np.asarray(q)[2:]
        L = self.link
        return self.g * (self._link1_moment() * np.sin(q1)
                         + L.s * np.sin(th) + (L.v @ delta) * np.cos(th))

    @closed_form
    def forward_kinematics(self, q) -> np.ndarray:
        """Tip position including the deflection."""
        q1, th, delta = q[0], q[0] + q[1], np.asarray(q)[2:]
        L, l1 = self.link, self.params.l1
        w_e = L.phi_tip @ delta
        c, s = np.cos(th), np.sin(th)
        x_e = L.length
        return np.array([
            l1 * np.cos(q1) + x_e * c - w_e * s,
            l1 * np.sin(q1) + x_e * s + w_e * c,
        ])

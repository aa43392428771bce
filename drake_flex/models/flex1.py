"""The single flexible link, q = [theta, delta] (thesis 3.46, corrected;
design 3.3).

    M11 = J_h + I0 + delta^T N delta,  M1d = w^T,  Mdd = M_dd
    h_theta = 2 thetad delta^T N deltad,  h_delta = -thetad^2 N delta
    G_theta = g (s cos th - (v^T delta) sin th),  G_delta = g v cos th

The thesis's (3.46) drops the beam's own int Phi Phi^T from M (design 3.6).
Tip: p = L [cos th, sin th] + w_e [-sin th, cos th], w_e = Phi(1)^T delta.
"""

import numpy as np

from drake_flex.models.chains import flex1_chain
from drake_flex.models.closed_form import ClosedFormArmModel, closed_form
from drake_flex.models.params import FlexibleLinkParams


class FlexibleLinkModel(ClosedFormArmModel):
    """Model of the single flexible link (``flex1``): the planar chain of
    one flexible link on its hub, in closed form."""

    n_u = 1
    n_links = 1

    def __init__(self, params: FlexibleLinkParams | None = None,
                 n_modes: int = 2, shapes=None) -> None:
        self.params = params if params is not None else FlexibleLinkParams()
        self.params.validate()
        p = self.params
        super().__init__(flex1_chain(p, n_modes, shapes), p.alpha, n_modes)

    @closed_form
    def mass_matrix(self, q) -> np.ndarray:
        """M(q), design 3.3."""
        _, delta = self.split(q)
        L = self.link
        m11 = self.params.hub_inertia + L.I0 + delta @ L.N @ delta
        top = np.concatenate([[m11], L.w])
        bottom = np.column_stack([L.w, L.M_dd])
        return self.with_armature(np.vstack([top, bottom]))

    @closed_form
    def bias(self, q, v) -> np.ndarray:
        """h(q, qd): Coriolis and centrifugal terms."""
        _, delta = self.split(q)
        thd, deltad = v[0], np.asarray(v)[1:]
        N = self.link.N
        h_theta = 2.0 * thd * (delta @ N @ deltad)
        h_delta = -thd * thd * (N @ delta)
        return np.concatenate([[h_theta], h_delta])

    @closed_form
    def gravity(self, q) -> np.ndarray:
        """G(q) = dV_g/dq."""
        th, delta = q[0], np.asarray(q)[1:]
        L, g = self.link, self.g
        c, s = np.cos(th), np.sin(th)
        return np.concatenate([
            [g * (L.s * c - (L.v @ delta) * s)], g * L.v * c])

    @closed_form
    def gravity_potential(self, q):
        """V_g = g (s sin th + (v^T delta) cos th)."""
        th, delta = q[0], np.asarray(q)[1:]
        L = self.link
        return self.g * (L.s * np.sin(th) + (L.v @ delta) * np.cos(th))

    @closed_form
    def forward_kinematics(self, q) -> np.ndarray:
        """Tip position including the deflection."""
        th, delta = q[0], np.asarray(q)[1:]
        L = self.link
        w_e = L.phi_tip @ delta
        c, s = np.cos(th), np.sin(th)
        x_e = L.length
        return np.array([x_e * c - w_e * s, x_e * s + w_e * c])

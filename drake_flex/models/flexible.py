"""Flexible arms by assumed modes: what every flexible arm model shares
(design 3.3-3.5, thesis 2.2 and 4.1).

    M(q) qdd + h(q, qd) + G(q) + [0; K delta] + [E1 qd_j; E2 deltad]
        = [tau; 0]

with q = [q_joints, delta]. The beam's modal quantities (``ModalLink``) are
computed once, at construction, never in the derivative. Every dynamic
method accepts float, AutoDiffXd and Expression scalars.
"""

import copy

import numpy as np

from drake_flex.base.checks import check_count
from drake_flex.base.linalg import shared, solve_small
from drake_flex.models.beam import ModalLink, ModeShapes, modal_link
from drake_flex.models.params import BeamParams


def make_link(beam: BeamParams, n_modes: int,
              shapes: ModeShapes | None = None) -> ModalLink:
    """The modal model of a flexible link (validated n_modes >= 1), in the
    clamped-mass basis of its payload or in ``shapes``."""
    check_count("n_modes", n_modes)
    return modal_link(beam.length, beam.mass, beam.EI, n_modes,
                      beam.payload_mass, beam.payload_inertia, shapes)


# the largest condition number of M at rest a model accepts (the shipped
# arms: 60 and 1.6e4; 1e10 leaves about six correct digits in a solve)
MAX_CONDITION = 1e10


class FlexibleArmModel:
    """Shared numerics; subclasses define M, h, G and the kinematics
    (ChainArmModel over a planar chain, and the closed forms of
    drake_flex.models.closed_form).

    Attributes a subclass sets: ``K``, ``E2``, ``E1`` (per joint),
    ``alpha`` (per joint), ``n_q``, ``n_u``, ``n_modes``,
    ``modes_per_link``, ``g``, ``stiffening``, ``params``; and for
    ``solve_mass``, ``_Mdd_inv`` (the inverse of the last link's constant
    modal block).
    """

    n_u: int
    n_links: int

    def check_conditioning(self) -> None:
        """ValueError when M at rest is too ill-conditioned for double
        precision (condition number above ``MAX_CONDITION``): parameters
        that far apart leave a solve without correct digits."""
        cond = np.linalg.cond(np.asarray(
            self.mass_matrix(np.zeros(self.n_q)), float))
        if not cond <= MAX_CONDITION:
            raise ValueError(
                f"the arm's mass matrix at rest has condition number "
                f"{cond:.3g}, above {MAX_CONDITION:.0e}: its masses and "
                "inertias are too far apart for double precision")

    @property
    def payload(self) -> tuple[float, float]:
        """The payload at the tip (kg, kg m^2)."""
        return self.params.beam.payload_mass, \
            self.params.beam.payload_inertia

    def params_with(self, payload=None, damping_ratio=None):
        """A copy of the arm's parameters with another payload (mass,
        inertia) or every mode damped by ``damping_ratio``."""
        params = copy.deepcopy(self.params)
        if payload is not None:
            params.beam.payload_mass, params.beam.payload_inertia = \
                map(float, payload)
        if damping_ratio is not None:
            params.beam.damping_ratios = [float(damping_ratio)]
        return params

    def with_payload(self, mass: float, inertia: float):
        """This arm carrying another payload (kg, kg m^2) in the same mode
        basis and with the same beam damping E2, so that a plant can switch
        to it mid-run with its state keeping its meaning."""
        other = type(self)(self.params_with(payload=(mass, inertia)),
                           self.modes_per_link, shapes=self.mode_basis())
        other.E2 = self.E2.copy()
        return other

    def tip_deflections(self, delta) -> np.ndarray:
        """w_i(l_i) of each flexible link [m] (rows), delta a vector or
        columns of one (float)."""
        delta = np.asarray(delta, float)
        return np.array([link.phi_tip @ delta[cols]
                         for _, link, cols in self.flexible_links])

    def modal_damping_ratios(self) -> np.ndarray:
        """zeta_i = E2_ii / (2 omega_i (M_dd)_ii) of each link's modes."""
        zeta = [np.diag(self.E2)[cols] / (2.0 * link.omega
                                          * np.diag(link.M_dd))
                for _, link, cols in self.flexible_links]
        return np.concatenate(zeta)

    # --- pieces of the equations of motion -------------------------------
    def split(self, q):
        """(joint coordinates, delta)."""
        q = np.asarray(q)
        return q[: self.n_u], q[self.n_u:]

    def elastic_forces(self, q) -> np.ndarray:
        """[0; K delta]."""
        _, delta = self.split(q)
        return np.concatenate([0.0 * np.asarray(q)[: self.n_u],
                               self.K @ delta])

    def damping_forces(self, v) -> np.ndarray:
        """[E1 qd_joints; E2 deltad]."""
        qd, deltad = self.split(v)
        return np.concatenate([self.E1 * qd, self.E2 @ deltad])

    def input_matrix(self, q=None) -> np.ndarray:
        """B: torques act on the joint coordinates only, [I; 0]."""
        return np.vstack([np.eye(self.n_u),
                          np.zeros((self.n_modes, self.n_u))])

    def solve_mass(self, q, b) -> np.ndarray:
        """M(q)^-1 b (b a vector or a matrix of columns).

        Floats: ``np.linalg.solve``. Other scalars: the Schur complement on
        the modal block M_dd, which is constant, so M_dd^-1 is a float
        matrix computed once; only an n_u x n_u system (n_u <= 2) is solved
        symbolically. An LDL^T solve of the whole M would grow Expression
        trees a hundredfold (the fast path evaluates them in C++).
        """
        M = self.mass_matrix(q)
        b = np.asarray(b)
        if M.dtype != object and b.dtype != object:
            return np.linalg.solve(M, b)
        n = self.n_u
        Mjj, Mjd = M[:n, :n], M[:n, n:]
        W = Mjd @ self._Mdd_inv  # n_u x m
        S = shared(Mjj - W @ Mjd.T)  # each entry is used more than once
        columns = b.reshape(b.shape[0], -1)
        out = []
        for k in range(columns.shape[1]):
            c = columns[:, k]
            xj = solve_small(S, shared(c[:n] - W @ c[n:]))
            xd = self._Mdd_inv @ (c[n:] - Mjd.T @ xj)
            out.append(np.concatenate([xj, xd]))
        x = np.column_stack(out)
        return x[:, 0] if b.ndim == 1 else x

    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        """qdd = M^-1 (B tau - h - G - [0; K delta] - damping)."""
        return self.solve_mass(q, self.net_forces(
            q, v, tau, self.bias(q, v), self.gravity(q)))

    def net_forces(self, q, v, tau, h, G) -> np.ndarray:
        """B tau - h - G - [0; K delta] - damping: M qdd, given h and G."""
        return (self.input_matrix() @ np.asarray(tau) - h - G
                - self.elastic_forces(q) - self.damping_forces(v))

    # --- energy -----------------------------------------------------------
    def kinetic_energy(self, q, v):
        """1/2 qd^T M(q) qd."""
        v = np.asarray(v)
        return 0.5 * v @ self.mass_matrix(q) @ v

    def potential_energy(self, q):
        """Elastic 1/2 delta^T K delta plus gravity (zero at the base)."""
        _, delta = self.split(q)
        return 0.5 * delta @ self.K @ delta + self.gravity_potential(q)

    # --- outputs ----------------------------------------------------------
    def psi(self, alpha=None) -> np.ndarray:
        """psi (n_u x m) of y = q_joints + psi delta: a flexible link j's
        row is alpha_j Phi_j(1)^T / l_j at its own modes."""
        alpha = self.alpha if alpha is None else np.broadcast_to(
            np.asarray(alpha, float), (self.n_u,))
        psi = np.zeros((self.n_u, self.n_modes))
        for j, link, cols in self.flexible_links:
            psi[j, cols] = alpha[j] * link.phi_tip / link.length
        return psi

    def controlled_output(self, x, alpha=None) -> np.ndarray:
        """[y, ydot] with y = q_joints + psi delta (thesis 4.22)."""
        x = np.asarray(x)
        q, v = x[: self.n_q], x[self.n_q:]
        psi = self.psi(alpha)
        qj, delta = self.split(q)
        vj, deltad = self.split(v)
        return np.concatenate([qj + psi @ delta, vj + psi @ deltad])

    def tip_angle(self, q) -> np.ndarray:
        """The actual tip angle of each link (alpha = 1)."""
        qj, delta = self.split(q)
        return qj + self.psi(np.ones(self.n_u)) @ delta

    def controlled_acceleration(self, x, tau) -> np.ndarray:
        """ydd = qdd_joints + psi deltadd."""
        x = np.asarray(x)
        qdd = self.forward_dynamics(x[: self.n_q], x[self.n_q:], tau)
        qdd_j, deltadd = self.split(qdd)
        return qdd_j + self.psi() @ deltadd

    def output_dynamics(self, x):
        """(a, B) of ydd = a(alpha, x) + B u, thesis (4.23)-(4.25) with the
        corrected a of design 3.6: with S = [I, psi] and H = M^-1,
        B = S H [I; 0] = H11 + psi H21 and
        a = -S H (h + G + [0; K delta] + damping)."""
        x = np.asarray(x)
        q, v = x[: self.n_q], x[self.n_q:]
        rest = (self.bias(q, v) + self.gravity(q) + self.elastic_forces(q)
                + self.damping_forces(v))
        rhs = np.column_stack([self.input_matrix(), rest])
        sol = self.solve_mass(q, rhs)
        S = np.hstack([np.eye(self.n_u), self.psi()])
        SH = shared(S @ sol)  # a and B are read more than once
        return -SH[:, -1], SH[:, :-1]

    def output_gain(self, q) -> np.ndarray:
        """B(alpha, q, delta) = H11 + psi H21 of (4.24), H = M^-1 (float)."""
        H = np.linalg.inv(np.asarray(self.mass_matrix(q), float))
        n = self.n_u
        return H[:n, :n] + self.psi() @ H[n:, :n]

    def state_names(self) -> list[str]:
        """Names of the state entries, x = [q, delta, qdot, deltadot]."""
        joints = [f"q{i + 1}" for i in range(self.n_u)] if self.n_u > 1 \
            else ["theta"]
        modes = [f"delta{j + 1}" for j in range(self.n_modes)]
        pos = joints + modes
        return pos + [f"{p}dot" for p in pos]

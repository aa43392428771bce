"""The rigid two-link planar arm, thesis eq. (2.1)-(2.8) and (2.23)-(2.27).

    D(q) qdd + C(q, qd) qd + g(q) = tau

All dynamic quantities accept float, AutoDiffXd and symbolic Expression
scalars (numpy object arrays); inverse kinematics is float only.
Angles are measured from +X, counter-clockwise; q2 is relative to link 1.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from drake_flex.base.linalg import shared, solve_spd
from drake_flex.models.chain_arm import ChainArmModel
from drake_flex.models.chains import rigid2_chain
from drake_flex.models.params import RigidTwoLinkParams


class RigidTwoLinkModel(ChainArmModel):
    """Model of the rigid two-link arm; one object serves plant and controllers.

    Generalized coordinates q = [q1, q2], velocities v = qdot, input
    tau = [tau1, tau2] (the input matrix B is the identity).

    An instance of the planar chain of two rigid links (ChainArmModel,
    no modes), which gives its drawing and the chain's interface; the
    dynamics and kinematics below are chapter 2's closed forms (D, C, g),
    checked against the chain and against Drake's MultibodyPlant.
    """

    def __init__(self, params: RigidTwoLinkParams | None = None) -> None:
        self.params = params if params is not None else RigidTwoLinkParams()
        self.params.validate()
        super().__init__(rigid2_chain(self.params), alpha=0.0)

    # --- kinematics (2.1)-(2.8) ------------------------------------------
    def forward_kinematics(self, q) -> np.ndarray:
        """Tip position [x, y] in metres, eq. (2.1)."""
        p = self.params
        q1, q2 = q[0], q[1]
        return np.array([
            p.l1 * np.cos(q1) + p.l2 * np.cos(q1 + q2),
            p.l1 * np.sin(q1) + p.l2 * np.sin(q1 + q2),
        ])

    def jacobian(self, q) -> np.ndarray:
        """Tip Jacobian J(q) with Xdot = J qdot, eq. (2.6)."""
        p = self.params
        q1, q2 = q[0], q[1]
        s1, c1 = np.sin(q1), np.cos(q1)
        s12, c12 = np.sin(q1 + q2), np.cos(q1 + q2)
        return np.array([
            [-p.l1 * s1 - p.l2 * s12, -p.l2 * s12],
            [p.l1 * c1 + p.l2 * c12, p.l2 * c12],
        ])

    def inverse_kinematics(
        self, position, elbow: Literal["up", "down"] = "up"
    ) -> np.ndarray:
        """Joint angles that put the tip at ``position``, eq. (2.3)-(2.4).

        ``elbow="up"`` is the solution with q2 <= 0 (the elbow lies on the
        counter-clockwise side of the base-to-tip line), ``"down"`` the one
        with q2 >= 0. Raises ValueError for an unreachable position.
        """
        p = self.params
        x, y = float(position[0]), float(position[1])
        cos_q2 = (x * x + y * y - p.l1**2 - p.l2**2) / (2.0 * p.l1 * p.l2)
        if abs(cos_q2) > 1.0 + 1e-12:
            raise ValueError(
                f"position ({x}, {y}) is out of reach: its distance must lie "
                f"in [{abs(p.l1 - p.l2)}, {p.l1 + p.l2}] m"
            )
        if elbow not in ("up", "down"):
            raise ValueError(f"elbow must be 'up' or 'down', got {elbow!r}")
        cos_q2 = min(1.0, max(-1.0, cos_q2))
        sin_q2 = math.sqrt(1.0 - cos_q2 * cos_q2)
        if elbow == "up":
            sin_q2 = -sin_q2
        q2 = math.atan2(sin_q2, cos_q2)
        q1 = math.atan2(y, x) - math.atan2(
            p.l2 * sin_q2, p.l1 + p.l2 * cos_q2
        )
        return np.array([q1, q2])

    # --- dynamics (2.23)-(2.27) ------------------------------------------
    def mass_matrix(self, q) -> np.ndarray:
        """Inertia matrix D(q), eq. (2.23)."""
        p = self.params
        c2 = np.cos(q[1])
        d11 = (
            p.m1 * p.lc1**2
            + p.m2 * (p.l1**2 + p.lc2**2 + 2.0 * p.l1 * p.lc2 * c2)
            + p.I1
            + p.I2
        )
        d12 = p.m2 * (p.lc2**2 + p.l1 * p.lc2 * c2) + p.I2
        d22 = p.m2 * p.lc2**2 + p.I2
        return self.with_armature(np.array([[d11, d12], [d12, d22]]))

    def coriolis_matrix(self, q, v) -> np.ndarray:
        """C(q, qd) of eq. (2.27), with h = -m2 l1 lc2 sin q2 (eq. 2.24).

        The thesis prints m1 in h; the Christoffel symbols of its own D
        give m2 (the design's correction, checked against MultibodyPlant).
        """
        p = self.params
        h = -p.m2 * p.l1 * p.lc2 * np.sin(q[1])
        return np.array([
            [h * v[1], h * (v[0] + v[1])],
            [-h * v[0], 0.0 * h],
        ])

    def bias(self, q, v) -> np.ndarray:
        """Coriolis and centrifugal torques h(q, v) = C(q, v) v."""
        return self.coriolis_matrix(q, v) @ np.asarray(v)

    def mass_matrix_dot(self, q, v) -> np.ndarray:
        """Time derivative of D(q) along qdot = v (for the skew check)."""
        p = self.params
        s = -p.m2 * p.l1 * p.lc2 * np.sin(q[1]) * v[1]
        return np.array([[2.0 * s, s], [s, 0.0 * s]])

    def gravity(self, q) -> np.ndarray:
        """Gravity torques g(q) = dV/dq, eq. (2.26)."""
        p = self.params
        G = p.gravity
        c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
        return np.array([
            (p.m1 * p.lc1 + p.m2 * p.l1) * G * c1 + p.m2 * p.lc2 * G * c12,
            p.m2 * p.lc2 * G * c12,
        ])

    def input_matrix(self, q=None) -> np.ndarray:
        """B: joint torques act directly on q."""
        return np.eye(2)

    def output_dynamics(self, x):
        """(a, B) of qdd = a + B tau: a = -D^-1 (C qd + g), B = D^-1."""
        x = np.asarray(x)
        q, v = x[:2], x[2:]
        rhs = np.column_stack([np.eye(2), -(self.bias(q, v)
                                            + self.gravity(q))])
        # shared: each entry is read more than once (the fast path's stages)
        sol = shared(solve_spd(shared(self.mass_matrix(q)), rhs))
        return sol[:, -1], sol[:, :2]

    def output_gain(self, q) -> np.ndarray:
        """B(q) = D(q)^-1 of ydd = f + B u with y = q, eq. (3.26)."""
        return solve_spd(self.mass_matrix(q), np.eye(2))

    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        """qdd = D^-1 (tau - C v - g)."""
        rhs = np.asarray(tau) - self.bias(q, v) - self.gravity(q)
        return solve_spd(self.mass_matrix(q), rhs)

    def inverse_dynamics(self, q, v, qdd) -> np.ndarray:
        """tau = D qdd + C v + g (the computed-torque law's model part)."""
        return (
            self.mass_matrix(q) @ np.asarray(qdd)
            + self.bias(q, v)
            + self.gravity(q)
        )

    # --- energy (2.10), (2.25) -------------------------------------------
    def kinetic_energy(self, q, v) -> float:
        """K = 1/2 qd^T D(q) qd, eq. (2.10)."""
        v = np.asarray(v)
        return 0.5 * v @ self.mass_matrix(q) @ v

    def potential_energy(self, q):
        """V(q), eq. (2.25), zero at the height of the base."""
        p = self.params
        s1, s12 = np.sin(q[0]), np.sin(q[0] + q[1])
        return p.gravity * (
            (p.m1 * p.lc1 + p.m2 * p.l1) * s1 + p.m2 * p.lc2 * s12
        )

    # --- outputs used by the systems -------------------------------------
    def controlled_output(self, x) -> np.ndarray:
        """[y, ydot] with y = q for the rigid arm."""
        return np.asarray(x)[:4]

    def state_names(self) -> list[str]:
        """Names of the state entries, x = [q, qdot]."""
        return ["q1", "q2", "qdot1", "qdot2"]

    def controlled_acceleration(self, x, tau) -> np.ndarray:
        """ydd for y = q: the joint accelerations."""
        x = np.asarray(x)
        return self.forward_dynamics(x[:2], x[2:], tau)

    def tip_angle(self, q) -> np.ndarray:
        """Angle of each link's tip relative to its joint frame: q itself."""
        return np.asarray(q)[:2]

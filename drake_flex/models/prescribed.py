"""The arm with its joints' motion prescribed (a servo that holds the hub
on a recorded angle, a test rig that moves it).

The equations of motion (thesis 2.38, with the elastic and damping
forces)

    M(q) qdd + h(q, qd) + G(q) + [0; K delta] + [E1 qd_j; E2 deltad]
        = B tau,  B = [I; 0],

split into the joints' rows j and the modal rows d, with the joints'
q_j, qd_j and qdd_j given: the modal rows, whose input rows are zero,
are the flexible coordinates' own dynamics

    M_dd deltadd = -(M_dj qdd_j + h_d + G_d + K delta + E2 deltad),

and the joints' rows give the torque the motion takes,

    tau = M_jj qdd_j + M_jd deltadd + h_j + G_j + E1 qd_j.
"""

from __future__ import annotations

import numpy as np

from drake_flex.base.linalg import solve_small


def prescribed_dynamics(model, delta, deltad, q_j, qd_j, qdd_j
                        ) -> tuple[np.ndarray, np.ndarray]:
    """(deltadd, tau) of ``model`` (a flexible arm model: mass_matrix,
    bias, gravity, elastic and damping forces) with the joints' motion
    q_j, qd_j, qdd_j given (module doc); any scalar type."""
    n = model.n_u
    q = np.concatenate([q_j, delta])
    v = np.concatenate([qd_j, deltad])
    M = model.mass_matrix(q)
    rest = (model.bias(q, v) + model.gravity(q) + model.elastic_forces(q)
            + model.damping_forces(v))
    qdd_j = np.asarray(qdd_j)
    # M_dd is symmetric positive definite: any scalar type, no pivoting
    deltadd = solve_small(M[n:, n:], -(M[n:, :n] @ qdd_j + rest[n:]))
    tau = M[:n, :n] @ qdd_j + M[:n, n:] @ deltadd + rest[:n]
    return deltadd, tau


__all__ = ["prescribed_dynamics"]

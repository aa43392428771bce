"""Geometric stiffening of the flexible link: its axial foreshortening to
second order, kept consistently in the Lagrangian.

A point at x along the deflected link moves inwards by
u(x) = -1/2 int_0^x w'(s)^2 ds = -1/2 delta^T A(x) delta. With the link's
absolute angle phi, Omega = phidot, and (on flex2) the elbow at l1 on a
rigid link 1 at angle q1 (theta2 = phi - q1), the kinetic energy gains,
to second order in delta,

    T_G = -1/2 Omega^2 delta^T K_G delta
          - 1/2 l1 cos(theta2) q1d Omega delta^T K_u delta
          - l1 sin(theta2) q1d (K_u delta)^T deltad,

the gravity potential V_G = -1/2 g sin(phi) delta^T K_u delta, and the tip
moves inwards by 1/2 delta^T K_tip delta, where (xi = x / L, per link)

    K_G = int_0^1 [rho A L (1 - xi^2) / 2 + M_p] Phi' Phi'^T dxi   [kg]
    K_u = int_0^1 [rho A L (1 - xi) + M_p] Phi' Phi'^T dxi / L      [kg/m]
    K_tip = int_0^1 Phi' Phi'^T dxi / L                             [1/m].

T_G = 1/2 qd^T M_G(q) qd adds M_G to the mass matrix (joint rows and
columns only: M_dd stays constant), and its Coriolis and centrifugal
forces are Mdot_G qd - dT_G/dq. At a steady spin Omega the first mode's
stiffness becomes K11 + Omega^2 ((K_G)11 - N11): the centrifugal
stiffening that the rigid-body coupling's -Omega^2 N delta alone lacks
(thesis and design 3.3 keep only the latter). Stated range: small
deflections (|w| a small fraction of L), no axial or shear strain.
"""

import numpy as np

from drake_flex.beam import gauss_legendre


def _block(n_q: int, n_u: int, s, k, g, c2, s2, l1: float, like):
    """M_G with delta^T K_G delta = s, delta^T K_u delta = k, K_u delta = g
    (the same linear form gives its time and theta2 derivatives)."""
    M = np.zeros((n_q, n_q), dtype=like)
    if n_u == 1:
        M[0, 0] = -s
        return M
    c = l1 * c2 * k
    M[0, 0] = -s - c
    M[0, 1] = M[1, 0] = -s - 0.5 * c
    M[1, 1] = -s
    M[0, 2:] = M[2:, 0] = -l1 * s2 * g
    return M


# the largest slope |w'| [rad] of a deflection along one mode up to which
# the second-order mass matrix must stay positive definite: the
# small-rotation range the expansion is meant for
CHECKED_SLOPE = 0.1


def check_positive_mass(model) -> None:
    """ValueError unless M(q) with stiffening stays positive definite for
    every single-mode deflection whose largest slope is up to
    ``CHECKED_SLOPE`` (at joint angles 0, pi/2, pi, 3 pi/2). The
    second-order terms lower the rotational inertia by delta^T (K_G - N)
    delta; where a hub is lighter than that (flex2's joint 2, 1.1e-4
    kg m^2, against its mode 2 bent to a slope of 0.1 rad), the truncated
    model is not a mechanical system any more."""
    L = model.link
    nodes, _ = gauss_legendre()
    slopes = np.max(np.abs(L.shapes.dphi(nodes)), axis=1) / L.length
    for i in range(model.n_modes):
        delta = np.zeros(model.n_modes)
        delta[i] = CHECKED_SLOPE / slopes[i]
        for angle in (0.0, 0.5 * np.pi, np.pi, 1.5 * np.pi):
            q = np.concatenate([np.full(model.n_u, angle), delta])
            if np.linalg.eigvalsh(model.mass_matrix(q))[0] <= 0.0:
                raise ValueError(
                    "geometric_stiffening does not hold on this arm: mode "
                    f"{i + 1} bent to a slope of {CHECKED_SLOPE:g} rad makes "
                    "the mass matrix indefinite (a hub lighter than the "
                    "inertia the bending removes)")


def _dtype(*arrays):
    """float, or object when any array holds AutoDiffXd or Expression."""
    return object if any(np.asarray(a).dtype == object for a in arrays) \
        else float


def _pieces(model, q):
    L, n_u = model.link, model.n_u
    delta = np.asarray(q)[n_u:]
    th2 = q[1] if n_u == 2 else 0.0 * q[0]
    return L, n_u, delta, np.cos(th2), np.sin(th2), model.elbow_arm


def stiffening_mass(model, q) -> np.ndarray:
    """M_G(q), to add to the arm's mass matrix."""
    L, n_u, delta, c2, s2, l1 = _pieces(model, q)
    Ku_delta = L.K_u @ delta
    return _block(model.n_q, n_u, delta @ L.K_G @ delta, delta @ Ku_delta,
                  Ku_delta, c2, s2, l1, _dtype(q))


def stiffening_bias(model, q, v) -> np.ndarray:
    """Mdot_G qd - dT_G/dq."""
    L, n_u, delta, c2, s2, l1 = _pieces(model, q)
    v = np.asarray(v)
    deltad = v[n_u:]
    Omega, q1d = np.sum(v[:n_u]), v[0]
    KG_delta, Ku_delta, Ku_deltad = L.K_G @ delta, L.K_u @ delta, \
        L.K_u @ deltad
    k = delta @ Ku_delta
    Mdot = _block(model.n_q, n_u, 2.0 * (delta @ L.K_G @ deltad),
                  2.0 * (delta @ Ku_deltad), Ku_deltad, c2, s2, l1,
                  _dtype(q, v))
    if n_u == 2:  # theta2 moves the elbow's terms
        Mdot = Mdot + v[1] * _block(model.n_q, n_u, 0.0 * k, k, Ku_delta,
                                    -s2, c2, l1, _dtype(q, v))
    dT_joints = [0.0 * q[0]] * n_u
    if n_u == 2:
        dT_joints[1] = (0.5 * l1 * s2 * k * q1d * Omega
                        - l1 * c2 * q1d * (Ku_delta @ deltad))
    dT_delta = (-Omega * Omega * KG_delta
                - l1 * c2 * q1d * Omega * Ku_delta
                - l1 * s2 * q1d * Ku_deltad)
    return Mdot @ v - np.concatenate([dT_joints, dT_delta])


def stiffening_potential(model, q):
    """V_G = -1/2 g sin(phi) delta^T K_u delta."""
    L, n_u, delta, _, _, _ = _pieces(model, q)
    phi = np.sum(np.asarray(q)[:n_u])
    return -0.5 * model.g * np.sin(phi) * (delta @ L.K_u @ delta)


def stiffening_gravity(model, q) -> np.ndarray:
    """dV_G/dq."""
    L, n_u, delta, _, _, _ = _pieces(model, q)
    phi = np.sum(np.asarray(q)[:n_u])
    Ku_delta = L.K_u @ delta
    joint = -0.5 * model.g * np.cos(phi) * (delta @ Ku_delta)
    return np.concatenate([[joint] * n_u,
                           -model.g * np.sin(phi) * Ku_delta])


def tip_shortening(model, q):
    """How far the tip moves inwards along the link: 1/2 delta^T K_tip
    delta [m]."""
    delta = np.asarray(q)[model.n_u:]
    return 0.5 * delta @ model.link.K_tip @ delta

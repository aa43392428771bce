"""Geometric stiffening of a planar chain's flexible link
(drake_flex.models.chain): the beam's axial foreshortening kept to second
order in its kinematics,

    r(x) = [x + u(x), w(x)],   u(x) = -1/2 delta^T G(x) delta,
    G(x) = int_0^x Phi'(s) Phi'(s)^T ds   (Phi' = dPhi/ds),

so the tip shortens, and the kinetic energy of these kinematics kept
whole: each quadrature node k of the link is a mass point with
dr_k/dq = E_k(delta) (x row -(G_k delta)^T, y row Phi_k^T at the link's
modal columns) and the velocity-product term d(E_k)/dt qd =
[-deltad^T G_k deltad, 0]. M = sum m_k J_k^T J_k stays positive
definite at every deflection."""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_flex.linalg import shared
from drake_flex.models.chain_parts import cross_z, leggauss01

SUBNODES = 24  # quadrature nodes of G(x) on [0, x]


@dataclasses.dataclass(frozen=True)
class Foreshortening:
    """A link's mass points (masses, x, Phi at the nodes) and G at each
    node and at the tip, with its modal columns in q."""

    masses: np.ndarray
    x: np.ndarray
    phi: np.ndarray  # (modes, nodes)
    G: np.ndarray  # (nodes, modes, modes)
    G_tip: np.ndarray
    phi_tip: np.ndarray
    length: float
    columns: slice


def g_matrix(modal, at: float) -> np.ndarray:
    """G(x) at x = at * L of a ModalLink, by quadrature."""
    L = modal.length
    s, ws = leggauss01(SUBNODES)
    d = modal.shapes.dphi(at * s) / L  # dPhi/dx at the subnodes
    return (d * (ws * at * L)) @ d.T


def foreshortening(modal, columns: slice, xi: np.ndarray,
                   weights: np.ndarray) -> Foreshortening:
    """The foreshortening data of a ModalLink at the nodes xi (on [0, 1],
    with their weights)."""
    return Foreshortening(
        masses=modal.mass * weights, x=modal.length * xi,
        phi=modal.shapes.phi(xi),
        G=np.array([g_matrix(modal, a) for a in xi]),
        G_tip=g_matrix(modal, 1.0),
        phi_tip=modal.phi_tip, length=modal.length, columns=columns)


def local_point(f: Foreshortening, x, phi, G, q, v, n: int):
    """(r, rd, E, edot) of the point at x along the link, in its frame:
    position, velocity, dr/dq (2 x n) and d(E)/dt qd."""
    delta, deltad = q[f.columns], v[f.columns]
    Gd = G @ delta
    E = np.zeros((2, n), dtype=np.asarray(Gd).dtype)
    E[0, f.columns] = -Gd
    E[1, f.columns] = phi
    r = np.array([x - 0.5 * (delta @ Gd), phi @ delta])
    rd = np.array([-(Gd @ deltad), phi @ deltad])
    edot = np.array([-(deltad @ G @ deltad), 0.0 * delta[0]])
    return r, rd, E, edot


def tip_point(f: Foreshortening, q, v, n: int):
    """local_point at the link's tip."""
    return local_point(f, f.length, f.phi_tip, f.G_tip, q, v, n)


def mass_points(f: Foreshortening, q, v, n: int):
    """Yield (mass, r, rd, E, edot) per node."""
    for k, m in enumerate(f.masses):
        yield (m, *local_point(f, f.x[k], f.phi[:, k], f.G[k], q, v, n))


def stiff_points(stiff, frames, q, v):
    """(mass, J, velocity-product acceleration, position) of the mass
    points of every stiffened link (``stiff[i]`` its Foreshortening, or
    None), from the base frames (R, c, o, J_o, a_o) of the chain."""
    n = np.asarray(q).size
    for i, f in enumerate(stiff):
        if f is None:
            continue
        R, c, o, Jo, ao = frames[i]
        phid = c @ v
        for m, r, rd, E, edot in mass_points(f, q, v, n):
            Rr = shared(R @ r)
            yield (m, shared(Jo + np.outer(cross_z(Rr), c) + R @ E),
                   shared(ao - phid * phid * Rr
                          + 2.0 * phid * cross_z(R @ rd) + R @ edot),
                   o + Rr)

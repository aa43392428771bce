"""Geometric stiffening of a planar chain's flexible link
(drake_flex.models.chain): the beam's axial foreshortening kept to second
order in its kinematics,

    r(x) = [x + u(x), w(x)],   u(x) = -1/2 delta^T G(x) delta,
    G(x) = int_0^x Phi'(s) Phi'^T(s) ds   (Phi' = dPhi/ds),

so the tip shortens, and the kinetic energy of these kinematics kept
whole (M = int J^T J dm stays positive definite at every deflection). In
the link's frame dr/dq = E(delta) (x row -(G delta)^T, y row Phi^T at
the link's modal columns) and d(E)/dt qd = [-deltad^T G deltad, 0]. The
link's moments of mass then keep the form of the chain's (its module
doc), with

    S = [S_x - 1/2 delta^T G_m delta, S_v^T delta],
    F = int E dm = [-(G_m delta)^T; S_v^T],
    I = I_0 + delta^T (N - G_x) delta + 1/4 delta^T H(delta) delta,
    W = int (z x r)^T E dm = W_0 + U(delta) delta - 1/2 P(delta, delta),
    N -> N + H(delta),

from the mass-weighted tensors of G (by quadrature over the link, once)

    G_m = int G dm,  G_x = int x G dm,  P_j = int Phi_j G dm,
    Q_iajb = int G_ia G_jb dm,
    U(e) = sum_j e_j P_j,  P(d, e)_j = d^T P_j e,
    H(d)_ij = sum_ab Q_iajb d_a d_b,

and the bias gains the terms ``bias_terms`` lists. The size of these
expressions does not depend on the quadrature's nodes."""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_flex.models.chain_parts import leggauss01

SUBNODES = 24  # quadrature nodes of G(x) on [0, x]


@dataclasses.dataclass(frozen=True)
class Foreshortening:
    """A stiffened link's tensors (module doc) and its tip's G and Phi,
    with its modal columns in q."""

    Gm: np.ndarray
    Gx: np.ndarray
    P: np.ndarray  # P[j] = int Phi_j G dm
    U: np.ndarray  # U[a, b, j] = P[j, a, b]
    Q: np.ndarray  # Q[i, j, a, b] = int G_ia G_jb dm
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
    """The foreshortening tensors of a ModalLink by quadrature at the
    nodes xi (on [0, 1], with their weights)."""
    dm, x, phi = modal.mass * weights, modal.length * xi, modal.shapes.phi(xi)
    G = np.array([g_matrix(modal, a) for a in xi])  # (nodes, n, n)
    P = np.einsum("k,jk,kab->jab", dm, phi, G)
    return Foreshortening(
        Gm=np.einsum("k,kab->ab", dm, G),
        Gx=np.einsum("k,kab->ab", dm * x, G),
        P=P, U=np.ascontiguousarray(np.moveaxis(P, 0, -1)),
        Q=np.einsum("k,kia,kjb->ijab", dm, G, G),
        G_tip=g_matrix(modal, 1.0), phi_tip=modal.phi_tip,
        length=modal.length, columns=columns)


def _H(f: Foreshortening, d, e) -> np.ndarray:
    """H(d, e)_ij = sum_ab Q_iajb d_a e_b (H(d) = H(d, d))."""
    return (f.Q @ e) @ d


def _U(f: Foreshortening, e) -> np.ndarray:
    """U(e) = sum_j e_j P_j."""
    return f.U @ e


def _P(f: Foreshortening, d, e) -> np.ndarray:
    """P(d, e)_j = d^T P_j e."""
    return (f.P @ e) @ d


def link_terms(f: Foreshortening, delta, S, F, I, W, N):
    """The stiffened link's (S, F, I, W, N) from the unstiffened ones
    (module doc), and H(delta)."""
    Gd, H = f.Gm @ delta, _H(f, delta, delta)
    S, F = S.copy(), F.copy()
    S[0] = S[0] - 0.5 * (delta @ Gd)
    F[0, f.columns] = -Gd
    I = I - delta @ f.Gx @ delta + 0.25 * (delta @ H @ delta)
    W = W + _U(f, delta) @ delta - 0.5 * _P(f, delta, delta)
    return S, F, I, W, N + H, H


def bias_terms(f: Foreshortening, delta, deltad, phid, H):
    """What stiffening adds to the link's bias beyond the chain's form
    with the stiffened S, F, N (module doc; ``H`` = H(delta), as
    link_terms gives it): (to the base's term, to the link's rotation c,
    to its modal columns) as

        A^T [-deltad^T G_m deltad, 0],
        c (-2 phid delta^T (G_x + 1/2 H) deltad
           + deltad^T U(delta) deltad),
        phid^2 (G_x + 1/2 H) delta + 2 phid (U(deltad) delta
           - P(delta, deltad)) + H(delta, deltad) deltad."""
    GxH = f.Gx + 0.5 * H
    base = np.array([-(deltad @ f.Gm @ deltad), 0.0 * phid])
    turn = -2.0 * phid * (delta @ GxH @ deltad) \
        + deltad @ _U(f, delta) @ deltad
    modal = phid * phid * (GxH @ delta) \
        + 2.0 * phid * (_U(f, deltad) @ delta - _P(f, delta, deltad)) \
        + _H(f, delta, deltad) @ deltad
    return base, turn, modal


def tip_point(f: Foreshortening, q, v, n: int):
    """(r, rd, E, edot) of the link's tip in its frame: position,
    velocity, dr/dq (2 x n) and d(E)/dt qd."""
    delta, deltad = q[f.columns], v[f.columns]
    Gd = f.G_tip @ delta
    E = np.zeros((2, n), dtype=np.asarray(Gd).dtype)
    E[0, f.columns] = -Gd
    E[1, f.columns] = f.phi_tip
    r = np.array([f.length - 0.5 * (delta @ Gd), f.phi_tip @ delta])
    rd = np.array([-(Gd @ deltad), f.phi_tip @ deltad])
    edot = np.array([-(deltad @ f.G_tip @ deltad), 0.0 * delta[0]])
    return r, rd, E, edot

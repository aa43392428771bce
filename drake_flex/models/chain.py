"""A planar serial chain of rigid and flexible links, derived once for any
chain from the kinetic energy of its mass (the Lagrangian of the chain's
kinematics; cf. De Luca and Siciliano 1991).

Coordinates q = [theta_1 .. theta_N, delta_1, .., delta_N] (the joints,
then each flexible link's modal amplitudes). Link i's base frame turns by

    phi_i = phi_{i-1} + theta_i + s_{i-1},   s_j = Phi_j'(1)^T delta_j / l_j

(s_j the tip slope of a flexible link j, 0 for a rigid one), so
phi_i = c_i^T q with a constant c_i. The link's point at x in [0, l_i]
is p = o_i + R(phi_i) r(x), r = [x, w_i(x)], w_i = Phi_i^T delta_i, and
o_{i+1} = p(l_i). With A = R^T J_o (J_o = d o_i / dq), b_o = R^T of the
base's velocity-product acceleration and the link's moments of mass in
its own frame (computed once, by quadrature)

    m, S = [S_x, S_v^T delta], I = I_0 + delta^T N delta, W = int x Phi dm,

the link contributes (z x S = [-S_y, S_x]; F = [0; S_v^T] and W, N
placed at the link's own modal columns)

    M_i = m A^T A + A^T (z x S) c^T + c (z x S)^T A + A^T F + F^T A
          + I c c^T + c W^T + W c^T + N,
    h_i = A^T (m b_o - phid^2 S + 2 phid z x [0, S_v^T deltad])
          + c ((z x S)^T b_o + 2 phid delta^T N deltad) + F^T b_o
          - phid^2 N delta,
    G_i = g (m J_o + R (z x S) c^T + R F)_y,

a rigid link the same with S = [m l_c, 0], I = its inertia about the
joint and no modal terms. Hubs (mass at o_i, inertia turning with phi_i)
and the payload (at the last tip, turning with the tip's slope) are point
masses and inertias; [0; K delta] and the damping [E1 qd_j; E2 deltad]
complete M qdd + h + G + [0; K delta] + damping = [tau; 0]. Each flexible
link's shapes are clamped-mass shapes for the load it carries (the mass of
everything beyond it and that load's inertia about its tip, the arm
stretched out). Scalar-generic: float, AutoDiffXd, Expression.
A flexible link whose beam has ``geometric_stiffening`` keeps its axial
foreshortening to second order in its kinematics and the whole kinetic
energy of it, through its moments of mass
(drake_flex.models.chain_stiffening). Limits: small strains and
rotations, no axial or shear deformation.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_flex.models.beam import damping_matrix
from drake_flex.models.chain_parts import (
    FlexibleLink,
    Hub,
    Moments,
    RigidLink,
    carried_load,
    cross_z,
    leggauss01,
)
from drake_flex.models.chain_stiffening import (
    bias_terms,
    foreshortening,
    g_matrix,
    link_terms,
    tip_point,
)
from drake_flex.models.flexible import make_link


def _rotation(phi):
    return np.array([[np.cos(phi), -np.sin(phi)],
                     [np.sin(phi), np.cos(phi)]])


class PlanarChain:
    """The chain's model (module doc): ``mass_matrix``, ``bias``,
    ``gravity``, ``elastic_forces``, ``damping_forces``, ``point``
    (kinematics of any point along a link), ``kinetic_energy``,
    ``potential_energy``, ``forward_dynamics``.

    ``shapes``: per link, a ModeShapes basis to keep (None: the
    clamped-mass shapes of the load the link carries)."""

    def __init__(self, links, hubs=None, payload_mass: float = 0.0,
                 payload_inertia: float = 0.0, gravity: float = 0.0,
                 hub_damping=0.0, nodes: int = 40, shapes=None) -> None:
        self.links = list(links)
        n = len(self.links)
        self.hubs = list(hubs) if hubs is not None else [Hub()] * n
        if len(self.hubs) != n:
            raise ValueError(f"a chain of {n} links needs {n} hubs, got "
                             f"{len(self.hubs)}")
        self.payload_mass, self.payload_inertia = payload_mass, payload_inertia
        self.nodes = nodes  # the quadrature's, for drake_flex.models.chains
        self.g, self.n_u = float(gravity), n
        self.E1 = np.broadcast_to(np.asarray(hub_damping, float), (n,))
        shapes = list(shapes) if shapes is not None else [None] * n
        self.modal, self.offsets, start = [None] * n, [], n
        for i, link in enumerate(self.links):
            if isinstance(link, FlexibleLink):
                mass, inertia = carried_load(self.links, self.hubs, i,
                                             self.payload_mass,
                                             self.payload_inertia)
                beam = dataclasses.replace(link.beam, payload_mass=mass,
                                           payload_inertia=inertia)
                self.modal[i] = make_link(beam, link.n_modes, shapes[i])
                self.offsets.append(slice(start, start + link.n_modes))
                start += link.n_modes
            else:
                self.offsets.append(slice(start, start))
        self.n_q = start
        xi, weights = leggauss01(nodes)
        self.stiff = [foreshortening(m, self.offsets[i], xi, weights)
                      if m is not None and link.beam.geometric_stiffening
                      else None for i, (m, link) in
                      enumerate(zip(self.modal, self.links, strict=True))]
        self.moments = [dataclasses.replace(self._moments(i, xi, weights),
                                            stiff=self.stiff[i])
                        for i in range(n)]
        self.K = np.zeros((self.n_q, self.n_q))
        self.E2 = np.zeros((self.n_q, self.n_q))
        for i, link in enumerate(self.links):
            if self.modal[i] is not None:
                sl = self.offsets[i]
                self.K[sl, sl] = self.modal[i].K
                self.E2[sl, sl] = damping_matrix(self.modal[i],
                                                 link.beam.damping_ratios)

    def _moments(self, i: int, xi, weights) -> Moments:
        link = self.links[i]
        if isinstance(link, RigidLink):
            return Moments(link.mass, link.mass * link.com,
                            link.inertia + link.mass * link.com**2)
        m = self.modal[i]
        dm, x, phi = m.mass * weights, m.length * xi, m.shapes.phi(xi)
        return Moments(m.mass, dm @ x, dm @ x**2, phi @ dm,
                        phi @ (dm * x), (phi * dm) @ phi.T, self.offsets[i])

    # --- kinematics -------------------------------------------------------
    def _frames(self, q, v):
        """Per link: (R, c, o, J_o, a_o) of its base frame, then the
        payload's; a_o is the base's velocity-product acceleration."""
        q, v = np.asarray(q), np.asarray(v)
        n, zero = self.n_q, 0.0 * q[0]
        phi, c = zero, np.zeros(n)
        o, Jo, ao = np.array([zero, zero]), np.zeros((2, n)), \
            np.array([zero, zero])
        for i, link in enumerate(self.links):
            c = c.copy()
            c[i] += 1.0
            phi = phi + q[i]
            R = _rotation(phi)
            yield R, c, o, Jo, ao
            dr, edot = np.zeros((2, n)), np.zeros(2)
            if isinstance(link, RigidLink):
                r, rd = np.array([link.length, zero]), np.zeros(2)
            elif self.stiff[i] is not None:
                r, rd, dr, edot = tip_point(self.stiff[i], q, v, n)
            else:
                sl, m = self.offsets[i], self.modal[i]
                dr[1, sl] = m.phi_tip
                r = np.array([m.length + zero, m.phi_tip @ q[sl]])
                rd = np.array([zero, m.phi_tip @ v[sl]])
            phid, Rr = c @ v, R @ r
            o = o + Rr
            Jo = Jo + np.outer(cross_z(Rr), c) + R @ dr
            ao = ao - phid * phid * Rr + 2.0 * phid * cross_z(R @ rd) \
                + R @ edot
            if not isinstance(link, RigidLink):  # the next base turns
                c = c.copy()                       # with the tip's slope
                slope = self.modal[i].dphi_tip / self.modal[i].length
                c[self.offsets[i]] += slope
                phi = phi + slope @ q[self.offsets[i]]
        yield _rotation(phi), c, o, Jo, ao

    def _link_terms(self, body: Moments, q):
        """(S, z x S, F, placed W, placed N, I, H) of a link at q; H the
        stiffened link's H(delta) (drake_flex.models.chain_stiffening), or
        None."""
        q = np.asarray(q)
        n, zero, like = self.n_q, 0.0 * q[0], q.dtype
        F, Wn, Nn = (np.zeros(shape, like) for shape in ((2, n), n, (n, n)))
        S, I = np.array([body.Sx + zero, zero], like), body.I0 + zero
        H = None
        if body.columns is not None:
            sl, delta = body.columns, q[body.columns]
            S[1] = body.Sv @ delta
            I = I + delta @ body.N @ delta
            F[1, sl], W, N = body.Sv, body.W, body.N
            if body.stiff is not None:
                S, F, I, W, N, H = link_terms(body.stiff, delta, S, F, I,
                                              W, N)
            Wn[sl], Nn[sl, sl] = W, N
        return S, cross_z(S), F, Wn, Nn, I, H

    def point(self, q, link: int, xi: float):
        """The position of link ``link``'s point at ``xi`` in [0, 1]."""
        q = np.asarray(q)
        R, _, o, _, _ = list(self._frames(q, 0.0 * q))[link]
        body = self.links[link]
        if isinstance(body, RigidLink):
            r = np.array([body.length * xi, 0.0 * q[0]])
        else:
            m, delta = self.modal[link], q[self.offsets[link]]
            u = 0.0 if self.stiff[link] is None else \
                -0.5 * delta @ g_matrix(m, xi) @ delta
            r = np.array([m.length * xi + u,
                          m.shapes.phi(np.array([xi]))[:, 0] @ delta])
        return o + R @ r

    # --- equations of motion ---------------------------------------------
    def dynamics(self, q, v, parts: str = "MhG"):
        """(M, h, G) at (q, v) from one pass over the links' frames (each
        None unless named in ``parts``)."""
        q, v = np.asarray(q), np.asarray(v)
        zero, n = 0.0 * q[0], self.n_q
        M = np.zeros((n, n)) * zero if "M" in parts else None
        h = np.zeros(n) * zero if "h" in parts else None
        G = np.zeros(n) * zero if "G" in parts else None
        frames = list(self._frames(q, v if h is not None else 0.0 * q))
        for body, hub, (R, c, _, Jo, ao) in zip(self.moments, self.hubs,
                                                frames, strict=False):
            A, mass = R.T @ Jo, body.m + hub.mass
            S, zS, F, Wn, Nn, I, H = self._link_terms(body, q)
            if M is not None:  # u c^T + c u^T holds the terms in c
                AF = A.T @ F
                u = A.T @ zS + Wn + 0.5 * (I + hub.inertia) * c
                M = M + mass * (A.T @ A) + AF + AF.T + np.outer(u, c) \
                    + np.outer(c, u) + Nn
            if h is not None:
                b, phid = R.T @ ao, c @ v
                h = h + A.T @ (mass * b - phid * phid * S
                               + 2.0 * phid * cross_z(F @ v)) \
                    + c * (zS @ b + 2.0 * phid * (q @ Nn @ v)) + F.T @ b \
                    - phid * phid * (Nn @ q)
                if body.stiff is not None:
                    sl = body.columns
                    base, turn, modal = bias_terms(body.stiff, q[sl], v[sl],
                                                   phid, H)
                    h = h + A.T @ base + c * turn
                    h[sl] = h[sl] + modal
            if G is not None:
                G = G + mass * Jo[1] + (R @ zS)[1] * c + (R @ F)[1]
        _, c, _, Jo, ao = frames[-1]
        mp = self.payload_mass
        if M is not None:
            M = M + mp * (Jo.T @ Jo) + self.payload_inertia * np.outer(c, c)
        if h is not None:
            h = h + mp * (Jo.T @ ao)
        if G is not None:
            G = self.g * (G + mp * Jo[1])
        return M, h, G

    def mass_matrix(self, q):
        return self.dynamics(q, 0.0 * np.asarray(q), "M")[0]

    def bias(self, q, v):
        return self.dynamics(q, v, "h")[1]

    def gravity(self, q):
        return self.dynamics(q, 0.0 * np.asarray(q), "G")[2]

    def elastic_forces(self, q):
        return self.K @ np.asarray(q)

    def damping_forces(self, v):
        v = np.asarray(v)
        joints = np.concatenate([self.E1 * v[:self.n_u],
                                 0.0 * v[self.n_u:]])
        return joints + self.E2 @ v

    def input_matrix(self):
        B = np.zeros((self.n_q, self.n_u))
        B[:self.n_u] = np.eye(self.n_u)
        return B

    def forward_dynamics(self, q, v, tau):
        M, h, G = self.dynamics(q, v)
        rhs = (self.input_matrix() @ np.asarray(tau) - h - G
               - self.elastic_forces(q) - self.damping_forces(v))
        return np.linalg.solve(np.asarray(M, float), np.asarray(rhs, float))

    def kinetic_energy(self, q, v):
        v = np.asarray(v)
        return 0.5 * v @ self.mass_matrix(q) @ v

    def potential_energy(self, q):
        q = np.asarray(q)
        V = 0.5 * q @ self.K @ q
        frames = list(self._frames(q, 0.0 * q))
        for body, hub, (R, _, o, _, _) in zip(self.moments, self.hubs,
                                              frames, strict=False):
            S = self._link_terms(body, q)[0]
            V = V + self.g * ((body.m + hub.mass) * o[1] + (R @ S)[1])
        return V + self.g * self.payload_mass * frames[-1][2][1]

    def forward_kinematics(self, q):
        """The tip's position (the last link's end)."""
        return self.point(q, self.n_u - 1, 1.0)

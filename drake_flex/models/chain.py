"""A planar serial chain of rigid and flexible links, derived once for any
chain by d'Alembert's principle over its mass points (the Lagrangian of
the chain's kinematics; cf. De Luca and Siciliano 1991).

Coordinates q = [theta_1 .. theta_N, delta_1, .., delta_N] (the joints,
then each flexible link's modal amplitudes). Link i's base frame turns by

    phi_i = phi_{i-1} + theta_i + s_{i-1},   s_j = Phi_j'(1)^T delta_j / l_j

(s_j the tip slope of a flexible link j, 0 for a rigid one), and its point
at xi in [0, 1] is p = o_i + R(phi_i) [l_i xi, w_i(xi)], w_i = Phi_i^T
delta_i; o_{i+1} = p(1). Each link is a set of mass points: Gauss-Legendre
nodes of its uniform mass (flexible), or its centre of mass with its
inertia (rigid); a hub at joint i (mass at o_i, inertia turning with
phi_i) and the payload at the last tip (inertia turning with phi_N + s_N)
complete it. With J_k = d p_k / dq and the velocity-product acceleration
a_k = J_k' qd = -phid^2 R r + 2 phid z x R rd (+ the base's),

    M = sum_k m_k J_k^T J_k + sum_b I_b c_b^T c_b,
    h = sum_k m_k J_k^T a_k,   G = g sum_k m_k J_{k,y}^T,

plus [0; K delta] and the damping [E1 qd_j; E2 deltad] per link. Each
flexible link's shapes are clamped-mass shapes for the load it carries
(the mass of everything beyond it and that load's inertia about its tip,
the arm stretched out). Scalar-generic: float, AutoDiffXd, Expression.
Limits: small strains and rotations, no axial or shear deformation, no
geometric stiffening.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_flex.beam import damping_matrix
from drake_flex.models.flexible import make_link
from drake_flex.params import BeamParams


@dataclasses.dataclass
class RigidLink:
    """A rigid link: length, mass, centre of mass (from its joint) and
    inertia about the centre of mass (SI)."""

    length: float
    mass: float
    com: float
    inertia: float


@dataclasses.dataclass
class FlexibleLink:
    """An Euler-Bernoulli link by ``n_modes`` assumed modes; ``beam``'s
    payload fields are ignored (the chain sets the load it carries)."""

    beam: BeamParams
    n_modes: int = 2


@dataclasses.dataclass
class Hub:
    """The body at a joint: mass (at the joint) and inertia (turning with
    the link it drives)."""

    mass: float = 0.0
    inertia: float = 0.0


def _leggauss01(n: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


def _cross_z(r):
    """z x r for a planar vector r."""
    return np.array([-r[1], r[0]])


class PlanarChain:
    """The chain's model (module doc): ``mass_matrix``, ``bias``,
    ``gravity``, ``elastic_forces``, ``damping_forces``, ``point``
    (kinematics of any point along a link), ``kinetic_energy``,
    ``potential_energy``, ``forward_dynamics``."""

    def __init__(self, links, hubs=None, payload_mass: float = 0.0,
                 payload_inertia: float = 0.0, gravity: float = 0.0,
                 hub_damping=0.0, nodes: int = 40) -> None:
        self.links = list(links)
        n = len(self.links)
        self.hubs = list(hubs) if hubs is not None else [Hub()] * n
        if len(self.hubs) != n:
            raise ValueError(f"a chain of {n} links needs {n} hubs, got "
                             f"{len(self.hubs)}")
        self.payload_mass, self.payload_inertia = payload_mass, \
            payload_inertia
        self.g, self.n_u = float(gravity), n
        self.E1 = np.broadcast_to(np.asarray(hub_damping, float), (n,))
        self.modal = [None] * n
        self.offsets, start = [], n
        for i, link in enumerate(self.links):
            if isinstance(link, FlexibleLink):
                mass, inertia = self._load(i)
                beam = dataclasses.replace(link.beam, payload_mass=mass,
                                           payload_inertia=inertia)
                self.modal[i] = make_link(beam, link.n_modes)
                self.offsets.append(slice(start, start + link.n_modes))
                start += link.n_modes
            else:
                self.offsets.append(slice(start, start))
        self.n_q = start
        self.xi, weights = _leggauss01(nodes)
        self._points = []  # per flexible link: masses, shapes, tip slope
        for i in range(n):
            if self.modal[i] is None:
                self._points.append(None)
                continue
            m = self.modal[i]
            self._points.append((m.mass * weights, m.shapes.phi(self.xi),
                                 m.shapes.dphi(np.ones(1))[:, 0]
                                 / m.length))
        self.K = np.zeros((self.n_q, self.n_q))
        self.E2 = np.zeros((self.n_q, self.n_q))
        for i, link in enumerate(self.links):
            if self.modal[i] is not None:
                sl = self.offsets[i]
                self.K[sl, sl] = self.modal[i].K
                self.E2[sl, sl] = damping_matrix(self.modal[i],
                                                 link.beam.damping_ratios)

    def _load(self, i: int) -> tuple[float, float]:
        """Mass beyond link i and its inertia about link i's tip, the arm
        stretched out (the clamped-mass shapes' load)."""
        mass, inertia, x = 0.0, 0.0, 0.0  # x: distance from the tip
        for j in range(i + 1, len(self.links)):
            hub = self.hubs[j]
            mass += hub.mass
            inertia += hub.inertia + hub.mass * x * x
            link = self.links[j]
            if isinstance(link, RigidLink):
                c = x + link.com
                mass += link.mass
                inertia += link.inertia + link.mass * c * c
                x += link.length
            else:
                m, L = link.beam.mass, link.beam.length
                mass += m
                inertia += m * (L * L / 3.0 + x * L + x * x)
                x += L
        mass += self.payload_mass
        inertia += self.payload_inertia + self.payload_mass * x * x
        return mass, inertia

    # --- kinematics -------------------------------------------------------
    def _walk(self, q, v):
        """Yield per body: (kind, mass or inertia, J (2 x n) or c (n,),
        the point's velocity-product acceleration), and collect the tip."""
        q, v = np.asarray(q), np.asarray(v)
        n = self.n_q
        phi, c = 0.0 * q[0], np.zeros(n)  # the base angle and d phi/dq
        o, Jo, ao = np.array([0.0 * q[0]] * 2), np.zeros((2, n)), \
            np.array([0.0 * q[0]] * 2)
        for i, link in enumerate(self.links):
            c = c.copy()
            c[i] += 1.0
            phi = phi + q[i]
            phid = c @ v
            hub = self.hubs[i]
            yield "point", hub.mass, Jo, ao, o
            yield "inertia", hub.inertia, c, None, None
            R = np.array([[np.cos(phi), -np.sin(phi)],
                          [np.sin(phi), np.cos(phi)]])
            if isinstance(link, RigidLink):
                bodies = [(np.array([link.com, 0.0]), np.zeros(2),
                           np.zeros((2, n)), link.mass)]
                tip = (np.array([link.length, 0.0]), np.zeros(2),
                       np.zeros((2, n)))
                yield "inertia", link.inertia, c, None, None
            else:
                sl = self.offsets[i]
                masses, shapes, slope = self._points[i]
                delta, deltad = q[sl], v[sl]
                L = self.modal[i].length
                bodies = []
                for k in range(self.xi.size):
                    dr = np.zeros((2, n))
                    dr[1, sl] = shapes[:, k]
                    bodies.append((np.array([L * self.xi[k],
                                             shapes[:, k] @ delta]),
                                   np.array([0.0, shapes[:, k] @ deltad]),
                                   dr, masses[k]))
                phi_tip = self.modal[i].phi_tip
                dr = np.zeros((2, n))
                dr[1, sl] = phi_tip
                tip = (np.array([L, phi_tip @ delta]),
                       np.array([0.0, phi_tip @ deltad]), dr)
            for r, rd, dr, mass in bodies:
                p, J, a = self._point(o, Jo, ao, R, c, phid, r, rd, dr)
                yield "point", mass, J, a, p
            o, Jo, ao = self._point(o, Jo, ao, R, c, phid, *tip)
            if not isinstance(link, RigidLink):  # the next base turns
                c = c.copy()                       # with the tip's slope
                c[self.offsets[i]] += slope
                phi = phi + slope @ q[self.offsets[i]]
        yield "point", self.payload_mass, Jo, ao, o
        yield "inertia", self.payload_inertia, c, None, None

    @staticmethod
    def _point(o, Jo, ao, R, c, phid, r, rd, dr):
        """Position, Jacobian and velocity-product acceleration of o + R r
        (r with velocity rd = dr qd)."""
        Rr, Rrd = R @ r, R @ rd
        p = o + Rr
        J = Jo + np.outer(_cross_z(Rr), c) + R @ dr
        a = ao - phid * phid * Rr + 2.0 * phid * _cross_z(Rrd)
        return p, J, a

    def point(self, q, link: int, xi: float):
        """The position of link ``link``'s point at ``xi`` in [0, 1]."""
        q = np.asarray(q)
        o, phi = np.zeros(2) * (0.0 * q[0]), 0.0 * q[0]
        for i, body in enumerate(self.links[:link + 1]):
            phi = phi + q[i]
            R = np.array([[np.cos(phi), -np.sin(phi)],
                          [np.sin(phi), np.cos(phi)]])
            at = xi if i == link else 1.0
            if isinstance(body, RigidLink):
                r = np.array([body.length * at, 0.0])
            else:
                sl, m = self.offsets[i], self.modal[i]
                r = np.array([m.length * at, m.shapes.phi(np.array([at]))
                              [:, 0] @ q[sl]])
                if i < link:
                    phi = phi + self._points[i][2] @ q[sl]
            if i < link:
                o = o + R @ r
        return o + R @ r

    # --- equations of motion ---------------------------------------------
    def mass_matrix(self, q):
        v = np.zeros(self.n_q)
        M = np.zeros((self.n_q, self.n_q)) * (0.0 * q[0])
        for kind, m, J, _, _ in self._walk(q, v):
            if m == 0.0:
                continue
            M = M + (m * (J.T @ J) if kind == "point" else
                     m * np.outer(J, J))
        return M

    def bias(self, q, v):
        h = np.zeros(self.n_q) * (0.0 * q[0])
        for kind, m, J, a, _ in self._walk(q, v):
            if kind == "point" and m != 0.0:
                h = h + m * (J.T @ a)
        return h

    def gravity(self, q):
        G = np.zeros(self.n_q) * (0.0 * q[0])
        for kind, m, J, _, _ in self._walk(q, np.zeros(self.n_q)):
            if kind == "point" and m != 0.0:
                G = G + self.g * m * J[1]
        return G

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
        rhs = (self.input_matrix() @ np.asarray(tau) - self.bias(q, v)
               - self.gravity(q) - self.elastic_forces(q)
               - self.damping_forces(v))
        return np.linalg.solve(np.asarray(self.mass_matrix(q), float),
                               np.asarray(rhs, float))

    def kinetic_energy(self, q, v):
        v = np.asarray(v)
        return 0.5 * v @ self.mass_matrix(q) @ v

    def potential_energy(self, q):
        V = 0.5 * np.asarray(q) @ self.K @ np.asarray(q)
        for kind, m, _, _, p in self._walk(q, np.zeros(self.n_q)):
            if kind == "point" and m != 0.0:
                V = V + self.g * m * p[1]
        return V

    def forward_kinematics(self, q):
        """The tip's position (the last link's end)."""
        return self.point(q, self.n_u - 1, 1.0)

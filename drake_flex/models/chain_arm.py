"""A flexible arm model on a planar chain (drake_flex.models.chain): the
interface the plants and the laws use (M, h, G, [0; K delta], damping,
the redefined output per flexible link, kinematics, energies), for an arm
with any number of flexible links."""

from __future__ import annotations

import copy

import numpy as np

from drake_flex.base.linalg import shared, solve_spd
from drake_flex.models.chain import PlanarChain
from drake_flex.models.chain_parts import FlexibleLink
from drake_flex.models.chains import varied
from drake_flex.models.flexible import FlexibleArmModel


class ChainArmModel(FlexibleArmModel):
    """The arm of ``chain`` with the output weights ``alpha`` (per joint;
    a rigid link's entry has no effect).

    Unlike the one-flexible-link models, M_dd depends on the
    configuration (link 1's modes carry link 2): a symbolic solve takes
    the Schur complement on the last link's own block, which is constant,
    and an LDL^T of the rest (``solve_mass``).
    """

    params = None  # a shipped arm's parameters (its subclass sets them)

    def __init__(self, chain: PlanarChain, alpha, armature=None) -> None:
        """``armature``: each joint's reflected rotor inertia J_m G^2
        [kg m^2] (drake_flex.models.motor), added to M's joint diagonal;
        None: the parameters' ``armature`` (a shipped arm), else none."""
        self.chain = chain
        self.n_u = self.n_links = chain.n_u
        self.n_q = chain.n_q
        self.n_modes = chain.n_q - chain.n_u
        self.modes_per_link = max((link.n_modes for link in chain.links
                                   if isinstance(link, FlexibleLink)),
                                  default=0)
        self.g = chain.g
        n = self.n_u
        self.K = chain.K[n:, n:]
        self.E2 = chain.E2[n:, n:]
        self.E1 = np.array(chain.E1, float)
        alpha = np.asarray(alpha, float)
        if alpha.size not in (1, n):
            raise ValueError(f"alpha: one output weight or one per joint "
                             f"({n}), got {alpha.size}")
        self.alpha = np.broadcast_to(alpha.ravel(), (n,)).copy()
        if armature is None:
            armature = getattr(self.params, "armature", None) or 0.0
        self.armature = np.broadcast_to(
            np.asarray(armature, float).ravel(), (n,)).copy()
        self.stiffening = any(f is not None for f in chain.stiff)
        self._split = self._constant_block()
        self._Mdd_inv = np.linalg.inv(np.asarray(self.mass_matrix(
            np.zeros(self.n_q)), float)[self._split:, self._split:])

    @property
    def flexible_links(self) -> list:
        n = self.n_u
        return [(i, m, slice(c.start - n, c.stop - n)) for i, (m, c) in
                enumerate(zip(self.chain.modal, self.chain.offsets,
                              strict=True)) if m is not None]

    def link_beams(self) -> list:
        """The beam of each flexible link, in flexible_links' order."""
        return [self.chain.links[i].beam for i, _, _ in self.flexible_links]

    def mode_basis(self):
        return [m.shapes if m is not None else None
                for m in self.chain.modal]

    def with_modes(self, n_modes: int) -> ChainArmModel:
        """The same arm with ``n_modes`` per flexible link (a shipped arm:
        from its parameters, with its own damping rule); a rigid arm is
        itself."""
        if not self.flexible_links:
            return self
        if self.params is not None:
            return type(self)(copy.deepcopy(self.params), n_modes)
        return ChainArmModel(varied(self.chain, n_modes=n_modes),
                             self.alpha, self.armature)

    def with_damping_ratio(self, zeta: float) -> ChainArmModel:
        """The same arm with every mode damped by the ratio ``zeta``; a
        rigid arm is itself."""
        if not self.flexible_links:
            return self
        if self.params is not None:
            return type(self)(self.params_with(damping_ratio=zeta),
                              self.modes_per_link)
        return ChainArmModel(varied(self.chain, damping_ratio=zeta),
                             self.alpha, self.armature)

    def mass_matrix(self, q) -> np.ndarray:
        """M(q) of the chain (drake_flex.models.chain), the armature on
        its joint diagonal."""
        return self.with_armature(self.chain.mass_matrix(q))

    def with_armature(self, M):
        """M with each joint's reflected rotor inertia on its diagonal."""
        if not np.any(self.armature):
            return M
        M = np.array(M)
        for j, a in enumerate(self.armature):
            M[j, j] = M[j, j] + a
        return M

    def bias(self, q, v) -> np.ndarray:
        """h(q, qd): Coriolis and centrifugal terms."""
        return self.chain.bias(q, v)

    def gravity(self, q) -> np.ndarray:
        """G(q) = dV_g/dq."""
        return self.chain.gravity(q)

    def gravity_potential(self, q):
        """V_g (zero at the base's height)."""
        _, delta = self.split(q)
        return self.chain.potential_energy(q) - 0.5 * delta @ self.K @ delta

    def _constant_block(self) -> int:
        """The first row of M's trailing constant block: the last link's
        modes when it is flexible (its own mass in its own frame), checked
        at two configurations; n_q when there is none."""
        links = self.flexible_links
        if not links or links[-1][0] != self.n_u - 1:
            return self.n_q
        start = self.n_u + links[-1][2].start
        rng = np.random.default_rng(0)
        a, b = (np.asarray(self.mass_matrix(rng.normal(size=self.n_q)),
                           float)[start:, start:] for _ in range(2))
        return start if np.allclose(a, b, rtol=1e-13, atol=0.0) \
            else self.n_q

    def solve_mass(self, q, b) -> np.ndarray:
        """M(q)^-1 b: ``np.linalg.solve`` on floats; other scalars: the
        Schur complement on the constant trailing block (the last link's
        modes, its inverse a float matrix computed once), then an LDL^T of
        the rest (n_u + the other links' modes), its pivots shared
        (``linalg.solve_spd``)."""
        return self._solve(self.mass_matrix(q), b)

    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        """qdd = M^-1 (B tau - h - G - [0; K delta] - damping), M, h and G
        from one pass over the chain."""
        M, h, G = self.chain.dynamics(q, v)
        return self._solve(M, self.net_forces(q, v, tau, h, G))

    def _solve(self, M, b) -> np.ndarray:
        b = np.asarray(b)
        if M.dtype != object and b.dtype != object:
            return np.linalg.solve(M, b)
        k = self._split
        cols = b.reshape(b.shape[0], -1)
        if k == self.n_q:
            x = solve_spd(shared(M), cols)
        else:
            Mjd = shared(M[:k, k:])
            W = shared(Mjd @ self._Mdd_inv)
            xj = solve_spd(shared(M[:k, :k] - W @ Mjd.T),
                           shared(cols[:k] - W @ cols[k:]))
            x = np.vstack([xj, self._Mdd_inv @ (cols[k:] - Mjd.T @ xj)])
        return x[:, 0] if b.ndim == 1 else x

    def forward_kinematics(self, q) -> np.ndarray:
        """The tip's position including the deflections."""
        return self.chain.forward_kinematics(q)

    def joint_positions(self, q) -> np.ndarray:
        """Each link's base (n_u x 2, for drawing)."""
        q = np.asarray(q, float)
        return np.array([self.chain.point(q, i, 0.0)
                         for i in range(self.n_u)])

    def link_points(self, q, samples: int = 21) -> np.ndarray:
        """The base, then points along each deflected link, a rigid one's
        end only (float)."""
        q = np.asarray(q, float)
        xi = np.linspace(0.0, 1.0, samples)
        points = [np.zeros(2)]
        for i, modal in enumerate(self.chain.modal):
            along = xi[1:] if modal is not None else xi[-1:]
            points += [self.chain.point(q, i, x) for x in along]
        return np.array(points)

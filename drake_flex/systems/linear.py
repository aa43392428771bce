"""Linear analysis of a plant about a configuration, from Drake's
``Linearize``: natural frequencies and mode shapes (hub free and hub
clamped), the transmission zeros of the torque-to-output channel for any
output weight alpha (y = q + alpha w(l)/l: alpha = 0 the joint angle,
alpha = 1 the tip angle), the alpha at which they cross into the right
half-plane, and the channels' frequency responses (python-control).

The zeros of C(sI - A)^-1 B + D are the finite generalised eigenvalues of
the Rosenbrock pencil ([[A, B], [C, D]], [[I, 0], [0, 0]]) (square
systems: one output per joint).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.systems.primitives import Linearize
import scipy.linalg


@dataclasses.dataclass
class PlantLinearization:
    """x' = A x + B u about ``q`` at rest (u0 holds it), x the plant's
    state [q, v] with q = [joints, delta]."""

    A: np.ndarray
    B: np.ndarray
    q: np.ndarray
    u0: np.ndarray


def equilibrium(model, q_joints) -> tuple[np.ndarray, np.ndarray]:
    """(q, u0): the joints at ``q_joints``, the beam at rest under gravity
    (K delta + G_delta(q) = 0, Newton), u0 the joint torques that hold it."""
    n, nq = model.n_u, model.n_q
    q = np.zeros(nq)
    q[:n] = np.asarray(q_joints, float)
    if nq > n:
        for _ in range(50):
            r = (np.asarray(model.gravity(q), float)
                 + model.elastic_forces(q))[n:]
            if np.max(np.abs(r), initial=0.0) < 1e-13:
                break
            # K dominates d/d delta; gravity's part is second order
            q[n:] -= np.linalg.solve(model.K, r)
    statics = np.asarray(model.gravity(q), float)
    if nq > n:
        statics = statics + model.elastic_forces(q)
    return q, statics[:n]


def linearize_plant(plant, q_joints=None) -> PlantLinearization:
    """Drake's ``Linearize`` of ``plant`` about its joints at ``q_joints``
    (default 0), the beam in its static equilibrium, at rest."""
    model = plant.model
    q_joints = np.zeros(model.n_u) if q_joints is None else q_joints
    q, u0 = equilibrium(model, q_joints)
    context = plant.CreateDefaultContext()
    context.SetContinuousState(np.concatenate([q, np.zeros(model.n_q)]))
    plant.GetInputPort("actuation").FixValue(context, u0)
    linear = Linearize(
        plant, context,
        input_port_index=plant.GetInputPort("actuation").get_index(),
        output_port_index=plant.GetOutputPort("state").get_index())
    return PlantLinearization(linear.A(), linear.B(), q, u0)


def output_matrix(model, alpha) -> np.ndarray:
    """C of y = q_joints + psi(alpha) delta on the state [q, v]."""
    n, m = model.n_u, model.n_q - model.n_u
    C = np.zeros((n, 2 * model.n_q))
    C[:, :n] = np.eye(n)
    if m:
        C[:, n:model.n_q] = model.psi(alpha)
    return C


def transmission_zeros(lin: PlantLinearization, C: np.ndarray) -> np.ndarray:
    """The finite transmission zeros of (A, B, C, 0), square."""
    n_x, n_u = lin.B.shape
    pencil = np.block([[lin.A, lin.B], [C, np.zeros((C.shape[0], n_u))]])
    E = np.zeros_like(pencil)
    E[:n_x, :n_x] = np.eye(n_x)
    values = scipy.linalg.eigvals(pencil, E)
    return np.sort_complex(values[np.isfinite(values)])


def zero_locus(plant, alphas, q_joints=None) -> list[np.ndarray]:
    """The zeros of the torque-to-y_alpha channel for each alpha."""
    lin = linearize_plant(plant, q_joints)
    return [transmission_zeros(lin, output_matrix(plant.model, a))
            for a in alphas]


def alpha_star_from_zeros(plant, q_joints=None, tol: float = 1e-5,
                          hi: float = 1.5) -> float:
    """The smallest alpha at which a transmission zero of the torque-to-
    y_alpha channel enters the right half-plane (bisection after a scan);
    inf when none does up to ``hi``."""
    lin = linearize_plant(plant, q_joints)

    def unstable(alpha: float) -> bool:
        z = transmission_zeros(lin, output_matrix(plant.model, alpha))
        return bool(np.any(z.real > 1e-9))

    grid = np.linspace(0.0, hi, 151)
    flags = [unstable(a) for a in grid]
    if not any(flags):
        return float("inf")
    k = flags.index(True)
    if k == 0:
        return 0.0
    lo, up = grid[k - 1], grid[k]
    while up - lo > tol:
        mid = 0.5 * (lo + up)
        lo, up = (lo, mid) if unstable(mid) else (mid, up)
    return float(0.5 * (lo + up))


@dataclasses.dataclass
class Modes:
    """Undamped natural frequencies [rad/s] and the deflected shapes of
    the flexible links w(xi) [m] for each mode (unit modal amplitude of
    its largest entry; link k's xi on [k, k + 1]), hub free (joints free)
    and hub clamped (joints held)."""

    free: np.ndarray
    clamped: np.ndarray
    xi: np.ndarray
    free_shapes: np.ndarray  # (mode, xi)
    clamped_shapes: np.ndarray


def modes(model, q_joints=None, samples: int = 41) -> Modes:
    """Natural frequencies and shapes at a configuration: generalised
    eigenvalues of (K, M(q)) over [joints, delta] (hub free; the joints'
    rigid-body zeros dropped) and of (K, M_dd(q)) (hub clamped)."""
    n = model.n_u
    q_joints = np.zeros(n) if q_joints is None else q_joints
    q, _ = equilibrium(model, q_joints)
    M = np.asarray(model.mass_matrix(q), float)
    Kfull = np.zeros_like(M)
    Kfull[n:, n:] = model.K
    xi = np.linspace(0.0, 1.0, samples)
    links = model.flexible_links
    # w along the flexible links, link k's xi on [k, k + 1]
    phi = np.zeros((model.n_modes, samples * len(links)))
    for k, (_, link, cols) in enumerate(links):
        phi[cols, k * samples:(k + 1) * samples] = link.shapes.phi(xi)
    xi = np.concatenate([k + xi for k in range(len(links))])

    def solve(K, Mass, take):
        lam, vec = scipy.linalg.eigh(K, Mass)
        keep = lam > 1e-9 * np.max(lam)
        lam, vec = lam[keep], vec[:, keep]
        shapes = []
        for j in range(vec.shape[1]):
            delta = take(vec[:, j])
            w = phi.T @ delta
            shapes.append(w / np.max(np.abs(w)))
        return np.sqrt(lam), np.array(shapes)

    free, free_shapes = solve(Kfull, M, lambda v: v[n:])
    clamped, clamped_shapes = solve(model.K, M[n:, n:], lambda v: v)
    return Modes(free, clamped, xi, free_shapes, clamped_shapes)


def channel_response(lin: PlantLinearization, C: np.ndarray,
                     omega: np.ndarray) -> np.ndarray:
    """The frequency response G(j omega) (len(omega), outputs, inputs) of
    (A, B, C, 0) by python-control."""
    import control

    system = control.ss(lin.A, lin.B, C, np.zeros((C.shape[0],
                                                   lin.B.shape[1])))
    response = control.frequency_response(system, omega, squeeze=False)
    return np.moveaxis(np.asarray(response.complex), -1, 0)

"""Zero dynamics, alpha* and modal frequencies of the flexible arms.

Zero dynamics (thesis 4.14-4.16, sign corrected, design 3.5): holding
y = q_joints + psi(alpha) delta = 0 means q_joints = -psi delta; linearised
at rest,
    A_z deltadd + E2 deltad + K delta = 0,   A_z = M_dd - M_dq psi,
so with P0 = -A_z^-1 (the thesis's P0, whose sign it prints the other way)
    A(alpha) = [[0, I], [P0 K, P0 E2]].
alpha* is the first alpha > 0 at which A(alpha) stops being Hurwitz
(damped) or, undamped, at which A_z^-1 K stops having real positive
eigenvalues (two frequencies merge, or A_z turns singular).
"""

import numpy as np


def _zero_dynamics_batch(model, alphas: np.ndarray, damped: bool,
                         link: int | None = -1):
    """(A_z[k], A[k]) for each alpha of ``alphas`` (see the module doc)."""
    n, m = model.n_u, model.n_modes
    M = np.asarray(model.mass_matrix(np.zeros(model.n_q)), float)
    M_dq, M_dd = M[n:, :n], M[n:, n:]
    alpha_vec = np.array(model.alpha, float)
    A_z = np.empty((alphas.size, m, m))
    for k, a in enumerate(alphas):
        alpha_vec[slice(None) if link is None else link] = a
        A_z[k] = M_dd - M_dq @ model.psi(alpha_vec)
    E2 = model.E2 if damped else np.zeros((m, m))
    P0 = -np.linalg.inv(A_z)
    A = np.zeros((alphas.size, 2 * m, 2 * m))
    A[:, :m, m:] = np.eye(m)
    A[:, m:, :m] = P0 @ model.K
    A[:, m:, m:] = P0 @ E2
    return A_z, A


def zero_dynamics_matrices(model, alpha: float, damped: bool = True,
                           link: int | None = -1):
    """(A_z, A(alpha)) for the output weight ``alpha`` of joint ``link``'s
    flexible link (the other links keep the model's alpha)."""
    A_z, A = _zero_dynamics_batch(model, np.array([float(alpha)]), damped,
                                  link)
    return A_z[0], A[0]


def zero_dynamics_eigenvalues(model, alpha: float, damped: bool = True,
                              link: int | None = -1) -> np.ndarray:
    """Eigenvalues of A(alpha)."""
    return np.linalg.eigvals(
        zero_dynamics_matrices(model, alpha, damped, link)[1])


def _stable(model, A_z: np.ndarray, A: np.ndarray,
            damped: bool) -> np.ndarray:
    """Per alpha: A Hurwitz (damped), or A_z^-1 K with real positive
    eigenvalues (undamped: a stable oscillation)."""
    if damped:
        return np.max(np.linalg.eigvals(A).real, axis=1) < 0.0
    lam = np.linalg.eigvals(np.linalg.solve(A_z, model.K))
    scale = np.max(np.abs(lam), axis=1, keepdims=True)
    return np.all((np.abs(lam.imag) <= 1e-9 * scale) & (lam.real > 0.0),
                  axis=1)


def is_minimum_phase(model, alpha: float, damped: bool = True,
                     link: int | None = -1) -> bool:
    """A(alpha) Hurwitz (damped), or A_z^-1 K with real positive
    eigenvalues (undamped: a stable oscillation)."""
    A_z, A = _zero_dynamics_batch(model, np.array([float(alpha)]), damped,
                                  link)
    try:
        return bool(_stable(model, A_z, A, damped)[0])
    except np.linalg.LinAlgError:
        return False


def _minimum_phase_many(model, alphas: np.ndarray, damped: bool,
                        link: int | None = -1) -> np.ndarray:
    """is_minimum_phase for many alphas at once (batched eigenvalues)."""
    try:
        return _stable(model, *_zero_dynamics_batch(model, alphas, damped,
                                                    link), damped)
    except np.linalg.LinAlgError:  # a singular A_z: one at a time
        return np.array([is_minimum_phase(model, a, damped, link)
                         for a in alphas])


def alpha_star(model, damped: bool = True, step: float = 1e-3,
               tol: float = 1e-7, alpha_max: float = 4.0,
               link: int | None = -1) -> float:
    """The first alpha > 0 of joint ``link``'s flexible link (the others
    at the model's alpha; ``link`` None: every link's alpha together) at
    which the zero dynamics stop being stable.

    Scans alpha upwards in ``step`` (in batches) and bisects the first
    change to ``tol``. Returns ``inf`` when no change is found below
    ``alpha_max``.
    """
    if not is_minimum_phase(model, 0.0, damped, link):
        return 0.0
    grid = step * np.arange(1, int(np.floor(alpha_max / step + 1e-9)) + 1)
    for start in range(0, grid.size, 250):
        chunk = grid[start:start + 250]
        unstable = np.flatnonzero(
            ~_minimum_phase_many(model, chunk, damped, link))
        if unstable.size:
            k = start + int(unstable[0])
            lo, hi = (grid[k - 1] if k else 0.0), grid[k]
            while hi - lo > tol:
                mid = 0.5 * (lo + hi)
                if is_minimum_phase(model, mid, damped, link):
                    lo = mid
                else:
                    hi = mid
            return float(0.5 * (lo + hi))
    return float("inf")


def natural_frequencies(model) -> np.ndarray:
    """Undamped natural frequencies at rest [rad/s]: sqrt of the generalized
    eigenvalues of (stiffness, M(0)); free joints give zeros."""
    n = model.n_u
    M = np.asarray(model.mass_matrix(np.zeros(model.n_q)), float)
    Kfull = np.zeros_like(M)
    Kfull[n:, n:] = model.K
    lam = np.linalg.eigvals(np.linalg.solve(M, Kfull)).real
    return np.sort(np.sqrt(np.clip(lam, 0.0, None)))


def dynamic_channel_poles(mu: float, D1: float, K1: float, filter_mu: float,
                          filter_d: float, b: float = 1.0, Td: float = 1.0,
                          xi: float = 1.0) -> np.ndarray:
    """Closed-loop poles of one linearised channel of the dynamic controller
    with ydd taken from a differentiating filter.

    Channel: ydd = b u (b is an eigenvalue of B K0), the law
    mu^2 v'' + mu D1 v' = K1 (F - yddhat) with F = -(2 xi/Td) yd - y/Td^2
    (+ reference terms), yddhat = s^2 y / (mu_f^2 s^2 + 2 mu_f d s + 1).
    The characteristic polynomial is
    (mu^2 s^2 + mu D1 s) s^2 f(s) + K1 b [s^2 + (2 xi/Td s + 1/Td^2) f(s)]
    with f(s) = mu_f^2 s^2 + 2 mu_f d s + 1.
    """
    P = np.polynomial.polynomial
    f = np.array([1.0, 2.0 * filter_mu * filter_d, filter_mu**2])
    law = np.array([0.0, 0.0, 0.0, mu * D1, mu**2])
    model = np.array([1.0 / Td**2, 2.0 * xi / Td])
    rhs = K1 * b * P.polyadd([0.0, 0.0, 1.0], P.polymul(model, f))
    return P.polyroots(P.polyadd(P.polymul(law, f), rhs))

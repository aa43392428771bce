"""Euler-Bernoulli clamped-mass beam modes (design 3.2, thesis 2.2.1).

Clamped at the hub, a payload of mass M_p and inertia J_p at the tip. With
xi = x / L, mu = M_p / (rho A L), kappa = J_p / (rho A L^3) and
beta^4 = rho A L^4 omega^2 / EI, the frequency equation is (the thesis's
(3.39) has L^3 where L belongs and omits J_p):

    1 + cos b cosh b + mu b (cos b sinh b - sin b cosh b)
      - kappa b^3 (cos b sinh b + sin b cosh b)
      + mu kappa b^4 (1 - cos b cosh b) = 0

and the mode shapes are
    Phi(xi) = A [(cosh b xi - cos b xi) + r (sinh b xi - sin b xi)],
    r = -[(sinh b - sin b) + mu b (cosh b - cos b)]
         / [(cosh b + cos b) + mu b (sinh b - sin b)],
normalised so that int_0^1 Phi^2 = 1 and Phi(1) > 0.
"""

import dataclasses
import functools
import math

import numpy as np

QUADRATURE_NODES = 400
# assumed modes per link a model takes: past 50 the shortest wavelength,
# about 2 L / n, nears a slender link's thickness (48 mm against the
# thesis link's 8.4 mm), where shear and rotary inertia matter and an
# Euler-Bernoulli beam no longer describes it; flex2 with 50 builds in
# about 15 s, with 200 in minutes
MAX_MODES = 50


def frequency_equation(b: float, mu: float, kappa: float) -> float:
    """Left side of the frequency equation, divided by cosh b (bounded)."""
    c, s = math.cos(b), math.sin(b)
    ch = math.cosh(b)
    th = math.tanh(b)
    return (1.0 / ch + c + mu * b * (c * th - s)
            - kappa * b**3 * (c * th + s)
            + mu * kappa * b**4 * (1.0 / ch - c))


def frequency_roots(n: int, mu: float = 0.0, kappa: float = 0.0,
                    step: float = 0.01) -> np.ndarray:
    """The first n positive roots beta_i of the frequency equation."""
    if n < 1:
        raise ValueError(f"n_modes must be >= 1, got {n}")
    return np.array(_roots(int(n), float(mu), float(kappa), float(step)))


@functools.lru_cache(maxsize=256)
def _roots(n: int, mu: float, kappa: float, step: float) -> tuple:
    """frequency_roots' scan and bisection, kept per (n, mu, kappa): a
    plant and the controllers' models of it ask for the same roots."""
    roots = []
    a, fa = 1e-6, frequency_equation(1e-6, mu, kappa)
    while len(roots) < n:
        b = a + step
        fb = frequency_equation(b, mu, kappa)
        if fa == 0.0:
            roots.append(a)
        elif fa * fb < 0.0:
            lo, hi, flo = a, b, fa
            for _ in range(80):  # bisection to machine precision
                mid = 0.5 * (lo + hi)
                fm = frequency_equation(mid, mu, kappa)
                if flo * fm <= 0.0:
                    hi = mid
                else:
                    lo, flo = mid, fm
            roots.append(0.5 * (lo + hi))
        a, fa = b, fb
    return tuple(roots[:n])


@dataclasses.dataclass(frozen=True)
class ModeShapes:
    """Normalised clamped-mass mode shapes Phi_i(xi) and derivatives.

    Evaluated without cancellation for any beta: with q = 1 + r,
    cosh x + r sinh x = e^-x + q sinh x, and q is formed from the
    boundary terms directly (``excess`` = q cosh beta, a bounded number),
    so Phi = A [e^-x + excess sinh(x)/cosh(beta) - cos x - r sin x]
    stays exact where cosh x and r sinh x would cancel (beta above about
    30, mode 10 and up).
    """

    beta: np.ndarray
    ratio: np.ndarray  # r = B / A
    scale: np.ndarray  # A
    excess: np.ndarray  # (1 + r) cosh(beta)

    def _terms(self, xi, k: int):
        b = self.beta[:, None]
        x = b * np.atleast_1d(np.asarray(xi, float))[None, :]
        r, q = self.ratio[:, None], self.excess[:, None]
        e = np.exp(-x)
        # sinh x / cosh b and cosh x / cosh b for 0 <= x <= b, no overflow
        grow, fall = np.exp(x - b), np.exp(-x - b)
        sinh_c = (grow - fall) / (1.0 + np.exp(-2.0 * b))
        cosh_c = (grow + fall) / (1.0 + np.exp(-2.0 * b))
        c, s = np.cos(x), np.sin(x)
        if k == 0:
            terms = e + q * sinh_c - c - r * s
        elif k == 1:
            terms = -e + q * cosh_c + s - r * c
        elif k == 2:
            terms = e + q * sinh_c + c + r * s
        else:
            raise ValueError(f"derivative order must be 0, 1 or 2, got {k}")
        return self.scale[:, None] * b**k * terms

    def phi(self, xi) -> np.ndarray:
        """Phi_i(xi), shape (n, len(xi))."""
        return self._terms(xi, 0)

    def dphi(self, xi) -> np.ndarray:
        """dPhi_i/dxi."""
        return self._terms(xi, 1)

    def ddphi(self, xi) -> np.ndarray:
        """d^2 Phi_i/dxi^2."""
        return self._terms(xi, 2)


@functools.lru_cache(maxsize=8)
def _legendre_nodes(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [-1, 1] by Newton's method on
    P_n (three-term recurrence), from the asymptotic first guesses
    cos(pi (i - 1/4) / (n + 1/2)): O(n^2), where numpy's leggauss solves
    an n x n eigenvalue problem (0.05 s for a few hundred nodes, paid by
    every flexible plant's construction)."""
    x = np.cos(np.pi * (np.arange(1, n + 1) - 0.25) / (n + 0.5))
    for _ in range(100):
        p0, p1 = np.ones_like(x), x.copy()
        for k in range(2, n + 1):
            p0, p1 = p1, ((2 * k - 1) * x * p1 - (k - 1) * p0) / k
        dp = n * (x * p1 - p0) / (x * x - 1.0)  # P_n'
        dx = p1 / dp
        x -= dx
        if np.max(np.abs(dx)) < 1e-15:
            break
    w = 2.0 / ((1.0 - x * x) * dp * dp)
    return x[::-1].copy(), w[::-1].copy()


def gauss_legendre(n: int = QUADRATURE_NODES) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights on [0, 1]."""
    x, w = _legendre_nodes(n)
    return 0.5 * (x + 1.0), 0.5 * w


def mode_shapes(n: int, mu: float = 0.0, kappa: float = 0.0) -> ModeShapes:
    """The first n normalised mode shapes for payload ratios mu, kappa."""
    beta = frequency_roots(n, mu, kappa)
    ratio, excess = np.array([_ratio_and_excess(b, mu) for b in beta]).T
    raw = ModeShapes(beta, ratio, np.ones(n), excess)
    x, w = gauss_legendre()
    norm = np.sqrt((raw.phi(x) ** 2) @ w)
    sign = np.sign(raw.phi(1.0)[:, 0])
    return ModeShapes(beta, ratio, sign / norm, excess)


def _ratio_and_excess(b: float, mu: float) -> tuple[float, float]:
    """r = -N/D of the module doc and (1 + r) cosh b = (D - N) / (D /
    cosh b), with D - N = e^-b + cos b + sin b + mu b (cos b - sin b -
    e^-b) written out (D and N each grow as cosh b; their difference
    does not)."""
    c, s, th = math.cos(b), math.sin(b), math.tanh(b)
    sech = 1.0 / math.cosh(b) if b < 700.0 else 0.0
    d = 1.0 + c * sech + mu * b * (th - s * sech)  # D / cosh b
    n = th - s * sech + mu * b * (1.0 - c * sech)  # N / cosh b
    e = math.exp(-b)
    return -n / d, (e + c + s + mu * b * (c - s - e)) / d


@dataclasses.dataclass(frozen=True)
class ModalLink:
    """Modal quantities of one flexible link (design 3.2), SI units.

    v [kg], w [kg m], N and M_dd [kg], K [N/m] (diagonal), s [kg m],
    I0 [kg m^2], omega [rad/s] (clamped-mass natural frequencies), and the
    tip values Phi(1) and Phi'(1) (per unit xi).
    """

    length: float
    mass: float  # m_b = rho A L
    EI: float
    payload_mass: float
    payload_inertia: float
    shapes: ModeShapes
    phi_tip: np.ndarray
    dphi_tip: np.ndarray
    v: np.ndarray
    w: np.ndarray
    N: np.ndarray
    M_dd: np.ndarray
    K: np.ndarray
    s: float
    I0: float
    omega: np.ndarray

    @property
    def n_modes(self) -> int:
        return self.phi_tip.size


ROUNDING = 1e-12  # an off-diagonal entry below this, relative: rounding


def orthogonal(A: np.ndarray) -> np.ndarray:
    """``A`` with the off-diagonal entries that are rounding set to zero:
    those below ROUNDING times sqrt(|A_ii A_jj|). The clamped-mass modes
    are orthogonal in mass and stiffness, so the quadrature leaves
    residues of 1e-16 relative there (the tip terms of a fixed basis, or
    a payload's inertia, couple them at 1e-3 and more); kept, they would
    make the traced loop's structure depend on which residues happen to
    be equal (drake_flex.compiled.expression_graph keeps one node per
    number)."""
    A = np.array(A, float)
    d = np.sqrt(np.abs(np.diag(A)))
    tiny = np.abs(A) <= ROUNDING * np.outer(d, d)
    np.fill_diagonal(tiny, False)
    A[tiny] = 0.0
    return A


def modal_link(length: float, mass: float, EI: float, n_modes: int,
               payload_mass: float = 0.0,
               payload_inertia: float = 0.0,
               shapes: ModeShapes | None = None) -> ModalLink:
    """Compute the modal quantities of a clamped-mass link once.

    ``shapes`` reuses a given basis (e.g. the nominal payload's) instead of
    the clamped-mass shapes of this payload, so that delta keeps its meaning
    when the payload changes: the payload then enters through its tip terms
    only (a Ritz model in a fixed basis).
    """
    L, m_b, Mp, Jp = length, mass, payload_mass, payload_inertia
    rhoA = m_b / L
    if shapes is None:
        shapes = mode_shapes(n_modes, Mp / m_b, Jp / (rhoA * L**3))
    x, wq = gauss_legendre()
    phi, ddphi = shapes.phi(x), shapes.ddphi(x)
    phi1 = shapes.phi(1.0)[:, 0]
    dphi1 = shapes.dphi(1.0)[:, 0]
    v = m_b * (phi @ wq) + Mp * phi1
    w = rhoA * L**2 * (phi @ (x * wq)) + Mp * L * phi1 + Jp * dphi1 / L
    N = orthogonal(m_b * (phi * wq) @ phi.T + Mp * np.outer(phi1, phi1))
    M_dd = orthogonal(N + Jp * np.outer(dphi1, dphi1) / L**2)
    K = orthogonal(EI / L**3 * (ddphi * wq) @ ddphi.T)
    omega = shapes.beta**2 * math.sqrt(EI / (rhoA * L**4))
    return ModalLink(
        length=L, mass=m_b, EI=EI, payload_mass=Mp, payload_inertia=Jp,
        shapes=shapes, phi_tip=phi1, dphi_tip=dphi1, v=v, w=w, N=N,
        M_dd=M_dd, K=K, s=rhoA * L**2 / 2 + Mp * L,
        I0=rhoA * L**3 / 3 + Mp * L**2 + Jp, omega=omega,
    )


def damping_matrix(link: ModalLink, ratios=None) -> np.ndarray:
    """E2: the thesis's diag(0.2 sqrt(K_ii)) when ``ratios`` is None, else
    diag(2 zeta_i omega_i (M_dd)_ii) for the damping ratios zeta_i.

    ``ratios`` holds one ratio for every mode, or one per mode in order
    (as measured); a model with more modes than ratios (the design's
    check on a refined beam) gives its higher modes the last ratio, one
    with fewer takes the first."""
    if ratios is None or len(ratios) == 0:
        return np.diag(0.2 * np.sqrt(np.diag(link.K)))
    given = np.asarray(ratios, float).ravel()
    zeta = given[np.minimum(np.arange(link.n_modes), given.size - 1)]
    return np.diag(2.0 * zeta * link.omega * np.diag(link.M_dd))

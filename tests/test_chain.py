"""The planar chain model: the closed forms of rigid2, flex1 and flex2
(each model an instance of its chain, ChainArmModel) equal the chain's own
equations, De Luca and Siciliano's arm has their
clamped-mass frequencies, its energy changes by the torques' work, and it
is scalar-generic."""

import numpy as np
from pydrake.autodiffutils import (
    AutoDiffXd,
    ExtractGradient,
    InitializeAutoDiff,
)
from pydrake.symbolic import Expression, Variable
import pytest
import scipy.integrate
import scipy.linalg

from drake_flex.models import RigidTwoLinkModel
from drake_flex.models.chain import FlexibleLink, Hub, PlanarChain
from drake_flex.models.chain_arm import ChainArmModel
from drake_flex.models.chains import (
    deluca_siciliano,
    deluca_siciliano_beam,
    flex1_chain,
    flex2_chain,
    rigid2_chain,
)
from drake_flex.models.flex1 import FlexibleLinkModel
from drake_flex.models.flex2 import RigidFlexibleTwoLinkModel
from drake_flex.models.params import (
    FlexibleLinkParams,
    RigidFlexibleParams,
    RigidTwoLinkParams,
)


def _pairs():
    flex1 = FlexibleLinkParams(gravity=9.81, hub_damping=0.1)
    flex1.beam.payload_mass, flex1.beam.payload_inertia = 0.2, 0.002
    flex2 = RigidFlexibleParams(gravity=9.81, hub_damping=[0.1, 0.2])
    yield "rigid2", RigidTwoLinkModel(RigidTwoLinkParams(gravity=9.81)), \
        rigid2_chain(RigidTwoLinkParams(gravity=9.81))
    for n in (1, 2, 3):
        yield f"flex1-{n}", FlexibleLinkModel(flex1, n), flex1_chain(flex1, n)
        yield f"flex2-{n}", RigidFlexibleTwoLinkModel(flex2, n), \
            flex2_chain(flex2, n)


PAIRS = list(_pairs())


@pytest.mark.parametrize("name,model,chain", PAIRS, ids=[p[0] for p in PAIRS])
def test_the_chain_reproduces_the_closed_forms(name, model, chain):
    rng = np.random.default_rng(1)
    assert chain.n_q == model.n_q
    assert isinstance(model, ChainArmModel)  # whose K and E2 it is
    np.testing.assert_array_equal(model.K, chain.K[model.n_u:, model.n_u:])
    for _ in range(5):
        q = rng.normal(size=model.n_q)
        q[model.n_u:] *= 0.02
        v = rng.normal(size=model.n_q)
        v[model.n_u:] *= 0.5
        tau = rng.normal(size=model.n_u)
        for f in ("mass_matrix", "gravity", "forward_kinematics"):
            ref = np.asarray(getattr(model, f)(q), float)
            np.testing.assert_allclose(getattr(chain, f)(q), ref,
                                       rtol=1e-10, atol=1e-10 * np.max(
                                           np.abs(ref)), err_msg=f)
        ref = np.asarray(model.bias(q, v), float)
        np.testing.assert_allclose(chain.bias(q, v), ref, rtol=1e-10,
                                   atol=1e-10 * np.max(np.abs(ref)))
        ref = np.asarray(model.forward_dynamics(q, v, tau), float)
        np.testing.assert_allclose(chain.forward_dynamics(q, v, tau), ref,
                                   rtol=1e-9, atol=1e-9 * np.max(np.abs(ref)))


def test_de_luca_and_sicilianos_clamped_mass_frequencies():
    """Their nominal configuration: link 1 carrying everything beyond it,
    0.48 and 1.80 Hz; link 2 carrying the payload, 2.18 and 15.91 Hz."""
    arm = deluca_siciliano(2)
    hz = [np.sqrt(scipy.linalg.eigh(m.K, m.M_dd, eigvals_only=True))
          / (2 * np.pi) for m in arm.modal]
    np.testing.assert_allclose(np.round(hz[0], 2), [0.48, 1.80])
    np.testing.assert_allclose(np.round(hz[1], 2), [2.18, 15.91])


def test_the_energy_changes_by_the_torques_work():
    """Damping off, gravity on, a torque on each joint for 0.3 s:
    E(t) - E(0) = the integral of tau . thetadot, to 1e-6 relative (12
    quadrature nodes per link: exact enough for two modes, and quick)."""
    arm = deluca_siciliano(2, gravity=9.81, damping_ratios=[0.0], nodes=12)
    tau = np.array([0.3, -0.1])
    n = arm.n_q

    def f(t, z):
        q, v = z[:n], z[n:2 * n]
        a = arm.forward_dynamics(q, v, tau)
        return np.concatenate([v, a, [tau @ v[:arm.n_u]]])

    z0 = np.zeros(2 * n + 1)
    z0[0] = 0.3
    sol = scipy.integrate.solve_ivp(f, (0.0, 0.3), z0, rtol=1e-10,
                                    atol=1e-12)
    z = sol.y[:, -1]

    def energy(z):
        return arm.kinetic_energy(z[:n], z[n:2 * n]) + \
            arm.potential_energy(z[:n])

    change, work = energy(z) - energy(z0), z[-1]
    assert abs(work) > 1e-2
    assert change == pytest.approx(work, rel=1e-6)


def test_the_chain_is_scalar_generic_and_its_mass_matrix_is_physical():
    arm = deluca_siciliano(2)
    rng = np.random.default_rng(2)
    q = rng.normal(size=arm.n_q) * 0.1
    v = rng.normal(size=arm.n_q)
    M = arm.mass_matrix(q)
    assert np.allclose(M, M.T) and np.all(np.linalg.eigvalsh(M) > 0)
    x = [Variable(f"q{i}") for i in range(arm.n_q)]
    # numpy's object loops report the floating-point flags Drake's
    # symbolic code leaves set; no float is computed (compiled.tracing)
    with np.errstate(invalid="ignore"):
        sym = arm.mass_matrix(np.array([Expression(xi) for xi in x]))
    env = dict(zip(x, q, strict=True))
    np.testing.assert_allclose(
        np.array([[e.Evaluate(env) for e in row] for row in sym]), M,
        rtol=1e-12, atol=1e-14)
    # Mdot - 2 C is skew: with h = C(q, v) v and Mdot from AutoDiff along v
    qa = InitializeAutoDiff(q)[:, 0]
    Ma = arm.mass_matrix(qa)
    Mdot = np.array([[ExtractGradient(np.array([e]))[0] @ v for e in row]
                     for row in Ma])
    # v^T (Mdot - 2 C) v = 0 for every v (the power identity)
    h = arm.bias(q, v)
    assert abs(v @ Mdot @ v - 2.0 * v @ h) < 1e-10 * abs(v @ Mdot @ v) + 1e-12
    assert isinstance(qa[0], AutoDiffXd)


def _spinning_frequency(chain, spin: float) -> float:
    """The first frequency of the deflections [rad/s] with the joint held
    at a steady spin: eig of (M_dd, K + d h_delta / d delta)."""
    n = chain.n_q
    v = np.zeros(n)
    v[0] = spin
    stiffness = np.zeros((n - 1, n - 1))
    for j in range(1, n):
        dq = np.zeros(n)
        dq[j] = 1e-6
        f = (chain.bias(dq, v) + chain.K @ dq
             - chain.bias(-dq, v) - chain.K @ (-dq)) / 2e-6
        stiffness[:, j - 1] = f[1:]
    M = np.asarray(chain.mass_matrix(np.zeros(n)), float)[1:, 1:]
    lam = scipy.linalg.eigh(0.5 * (stiffness + stiffness.T), M,
                            eigvals_only=True)
    return float(np.sqrt(lam[0]))


@pytest.mark.parametrize("stiffening", [True, False])
def test_a_stiffened_chain_follows_southwell(stiffening):
    """flex1's link as a chain, spinning at 5 rad/s with its joint held:
    with geometric_stiffening the first frequency rises as omega^2 =
    omega0^2 + (S1 - 1) Omega^2, S1 - 1 = 0.193 (Southwell, a uniform
    cantilever), to 1%; without it falls with slope -1."""
    params = FlexibleLinkParams()
    params.beam.geometric_stiffening = stiffening
    chain = flex1_chain(params, 3)
    w0, w = _spinning_frequency(chain, 0.0), _spinning_frequency(chain, 5.0)
    slope = (w * w - w0 * w0) / 25.0
    assert slope == pytest.approx(0.193 if stiffening else -1.0, rel=0.01)


def test_a_stiffened_chain_conserves_energy_and_stays_positive():
    """De Luca and Siciliano's arm with both links stiffened, gravity on,
    damping off: the energy changes by the torques' work to 1e-6; M =
    int J^T J dm stays positive definite on flex2 (the shipped model,
    stiffened) with its light elbow hub (1.1e-4 kg m^2) and mode 2 bent
    to a slope of 0.1 rad; v^T (Mdot - 2C) v = 0 (AutoDiff)."""
    beams = [deluca_siciliano_beam([0.0]) for _ in range(2)]
    for b in beams:
        b.geometric_stiffening = True
    arm = PlanarChain([FlexibleLink(b, 2) for b in beams],
                      [Hub(0.0, 0.1), Hub(1.0, 0.1)], 0.1, 0.0005, 9.81,
                      nodes=12)
    tau, n = np.array([0.3, -0.1]), arm.n_q

    def f(t, z):
        q, v = z[:n], z[n:2 * n]
        return np.concatenate([v, arm.forward_dynamics(q, v, tau),
                               [tau @ v[:arm.n_u]]])

    z0 = np.zeros(2 * n + 1)
    z0[0], z0[2] = 0.3, 0.05
    z = scipy.integrate.solve_ivp(f, (0.0, 0.3), z0, rtol=1e-10,
                                  atol=1e-12).y[:, -1]

    def energy(z):
        return arm.kinetic_energy(z[:n], z[n:2 * n]) + \
            arm.potential_energy(z[:n])

    assert abs(z[-1]) > 1e-2
    assert energy(z) - energy(z0) == pytest.approx(z[-1], rel=1e-6)
    params = RigidFlexibleParams()
    params.beam.geometric_stiffening = True
    model = RigidFlexibleTwoLinkModel(params, 2)
    slope = model.link.dphi_tip[1] / model.link.length
    for q2 in (0.0, 1.0, 2.0, 3.0):
        q = np.array([0.0, q2, 0.0, 0.1 / slope])
        assert np.min(np.linalg.eigvalsh(model.mass_matrix(q))) > 0.0
    q = np.random.default_rng(4).normal(size=n) * 0.1
    v = np.random.default_rng(5).normal(size=n)
    Ma = arm.mass_matrix(InitializeAutoDiff(q)[:, 0])
    Mdot = np.array([[ExtractGradient(np.array([e]))[0] @ v for e in row]
                     for row in Ma])
    h = arm.bias(q, v)
    assert abs(v @ Mdot @ v - 2.0 * v @ h) < 1e-10 * abs(v @ Mdot @ v)


def test_the_drawings_joints_and_a_stiffened_links_foreshortening():
    """What the plots and Meshcat draw: each joint where the link before it
    ends (flexflex's elbow at link 1's deflected tip, flex2's at the rigid
    link's end), and a stiffened link drawn shortened, its last point the
    model's tip: |tip| falls short of the unstiffened tip's by about
    1/2 delta^T G(1) delta."""
    from drake_flex.models.flexflex import TwoFlexibleLinkModel

    arm = TwoFlexibleLinkModel()
    q = np.array([0.3, -0.5, 0.02, -0.01, 0.015, 0.005])
    joints = arm.joint_positions(q)
    np.testing.assert_allclose(joints[0], [0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(joints[1], arm.chain.point(q, 0, 1.0),
                               atol=1e-15)
    points = arm.link_points(q)
    np.testing.assert_allclose(points[20], joints[1], atol=1e-15)
    np.testing.assert_allclose(points[-1], arm.forward_kinematics(q),
                               atol=1e-15)
    flex2 = RigidFlexibleTwoLinkModel(RigidFlexibleParams(), 2)
    q2 = np.array([0.4, 0.7, 0.01, 0.0])
    p = flex2.params
    np.testing.assert_allclose(flex2.joint_positions(q2)[1],
                               p.l1 * np.array([np.cos(0.4), np.sin(0.4)]),
                               atol=1e-15)
    params = FlexibleLinkParams()
    plain = FlexibleLinkModel(params, 2)
    params = FlexibleLinkParams()
    params.beam.geometric_stiffening = True
    stiff = FlexibleLinkModel(params, 2)
    q1 = np.array([0.2, 0.03, -0.004])
    drawn = stiff.link_points(q1)
    np.testing.assert_allclose(drawn[-1], stiff.forward_kinematics(q1),
                               atol=1e-15)
    delta = q1[1:]
    link = stiff.chain.modal[0]
    phi_prime = link.shapes.dphi(np.linspace(0.0, 1.0, 2001)) / link.length
    G1 = scipy.integrate.trapezoid(
        phi_prime[:, None, :] * phi_prime[None, :, :],
        np.linspace(0.0, link.length, 2001), axis=-1)
    shortening = (np.linalg.norm(plain.forward_kinematics(q1))
                  - np.linalg.norm(drawn[-1]))
    assert shortening == pytest.approx(0.5 * delta @ G1 @ delta, rel=2e-2)

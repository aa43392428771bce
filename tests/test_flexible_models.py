"""The flexible models against the design's independent symbolic
derivation (3.3, 3.4), the beam's frequency equation, Lagrange's equations
and energy balance."""

import copy
import math

import numpy as np
from pydrake.autodiffutils import ExtractGradient, InitializeAutoDiff
from pydrake.systems.analysis import (
    ApplySimulatorConfig,
    Simulator,
    SimulatorConfig,
)
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Linearize,
    LogVectorOutput,
)
import pytest

from drake_flex.analysis import (
    alpha_star,
    natural_frequencies,
    zero_dynamics_eigenvalues,
)
from drake_flex.models.beam import frequency_roots, gauss_legendre, modal_link
from drake_flex.models.flex1 import FlexibleLinkModel
from drake_flex.models.flex2 import RigidFlexibleTwoLinkModel
from drake_flex.models.params import (
    BeamParams,
    FlexibleLinkParams,
    RigidFlexibleParams,
    RigidTwoLinkParams,
)
from drake_flex.simulate import simulate
from drake_flex.systems.plants import (
    FlexibleLinkPlant,
    RigidFlexibleTwoLinkPlant,
)

RNG = np.random.default_rng(4)


def undamped(params):
    params.beam.damping_ratios = [0.0]
    return params


def test_cantilever_roots_and_tip_value():
    np.testing.assert_allclose(frequency_roots(3),
                               [1.875104, 4.694091, 7.854757], atol=1e-6)
    link = modal_link(1.0, 1.0, 1.0, 3)
    np.testing.assert_allclose(link.phi_tip, 2.0, rtol=1e-9)


def assert_printed(actual, printed: list[str]) -> None:
    """Agreement to the digits the design prints: |a - p| <= half a unit in
    the last printed place, and 1e-5 relative where that is looser."""
    for a, text in zip(np.atleast_1d(actual), printed, strict=True):
        decimals = len(text.split(".")[1]) if "." in text else 0
        p = float(text)
        tol = max(0.5 * 10.0**-decimals, 1e-5 * abs(p))
        assert abs(a - p) <= tol * (1 + 1e-9), (a, text)


def test_flex2_modal_constants_design_3_4():
    link = RigidFlexibleTwoLinkModel().link
    assert_printed(link.shapes.beta, ["1.209469", "4.012428"])
    assert_printed(link.omega, ["5.2049", "57.284"])
    assert_printed(link.phi_tip, ["2.049701", "0.273339"])
    assert_printed(link.v, ["0.681309", "-0.111573"])
    assert_printed(link.w, ["0.382030", "-0.016589"])
    assert_printed(np.diag(link.M_dd), ["1.270288", "0.235565"])
    assert_printed(np.diag(link.K), ["34.4131", "773.005"])


def test_flex1_modal_constants_design_3_3():
    link = FlexibleLinkModel().link
    assert_printed([link.mass, link.EI], ["1.356", "168.61"])
    assert_printed(link.omega, ["29.83", "186.9"])
    assert_printed(np.diag(link.K), ["1206.23", "47373.4"])
    assert_printed(link.w, ["0.925593", "-0.147696"])


def test_flex2_test_vector_design_3_4():
    model = RigidFlexibleTwoLinkModel(RigidFlexibleParams(gravity=9.81))
    q = np.array([0.3, 0.7, 0.01, -0.002])
    v = np.array([0.5, -1.0, 0.2, 0.3])
    # the design's vector, to 1e-5
    tol = dict(rtol=0, atol=1e-5)
    np.testing.assert_allclose(
        model.bias(q, v), [0.010846, 0.004804, 0.018770, -0.003475], **tol)
    np.testing.assert_allclose(
        model.gravity(q) + model.elastic_forces(q),
        [4.052715, 1.082800, 3.955316, -2.137387], **tol)
    np.testing.assert_allclose(model.forward_kinematics(q),
                               [0.498461, 0.574766], **tol)
    np.testing.assert_allclose(model.mass_matrix(np.zeros(4))[0],
                               [0.264282, 0.159389, 0.518292, -0.038904],
                               **tol)


@pytest.mark.parametrize("n", [2, 3, 4])
def test_modes_with_payload_are_orthogonal(n):
    """With the tip mass and inertia the clamped-mass modes are orthogonal
    in the generalized mass and in the stiffness, and K_ii = w_i^2 M_ii:
    this holds only if the roots and shapes solve the boundary problem."""
    link = modal_link(0.6, 0.2155, 0.589275, n, 0.251, 0.11e-4)
    off = ~np.eye(n, dtype=bool)
    assert np.max(np.abs(link.M_dd[off])) < 1e-8 * np.max(link.M_dd)
    assert np.max(np.abs(link.K[off])) < 1e-6 * np.max(link.K)
    np.testing.assert_allclose(np.diag(link.K),
                               link.omega**2 * np.diag(link.M_dd), rtol=1e-7)
    # int Phi^2 = 1
    x, w = gauss_legendre()
    np.testing.assert_allclose((link.shapes.phi(x) ** 2) @ w, 1.0,
                               rtol=1e-12)


@pytest.mark.parametrize("n", [1, 2, 5, 12, 400])
def test_gauss_legendre_is_exact_to_degree_2n_minus_1(n):
    x, w = gauss_legendre(n)
    assert np.all(np.diff(x) > 0) and 0 < x[0] and x[-1] < 1
    for k in range(0, min(2 * n, 30)):  # int_0^1 xi^k = 1 / (k + 1)
        assert x ** k @ w == pytest.approx(1.0 / (k + 1), rel=1e-13)
    # a smooth integrand exactly: int_0^1 cos(20 xi) = sin(20) / 20
    if n >= 50:
        assert abs(np.cos(20 * x) @ w - np.sin(20) / 20) < 1e-15
    # numpy's eigenvalue way: the same nodes; its smallest weights (at the
    # ends, 2e-5 for n = 400) are good to 6e-10 only (its cos(20 xi)
    # integral is off by 2e-14, ours by 1.5e-16)
    X, W = np.polynomial.legendre.leggauss(n)
    np.testing.assert_allclose(x, 0.5 * (X + 1), rtol=0, atol=1e-15)
    np.testing.assert_allclose(w, 0.5 * W, rtol=1e-9)


MODELS = [
    lambda n, g: FlexibleLinkModel(FlexibleLinkParams(gravity=g), n),
    lambda n, g: RigidFlexibleTwoLinkModel(RigidFlexibleParams(gravity=g),
                                           n),
]


def christoffel_C(model, q, v):
    """C(q, v) from the Christoffel symbols of M (AutoDiff of M)."""
    nq = model.n_q
    q_ad = InitializeAutoDiff(q).ravel()
    dM = ExtractGradient(model.mass_matrix(q_ad).reshape(-1)).reshape(
        nq, nq, nq)  # dM[k, j, i] = dM_kj / dq_i
    C = np.zeros((nq, nq))
    for k in range(nq):
        for j in range(nq):
            C[k, j] = 0.5 * sum(
                (dM[k, j, i] + dM[k, i, j] - dM[i, j, k]) * v[i]
                for i in range(nq))
    return C, np.einsum("kji,i->kj", dM, v)


def assert_lagrangian(model, q, v) -> None:
    """M(q) symmetric positive definite, the bias its Christoffel form
    (AutoDiff of M), Mdot - 2C skew."""
    M = model.mass_matrix(q)
    np.testing.assert_allclose(M, M.T, atol=1e-15)
    assert np.min(np.linalg.eigvalsh(M)) > 0
    C, Mdot = christoffel_C(model, q, v)
    np.testing.assert_allclose(model.bias(q, v), C @ v, rtol=1e-9,
                               atol=1e-12)
    S = Mdot - 2 * C
    np.testing.assert_allclose(S, -S.T, atol=1e-12)


def _energy(model, x):
    """Kinetic plus potential energy of ``model`` at the state x."""
    nq = model.n_q
    return model.kinetic_energy(x[:nq], x[nq:]) + \
        model.potential_energy(x[:nq])


def energy_drift(plant, x0, t_end: float, accuracy: float):
    """(E(0), E(t_end), x(t_end)) of the unforced plant from x0 (kinetic
    plus potential energy of its model), by Drake's runge_kutta5."""
    simulator = Simulator(plant)
    ctx = simulator.get_mutable_context()
    ctx.SetContinuousState(x0)
    ApplySimulatorConfig(SimulatorConfig(integration_scheme="runge_kutta5",
                                         accuracy=accuracy), simulator)
    simulator.AdvanceTo(t_end)
    x = ctx.get_continuous_state_vector().CopyToVector()
    return _energy(plant.model, x0), _energy(plant.model, x), x


@pytest.mark.parametrize("make", MODELS)
@pytest.mark.parametrize("n", [1, 2, 3])
def test_mass_matrix_spd_and_bias_is_lagrangian(make, n):
    model = make(n, 0.0)
    for _ in range(10):
        q = RNG.uniform(-1, 1, model.n_q) * np.r_[
            [3.0] * model.n_u, [0.05] * n]
        v = RNG.uniform(-2, 2, model.n_q)
        assert_lagrangian(model, q, v)


@pytest.mark.parametrize("make", MODELS)
def test_gravity_is_gradient_of_the_potential(make):
    model = make(2, 9.81)
    q = RNG.uniform(-1, 1, model.n_q) * 0.5
    dV = ExtractGradient(np.array([model.potential_energy(
        InitializeAutoDiff(q).ravel())]))[0]
    np.testing.assert_allclose(model.gravity(q) + model.elastic_forces(q),
                               dV, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("gravity", [0.0, 9.81])
@pytest.mark.parametrize("Plant,Params", [
    (FlexibleLinkPlant, FlexibleLinkParams),
    (RigidFlexibleTwoLinkPlant, RigidFlexibleParams),
])
def test_unforced_undamped_motion_conserves_energy(Plant, Params, gravity):
    plant = Plant(undamped(Params(gravity=gravity)), n_modes=2)
    model = plant.model
    x0 = np.concatenate([np.full(model.n_u, 0.3), [0.01] * 2,
                         np.full(model.n_u, -0.5), [0.05, -0.1]])
    E0, E, x = energy_drift(plant, x0, 5.0, 1e-9)
    assert abs(E - E0) <= 1e-6 * abs(E0)
    assert np.max(np.abs(x - x0)) > 1e-3


@pytest.mark.parametrize("Plant,Params", [
    (FlexibleLinkPlant, FlexibleLinkParams),
    (RigidFlexibleTwoLinkPlant, RigidFlexibleParams),
])
def test_linearize_at_rest_gives_the_natural_frequencies(Plant, Params):
    plant = Plant(undamped(Params()), n_modes=3)
    ctx = plant.CreateDefaultContext()
    plant.get_input_port(0).FixValue(ctx, np.zeros(plant.model.n_u))
    lin = Linearize(plant, ctx, plant.get_input_port(0).get_index(),
                    plant.GetOutputPort("state").get_index())
    w = np.sort(np.abs(np.linalg.eigvals(lin.A()).imag))[::2]
    np.testing.assert_allclose(w, natural_frequencies(plant.model),
                               rtol=1e-6, atol=1e-6)


def test_clamped_hub_gives_the_frequency_equation_frequencies():
    """With a huge hub inertia the hub stays still and the link is a
    cantilever: its frequencies are beta_i^2 sqrt(EI / (rho A L^4)) of the
    frequency equation, independent of the assumed-modes matrices."""
    beam = BeamParams()
    model = FlexibleLinkModel(FlexibleLinkParams(beam=beam,
                                                 hub_inertia=1e9), 3)
    w = natural_frequencies(model)[1:]
    beta = frequency_roots(3)
    expected = beta**2 * math.sqrt(beam.EI / (beam.mass / beam.length
                                              * beam.length**4))
    np.testing.assert_allclose(w, expected, rtol=1e-6)


@pytest.mark.parametrize("n", [13, 16, 20])
def test_many_modes_build_and_keep_the_frequency_equation(n):
    """The shapes are evaluated without the cosh / sinh cancellation, so
    any n_modes up to 20 builds, the modes stay orthogonal and the
    clamped-mass frequencies of the Ritz model, eig(K, M_dd), are the
    frequency equation's to 1e-9."""
    for Params, Model in ((FlexibleLinkParams, FlexibleLinkModel),
                          (RigidFlexibleParams, RigidFlexibleTwoLinkModel)):
        beam = Params().beam
        model = Model(Params(), n)
        link = model.link
        w = np.sqrt(np.sort(np.linalg.eigvals(
            np.linalg.solve(link.M_dd, link.K)).real))
        np.testing.assert_allclose(w, link.omega, rtol=1e-9)
        beta = frequency_roots(n, beam.payload_mass / beam.mass,
                               beam.payload_inertia
                               / (beam.mass * beam.length**2))
        np.testing.assert_allclose(link.shapes.beta, beta, rtol=1e-12)
        off = ~np.eye(n, dtype=bool)
        assert np.max(np.abs(link.M_dd[off])) < 1e-9 * np.max(link.M_dd)


def test_whole_arm_frequencies_converge_with_modes():
    """Rayleigh-Ritz: each added mode lowers the free arm's frequencies
    (upper bounds), and by 20 modes the first two have converged to 1e-7
    (flex2 with 2 modes is 0.06% off on its first, 22% on its second)."""
    for make in MODELS:
        firsts = []
        for n in (2, 5, 10, 15, 19, 20):
            w = natural_frequencies(make(n, 0.0))
            firsts.append(w[w > 1e-6][:2])
        firsts = np.array(firsts)
        assert np.all(np.diff(firsts, axis=0) <= 1e-9 * firsts[0])
        np.testing.assert_allclose(firsts[-1], firsts[-2], rtol=1e-7)


def test_first_frequency_converges_with_modes():
    for make in MODELS:
        w3 = natural_frequencies(make(3, 0.0))
        w5 = natural_frequencies(make(5, 0.0))
        first3, first5 = w3[w3 > 1e-6][0], w5[w5 > 1e-6][0]
        assert abs(first3 - first5) < 1e-3 * first5


def rigid_equivalent(p: RigidFlexibleParams) -> RigidTwoLinkParams:
    """rigid2 with flex2's masses: link 1 = bar + elbow mass + hub inertia,
    link 2 = beam + payload + elbow and payload inertias."""
    b = p.beam
    m1 = p.m1 + p.elbow_mass
    lc1 = (p.m1 * p.l1 / 2 + p.elbow_mass * p.l1) / m1
    I1 = p.hub_inertia + p.m1 * p.l1**2 / 3 + p.elbow_mass * p.l1**2 \
        - m1 * lc1**2
    m2 = b.mass + b.payload_mass
    lc2 = (b.mass * b.length / 2 + b.payload_mass * b.length) / m2
    I2 = (b.mass * b.length**2 / 3 + b.payload_mass * b.length**2
          + b.payload_inertia + p.elbow_inertia - m2 * lc2**2)
    return RigidTwoLinkParams(m1=m1, m2=m2, l1=p.l1, l2=b.length, lc1=lc1,
                              lc2=lc2, I1=I1, I2=I2)


def _joint_response(plant, tau, t_end=0.5):
    simulator = Simulator(plant)
    ApplySimulatorConfig(SimulatorConfig(integration_scheme="runge_kutta5",
                                         accuracy=1e-9), simulator)
    ctx = simulator.get_mutable_context()
    plant.get_input_port(0).FixValue(ctx, tau)
    simulator.AdvanceTo(t_end)
    x = ctx.get_continuous_state_vector().CopyToVector()
    return x[: plant.model.n_u]


def test_stiff_flex2_tends_to_rigid2_with_the_same_masses():
    from drake_flex.systems.plants import RigidTwoLinkPlant

    tau = np.array([0.05, -0.02])
    rigid = _joint_response(RigidTwoLinkPlant(rigid_equivalent(
        RigidFlexibleParams())), tau)
    errors = []
    for scale in (1e1, 1e3):
        p = RigidFlexibleParams()
        p.beam.youngs_modulus *= scale
        errors.append(np.max(np.abs(_joint_response(
            RigidFlexibleTwoLinkPlant(p, 2), tau) - rigid)))
    assert errors[1] < 0.05 * errors[0]  # converges as EI grows
    assert errors[1] < 1e-4 * np.max(np.abs(rigid))


def test_stiff_flex1_tends_to_a_rigid_link():
    tau = np.array([0.2])
    p = FlexibleLinkParams()
    J = p.hub_inertia + FlexibleLinkModel(p).link.I0
    rigid = tau[0] * 0.5**2 / (2 * J)  # theta = tau t^2 / (2 J)
    errors = []
    for scale in (1e1, 1e3):
        p = FlexibleLinkParams()
        p.beam.youngs_modulus *= scale
        theta = _joint_response(FlexibleLinkPlant(p, 2), tau)[0]
        errors.append(abs(theta - rigid))
    assert errors[1] < 0.05 * errors[0]
    assert errors[1] < 1e-4 * rigid


def test_alpha_star_design_3_5():
    flex2 = RigidFlexibleTwoLinkModel(n_modes=2)
    flex1 = FlexibleLinkModel(n_modes=2)
    assert alpha_star(flex2, damped=False) == pytest.approx(0.935, abs=5e-3)
    assert alpha_star(flex1, damped=False) == pytest.approx(0.758, abs=5e-3)
    assert alpha_star(flex2, damped=True) == pytest.approx(0.9342, abs=5e-4)
    assert alpha_star(flex1, damped=True) == pytest.approx(0.725, abs=5e-3)
    for model in (flex1, flex2):
        a_star = alpha_star(model)
        below = zero_dynamics_eigenvalues(model, 0.98 * a_star)
        above = zero_dynamics_eigenvalues(model, 1.02 * a_star)
        assert np.max(below.real) < 0 <= np.max(above.real)


def test_alpha_star_rises_with_payload():
    light = FlexibleLinkModel(FlexibleLinkParams(), 2)
    heavy = FlexibleLinkModel(FlexibleLinkParams(
        beam=BeamParams(payload_mass=0.5)), 2)
    assert alpha_star(heavy, damped=False) > alpha_star(light, damped=False)


def test_n_modes_and_parameters_are_validated():
    with pytest.raises(ValueError, match="n_modes"):
        FlexibleLinkModel(n_modes=0)
    with pytest.raises(ValueError, match="alpha must lie in"):
        FlexibleLinkParams(alpha=1.5)
    with pytest.raises(ValueError, match="thickness must be > 0"):
        BeamParams(thickness=0.0)
    with pytest.raises(ValueError, match="payload_mass must be >= 0"):
        BeamParams(payload_mass=-1.0)
    for n in (1, 5):
        plant = RigidFlexibleTwoLinkPlant(n_modes=n)
        assert plant.num_continuous_states() == 2 * (2 + n)
        assert plant.ToAutoDiffXd() is not None


def _stiffened(Params, n, gravity=0.0, damped=True):
    """The arm with geometric stiffening (its planar chain's)."""
    params = Params(gravity=gravity)
    params.beam.geometric_stiffening = True
    if not damped:
        params = undamped(params)
    Model = FlexibleLinkModel if Params is FlexibleLinkParams \
        else RigidFlexibleTwoLinkModel
    return Model(params, n)


@pytest.mark.parametrize("Params", [FlexibleLinkParams, RigidFlexibleParams])
@pytest.mark.parametrize("n", [1, 3])
def test_stiffening_keeps_the_equations_lagrangian(Params, n):
    """With geometric stiffening M is still SPD, the bias is the
    Christoffel form of M (AutoDiff), Mdot - 2C is skew, and G is the
    gradient of the potential."""
    model = _stiffened(Params, n, gravity=9.81)
    for _ in range(5):
        q = RNG.uniform(-1, 1, model.n_q) * np.r_[
            [3.0] * model.n_u, [0.02] * n]
        v = RNG.uniform(-3, 3, model.n_q)
        assert_lagrangian(model, q, v)
        dV = ExtractGradient(np.array([model.potential_energy(
            InitializeAutoDiff(q).ravel())]))[0]
        np.testing.assert_allclose(
            model.gravity(q) + model.elastic_forces(q), dV, rtol=1e-12,
            atol=1e-12)
    params = copy.deepcopy(model.params)
    params.beam.geometric_stiffening = False
    plain = type(model)(params, n)
    q = np.r_[[0.4] * model.n_u, [0.02] * n]
    assert not np.allclose(model.mass_matrix(q), plain.mass_matrix(q))


@pytest.mark.parametrize("gravity", [0.0, 9.81])
@pytest.mark.parametrize("Plant,Params", [
    (FlexibleLinkPlant, FlexibleLinkParams),
    (RigidFlexibleTwoLinkPlant, RigidFlexibleParams),
])
def test_stiffened_motion_conserves_energy(Plant, Params, gravity):
    model = _stiffened(Params, 2, gravity, damped=False)
    x0 = np.concatenate([np.full(model.n_u, 0.3), [0.01] * 2,
                         np.full(model.n_u, -3.0), [0.05, -0.1]])
    E0, E = compiled_energy_drift(Plant(model=model), x0, 2.0, 1e-10)
    assert abs(E - E0) <= 1e-6 * abs(E0)


def compiled_energy_drift(plant, x0, t_end: float, accuracy: float):
    """(E(0), E(t_end)) as energy_drift, the unforced plant integrated on
    the compiled path (``simulate``; dopri5 at ``accuracy``)."""
    builder = DiagramBuilder()
    builder.AddSystem(plant)
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(plant.model.n_u)))
    builder.Connect(zero.get_output_port(), plant.get_input_port())
    log = LogVectorOutput(plant.GetOutputPort("state"), builder)
    run = simulate(builder.Build(), t_end, {"state": log}, initial_state=x0,
                   accuracy=accuracy, log_period=t_end)
    assert run.backend != "python" and run.stop is None
    x = run.signals["state"][1]
    return _energy(plant.model, x[:, 0]), _energy(plant.model, x[:, -1])


def _spinning_frequency(model, Omega: float) -> float:
    """The square of the first in-plane frequency of the link while its
    hub spins at a constant Omega (prescribed): eig of M_dd and K +
    dh_delta/ddelta at delta = 0, from the model's own bias (AutoDiff);
    negative when the spin has softened the link past zero."""
    n, m = model.n_u, model.n_modes
    delta = InitializeAutoDiff(np.zeros(m)).ravel()
    q = np.concatenate([np.zeros(n), delta])
    v = np.concatenate([np.full(n, Omega), np.zeros(m)])
    h = ExtractGradient(model.bias(q, v)[n:])
    K_eff = model.link.K + h
    lam = np.linalg.eigvals(np.linalg.solve(model.link.M_dd, K_eff)).real
    return float(np.min(lam))


def test_spinning_cantilever_follows_southwell_with_stiffening():
    """A uniform cantilever clamped at the rotation axis, no tip mass:
    in plane omega^2 = omega0^2 + (S1 - 1) Omega^2 with Southwell's
    S1 = 1.193 for the first mode: the slope at slow spin to 0.2%, the
    frequency to 1% for Omega up to omega0; without stiffening the slope
    is -1 (the centrifugal softening alone)."""
    beam = FlexibleLinkParams().beam
    params = FlexibleLinkParams(beam=beam)
    plain = FlexibleLinkModel(params, 6)
    params.beam.geometric_stiffening = True
    stiff = FlexibleLinkModel(params, 6)
    w0 = stiff.link.omega[0]
    slow = 0.05 * w0
    slope = (_spinning_frequency(stiff, slow) - w0**2) / slow**2
    assert abs(slope - 0.193) < 0.002 * 0.193
    for Omega in (0.25 * w0, 0.5 * w0, 1.0 * w0):
        w = math.sqrt(_spinning_frequency(stiff, Omega))
        np.testing.assert_allclose(w, math.sqrt(w0**2 + 0.193 * Omega**2),
                                   rtol=0.01)
        slope = (_spinning_frequency(plain, Omega) - w0**2) / Omega**2
        assert abs(slope + 1.0) < 0.01

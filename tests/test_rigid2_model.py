"""The rigid two-link model against Drake's MultibodyPlant and first
principles (thesis 2.1-2.8, 2.23-2.27; design 3.1)."""

import numpy as np
from pydrake.autodiffutils import (
    AutoDiffXd,
    ExtractGradient,
    InitializeAutoDiff,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import Linearize
import pytest

from drake_flex import RigidTwoLinkModel, RigidTwoLinkParams, RigidTwoLinkPlant
from drake_flex.systems.multibody import make_multibody_rigid2

RNG = np.random.default_rng(20261214)


def random_params(rng, gravity=True) -> RigidTwoLinkParams:
    l1, l2 = rng.uniform(0.3, 2.0, 2)
    m1, m2 = rng.uniform(0.2, 5.0, 2)
    return RigidTwoLinkParams(
        m1=m1, m2=m2, l1=l1, l2=l2,
        lc1=rng.uniform(0.1, 1.0) * l1, lc2=rng.uniform(0.1, 1.0) * l2,
        I1=rng.uniform(0.0, 0.3) * m1 * l1**2,
        I2=rng.uniform(0.0, 0.3) * m2 * l2**2,
        gravity=9.81 * rng.integers(0, 2) if gravity else 0.0,
    )


def plant_accelerations(plant, x, tau):
    context = plant.CreateDefaultContext()
    context.SetContinuousState(x)
    plant.get_input_port(0).FixValue(context, tau)
    return plant.EvalTimeDerivatives(context).CopyToVector()[2:]


def multibody_accelerations(mbp, x, tau):
    context = mbp.CreateDefaultContext()
    mbp.SetPositionsAndVelocities(context, x)
    mbp.get_actuation_input_port().FixValue(context, tau)
    return mbp.EvalTimeDerivatives(context).CopyToVector()[2:]


@pytest.mark.parametrize("trial", range(25))
def test_accelerations_match_multibody_plant(trial):
    params = random_params(RNG)
    plant = RigidTwoLinkPlant(params)
    mbp = make_multibody_rigid2(params)
    x = np.concatenate([RNG.uniform(-np.pi, np.pi, 2), RNG.uniform(-3, 3, 2)])
    tau = RNG.uniform(-20.0, 20.0, 2)
    ours = plant_accelerations(plant, x, tau)
    theirs = multibody_accelerations(mbp, x, tau)
    np.testing.assert_allclose(ours, theirs, rtol=1e-9,
                               atol=1e-9 * np.max(np.abs(theirs)))


@pytest.mark.parametrize("trial", range(10))
def test_mass_bias_gravity_match_multibody_plant(trial):
    params = random_params(RNG)
    model = RigidTwoLinkModel(params)
    mbp = make_multibody_rigid2(params)
    context = mbp.CreateDefaultContext()
    q, v = RNG.uniform(-np.pi, np.pi, 2), RNG.uniform(-3, 3, 2)
    mbp.SetPositions(context, q)
    mbp.SetVelocities(context, v)
    np.testing.assert_allclose(model.mass_matrix(q),
                               mbp.CalcMassMatrix(context), rtol=1e-12)
    np.testing.assert_allclose(model.bias(q, v), mbp.CalcBiasTerm(context),
                               rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(model.gravity(q),
                               -mbp.CalcGravityGeneralizedForces(context),
                               rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("trial", range(5))
def test_inverse_dynamics_matches_multibody_plant(trial):
    params = random_params(RNG)
    model = RigidTwoLinkModel(params)
    mbp = make_multibody_rigid2(params)
    context = mbp.CreateDefaultContext()
    q, v = RNG.uniform(-np.pi, np.pi, 2), RNG.uniform(-3, 3, 2)
    qdd = RNG.uniform(-10, 10, 2)
    mbp.SetPositions(context, q)
    mbp.SetVelocities(context, v)
    from pydrake.multibody.tree import MultibodyForces

    forces = MultibodyForces(mbp)  # gravity, Drake's force element
    mbp.CalcForceElementsContribution(context, forces)
    theirs = mbp.CalcInverseDynamics(context, qdd, forces)
    np.testing.assert_allclose(model.inverse_dynamics(q, v, qdd), theirs,
                               rtol=1e-9, atol=1e-9 * np.max(np.abs(theirs)))


@pytest.mark.parametrize("trial", range(10))
def test_ddot_minus_2c_is_skew_symmetric(trial):
    model = RigidTwoLinkModel(random_params(RNG))
    q, v = RNG.uniform(-np.pi, np.pi, 2), RNG.uniform(-3, 3, 2)
    # Ddot = d/ds D(q + s v) at s = 0 by AutoDiff, independent of the
    # model's own mass_matrix_dot (a central difference of D loses about
    # eps |D| / h to rounding: 5e-9 on entries of 40)
    s = InitializeAutoDiff(np.zeros(1)).ravel()[0]
    Ddot_ad = ExtractGradient(
        model.mass_matrix(q + s * v).reshape(-1)).reshape(2, 2)
    np.testing.assert_allclose(model.mass_matrix_dot(q, v), Ddot_ad,
                               atol=1e-8)
    N = Ddot_ad - 2.0 * model.coriolis_matrix(q, v)
    np.testing.assert_allclose(N, -N.T, atol=1e-8)


@pytest.mark.parametrize("gravity", [0.0, 9.81])
def test_unforced_motion_conserves_energy(gravity):
    params = RigidTwoLinkParams(gravity=gravity)
    plant = RigidTwoLinkPlant(params)
    model = plant.model
    simulator = Simulator(plant)
    context = simulator.get_mutable_context()
    x0 = np.array([0.4, -1.1, 2.0, -3.0])
    context.SetContinuousState(x0)
    integrator = simulator.get_mutable_integrator()
    integrator.set_target_accuracy(1e-10)

    def energy(x):
        return model.kinetic_energy(x[:2], x[2:]) + model.potential_energy(
            x[:2])

    E0 = energy(x0)
    simulator.AdvanceTo(5.0)
    x = context.get_continuous_state_vector().CopyToVector()
    assert abs(energy(x) - E0) <= 1e-7 * abs(E0)
    assert np.max(np.abs(x - x0)) > 0.1  # it did move


@pytest.mark.parametrize("elbow", ["up", "down"])
def test_inverse_kinematics_round_trips(elbow):
    model = RigidTwoLinkModel(RigidTwoLinkParams(l1=1.0, l2=0.7))
    for _ in range(50):
        q = RNG.uniform(-np.pi, np.pi, 2)
        q[1] = abs(q[1]) if elbow == "down" else -abs(q[1])
        p = model.forward_kinematics(q)
        q_ik = model.inverse_kinematics(p, elbow=elbow)
        np.testing.assert_allclose(model.forward_kinematics(q_ik), p,
                                   atol=1e-12)
        # the same branch comes back (angles modulo 2 pi)
        np.testing.assert_allclose(np.angle(np.exp(1j * (q_ik - q))), 0,
                                   atol=1e-9)


def test_inverse_kinematics_two_solutions_differ_and_unreachable_raises():
    model = RigidTwoLinkModel()
    up = model.inverse_kinematics([1.2, 0.5], "up")
    down = model.inverse_kinematics([1.2, 0.5], "down")
    assert up[1] < 0 < down[1]
    with pytest.raises(ValueError, match="out of reach"):
        model.inverse_kinematics([2.5, 0.0])


def test_jacobian_matches_finite_differences_and_autodiff():
    model = RigidTwoLinkModel(RigidTwoLinkParams(l1=0.8, l2=1.3))
    for _ in range(20):
        q = RNG.uniform(-np.pi, np.pi, 2)
        h = 1e-6
        J_fd = np.column_stack([
            (model.forward_kinematics(q + h * e)
             - model.forward_kinematics(q - h * e)) / (2 * h)
            for e in np.eye(2)
        ])
        np.testing.assert_allclose(model.jacobian(q), J_fd, atol=1e-8)
        q_ad = InitializeAutoDiff(q).ravel()
        J_ad = ExtractGradient(model.forward_kinematics(q_ad))
        np.testing.assert_allclose(model.jacobian(q), J_ad, atol=1e-14)


def test_gravity_is_gradient_of_potential_energy():
    model = RigidTwoLinkModel(RigidTwoLinkParams(gravity=9.81, m2=2.0))
    q = InitializeAutoDiff(np.array([0.3, -0.8])).ravel()
    dV = ExtractGradient(np.array([model.potential_energy(q)]))[0]
    np.testing.assert_allclose(model.gravity(np.array([0.3, -0.8])), dV,
                               atol=1e-12)


def test_scalar_conversion_agrees_with_float():
    plant = RigidTwoLinkPlant(RigidTwoLinkParams(gravity=9.81))
    plant_ad = plant.ToAutoDiffXd()
    x = np.array([0.2, 0.5, -0.3, 1.0])
    tau = np.array([1.0, -2.0])
    ctx = plant_ad.CreateDefaultContext()
    ctx.SetContinuousState([AutoDiffXd(v) for v in x])
    plant_ad.get_input_port(0).FixValue(ctx, [AutoDiffXd(v) for v in tau])
    xdot_ad = plant_ad.EvalTimeDerivatives(ctx).CopyToVector()
    np.testing.assert_allclose([v.value() for v in xdot_ad],
                               np.concatenate([x[2:], plant_accelerations(
                                   plant, x, tau)]), rtol=1e-14)
    assert plant.ToSymbolic() is not None


def test_linearize_matches_multibody_plant_at_hanging_equilibrium():
    params = RigidTwoLinkParams(gravity=9.81)
    plant = RigidTwoLinkPlant(params)
    mbp = make_multibody_rigid2(params)
    x_eq = np.array([-np.pi / 2, 0.0, 0.0, 0.0])
    ctx = plant.CreateDefaultContext()
    ctx.SetContinuousState(x_eq)
    plant.get_input_port(0).FixValue(ctx, np.zeros(2))
    ours = Linearize(plant, ctx, plant.get_input_port(0).get_index(),
                     plant.GetOutputPort("state").get_index())
    mctx = mbp.CreateDefaultContext()
    mbp.SetPositionsAndVelocities(mctx, x_eq)
    mbp.get_actuation_input_port().FixValue(mctx, np.zeros(2))
    theirs = Linearize(mbp, mctx, mbp.get_actuation_input_port().get_index(),
                       mbp.get_state_output_port().get_index())
    np.testing.assert_allclose(ours.A(), theirs.A(), atol=1e-9)
    np.testing.assert_allclose(ours.B(), theirs.B(), atol=1e-9)
    # A pendulum hanging down is neutrally stable: eigenvalues on the
    # imaginary axis.
    assert np.max(np.abs(np.linalg.eigvals(ours.A()).real)) < 1e-9


def test_output_ports_are_state_only():
    plant = RigidTwoLinkPlant()
    for name in ("state", "controlled_output", "tip_position", "tip_angle"):
        port = plant.GetOutputPort(name)
        assert not plant.HasDirectFeedthrough(
            plant.get_input_port(0).get_index(), port.get_index()), name


def test_invalid_parameters_raise_naming_the_field():
    with pytest.raises(ValueError, match="m1 must be > 0"):
        RigidTwoLinkParams(m1=-1.0)
    with pytest.raises(ValueError, match="l2 must be > 0"):
        RigidTwoLinkParams(l2=0.0)
    with pytest.raises(ValueError, match="lc1 must lie in"):
        RigidTwoLinkParams(lc1=2.0)
    with pytest.raises(ValueError, match="I2 must be finite"):
        RigidTwoLinkParams(I2=float("nan"))

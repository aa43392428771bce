"""Any planar chain as a Drake plant (PlanarChainPlant over a
ChainArmModel), here three links with the flexible one in the middle: its
frequencies are Drake's MultibodyPlant segment chain's, its energy is
conserved, and the laws close the loop on it, compiled and on Drake's
Simulator alike."""

import numpy as np
from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, ExtractValue
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput
import pytest
from segment_chain import free_frequencies, segment_chain_of

from drake_flex import (
    BeamParams,
    ChainArmModel,
    ComputedTorqueController,
    DynamicController,
    FlexibleLink,
    Hub,
    PlanarChain,
    PlanarChainPlant,
    RigidLink,
    RigidTwoLinkModel,
    simulate,
)
from drake_flex.base.linalg import solve_small
from drake_flex.models.zero_dynamics import natural_frequencies


def three_links(n_modes: int, gravity: float = 0.0,
                damping_ratio: float | None = None) -> PlanarChain:
    """A rigid bar, the thesis's beam (carrying the rest; its own damping
    rule, or ``damping_ratio``) and a short rigid bar, hubs at the joints
    and a payload at the tip."""
    beam = BeamParams()
    if damping_ratio is not None:
        beam.damping_ratios = [damping_ratio]
    return PlanarChain(
        [RigidLink(0.4, 1.0, 0.2, 1.0 * 0.4**2 / 12),
         FlexibleLink(beam, n_modes),
         RigidLink(0.3, 0.3, 0.15, 0.3 * 0.3**2 / 12)],
        [Hub(0.0, 0.05), Hub(0.5, 0.01), Hub(0.2, 0.002)], 0.1, 0.0005,
        gravity)


def test_the_plant_takes_the_chains_model_and_says_so():
    with pytest.raises(TypeError, match=r"ChainArmModel\(chain, alpha\)"):
        PlanarChainPlant(three_links(2))
    with pytest.raises(ValueError, match=r"one per joint \(3\), got 2"):
        ChainArmModel(three_links(2), [0.1, 0.2])
    plant = PlanarChainPlant(ChainArmModel(three_links(2), 0.0))
    assert plant.num_continuous_states() == 2 * (3 + 2)
    assert plant.ToAutoDiffXd().model is plant.model  # one model object
    finer = plant.model.with_modes(4)  # what the dynamic design refines
    assert finer.n_q == 3 + 4 and finer.chain.links[0] == \
        plant.model.chain.links[0]
    damped = plant.model.with_damping_ratio(0.05)
    np.testing.assert_allclose(damped.modal_damping_ratios(), 0.05)
    rigid = RigidTwoLinkModel()
    assert rigid.with_modes(3) is rigid  # no flexible link: itself


def test_the_free_arms_frequencies_are_the_segment_chains():
    """The whole arm's first four free frequencies (six modes) against
    40 bars and springs in MultibodyPlant, to 1%."""
    ours = natural_frequencies(ChainArmModel(three_links(6), 0.0))
    ours = ours[ours > 1e-6][:4]
    bars = free_frequencies(segment_chain_of(three_links(6), 40))[:4]
    np.testing.assert_allclose(ours, bars, rtol=0.01)
    assert ours[0] > 50.0  # a real vibration, not a joint's rigid mode


def _loop(model, controller):
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", PlanarChainPlant(model))
    law = builder.AddNamedSystem("law", controller)
    target = builder.AddSystem(ConstantVectorSource(
        [0.5, -0.3, 0.2] + [0.0] * 6))
    y = plant.GetOutputPort("controlled_output")
    if law.HasInputPort("estimated_state"):
        builder.Connect(plant.GetOutputPort("state"),
                        law.GetInputPort("estimated_state"))
    else:
        builder.Connect(y, law.GetInputPort("controlled_output"))
    builder.Connect(target.get_output_port(), law.GetInputPort("reference"))
    builder.Connect(law.GetOutputPort("actuation"),
                    plant.GetInputPort("actuation"))
    logs = {"y": LogVectorOutput(y, builder, 0.01),
            "state": LogVectorOutput(plant.GetOutputPort("state"), builder,
                                     0.01)}
    return builder.Build(), logs


def test_an_unforced_chain_keeps_its_energy():
    model = ChainArmModel(three_links(3, 9.81, damping_ratio=0.0), 0.0)
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", PlanarChainPlant(model))
    log = LogVectorOutput(plant.GetOutputPort("state"), builder, 0.01)
    diagram = builder.Build()
    x0 = np.zeros(2 * model.n_q)
    x0[:3], x0[3:model.n_q] = [0.3, -0.5, 0.8], 0.01
    x0[model.n_q:model.n_q + 3] = [1.0, -2.0, 3.0]
    result = simulate(diagram, 1.0, loggers={"x": log}, initial_state=x0,
                      accuracy=1e-10)
    assert result.backend != "python", result.reason
    _, x = result.signals["x"]

    def energy(xk):
        q, v = xk[:model.n_q], xk[model.n_q:]
        return model.kinetic_energy(q, v) + model.potential_energy(q)

    E = np.array([energy(xk) for xk in x.T])
    assert np.max(np.abs(E - E[0])) < 1e-6 * abs(E[0])
    assert np.ptp(x[3]) > 1e-3  # the beam did vibrate


@pytest.mark.parametrize("law", ["ct", "dynamic"])
def test_the_laws_close_the_loop_on_any_chain(law):
    """Computed torque on the joints (alpha = 0), the dynamic law on the
    beam's redefined output: y follows the reference model
    r (1 - (1 + t) e^-t) (K1 = 100: two poles at -1) or settles; the
    compiled loop and Drake's Simulator on the Python systems agree."""
    if law == "ct":
        model = ChainArmModel(three_links(3), 0.0)
        controller = ComputedTorqueController(model=model, kp=100.0,
                                              kd=20.0)
    else:
        model = ChainArmModel(three_links(3), [0.0, 0.4, 0.0])
        controller = DynamicController(K1=100.0, model=model,
                                       acceleration="none")
    diagram, logs = _loop(model, controller)
    result = simulate(diagram, 3.0, loggers=logs)
    assert result.backend != "python", result.reason
    t, y = result.signals["y"]
    r = np.array([0.5, -0.3, 0.2])
    if law == "ct":
        np.testing.assert_allclose(y[:3, -1], r, atol=1e-6)
    else:
        model_response = r * (1.0 - 4.0 * np.exp(-3.0))
        np.testing.assert_allclose(y[:3, -1], model_response,
                                   atol=0.01 * np.max(np.abs(r)))
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_target_accuracy(1e-6)
    simulator.AdvanceTo(0.1)
    y_drake = logs["y"].FindLog(simulator.get_context()).data()[:3, -1]
    _, y_short = simulate(diagram, 0.1, loggers=logs).signals["y"]
    np.testing.assert_allclose(y_short[:3, -1], y_drake, atol=1e-6)


def test_a_general_solve_of_any_size_and_scalar():
    """solve_small beyond 2 x 2 on AutoDiffXd: the values and gradients
    of np.linalg.solve's."""
    rng = np.random.default_rng(3)
    A = rng.normal(size=(4, 4)) + 4.0 * np.eye(4)
    b = rng.normal(size=4)
    a = np.array([AutoDiffXd(v, np.eye(16)[i]) for i, v in
                  enumerate(A.ravel())]).reshape(4, 4)
    x = solve_small(a, b.astype(object))
    np.testing.assert_allclose(ExtractValue(x).ravel(),
                               np.linalg.solve(A, b), rtol=1e-12)
    # d x / d A_ij = -A^-1 e_i x_j
    x_ref = np.linalg.solve(A, b)
    Ainv = np.linalg.inv(A)
    grad = -np.einsum("ki,j->kij", Ainv, x_ref).reshape(4, 16)
    np.testing.assert_allclose(ExtractGradient(x), grad, atol=1e-12)
    B = rng.normal(size=(4, 3))  # several right-hand sides at once
    X = solve_small(a, B.astype(object))
    np.testing.assert_allclose(ExtractValue(X).reshape(4, 3),
                               np.linalg.solve(A, B), rtol=1e-12)


def test_computed_torque_refuses_a_middle_links_alpha_above_its_alpha_star():
    """The check reads every flexible link, not only the last joint's, and
    names the link's own alpha and alpha*."""
    from drake_flex.analysis import alpha_star

    a_star = alpha_star(ChainArmModel(three_links(3), 0.0), link=1)
    assert 0.1 < a_star < 1.0
    for alpha, refused in ((a_star - 0.01, False), (a_star + 0.01, True)):
        model = ChainArmModel(three_links(3), [0.0, alpha, 0.0])
        if refused:
            with pytest.raises(ValueError, match=(
                    rf"alpha = {alpha:g} is at or above alpha\* = "
                    rf"{a_star:.4f} ")):
                ComputedTorqueController(model=model, kp=100.0, kd=20.0)
        else:
            ComputedTorqueController(model=model, kp=100.0, kd=20.0)

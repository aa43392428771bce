"""flex1 against the tests' own segment chain (tests/segment_chain.py,
Drake's MultibodyPlant, geometrically exact): the hub-free frequencies,
and the spin-up and coasting that only geometric stiffening describes."""

import numpy as np
from pydrake.systems.analysis import (
    ApplySimulatorConfig,
    Simulator,
    SimulatorConfig,
)
import pytest
from segment_chain import (
    free_frequencies,
    segment_chain,
    segment_chain_flex2,
    tip_in_hub_frame,
)

from drake_flex.analysis import natural_frequencies
from drake_flex.models.flex1 import FlexibleLinkModel
from drake_flex.models.flex2 import RigidFlexibleTwoLinkModel
from drake_flex.models.params import FlexibleLinkParams, RigidFlexibleParams
from drake_flex.systems.plants import FlexibleLinkPlant


@pytest.mark.parametrize("payload", [0.0, 0.2])
def test_chain_frequencies_converge_to_the_assumed_modes(payload):
    """The bar chain converges as 1/N^2: at N = 40 the first two hub-free
    frequencies are within 0.2% of ours with 20 modes (5e-5 and 1e-3
    measured)."""
    params = FlexibleLinkParams()
    params.beam.payload_mass = payload
    ours = natural_frequencies(FlexibleLinkModel(params, 20))
    ours = ours[ours > 1e-6][:2]
    errors = [np.abs(free_frequencies(segment_chain(params, N))[:2] / ours
                     - 1.0) for N in (20, 40)]
    assert np.all(errors[1] < 2e-3)
    assert np.all(errors[1] < 0.3 * errors[0])  # converging, ~1/N^2


def test_flex2_chain_confirms_the_default_of_three_modes():
    """flex2's rigid link, elbow mass and hub and flexible link 2 as a
    40-segment chain: its first two free-arm frequencies (37.780, 134.38
    rad/s) are ours converged (20 modes) to 2e-4; with 3 modes (the
    default) both are within 1%, with the thesis's 2 the second is 22%
    high."""
    chain = free_frequencies(segment_chain_flex2(RigidFlexibleParams(),
                                                 40))[:2]

    def ours(n):
        w = natural_frequencies(RigidFlexibleTwoLinkModel(
            RigidFlexibleParams(), n))
        return w[w > 1e-6][:2]

    np.testing.assert_allclose(ours(20), chain, rtol=5e-4)  # 1/N^2 at N = 40
    assert np.all(np.abs(ours(3) / chain - 1.0) < 0.01)
    assert ours(2)[1] / chain[1] - 1.0 > 0.2


def _spin_up(plant, tip, torque=20.0, t_on=0.5, t_end=1.3, dt=1e-3):
    """The tip's transverse deflection in the hub frame [m] while a hub
    torque acts for t_on s, then while the arm coasts (about 14 rad/s)."""
    simulator = Simulator(plant)
    ApplySimulatorConfig(SimulatorConfig(
        integration_scheme="runge_kutta5", accuracy=1e-6,
        max_step_size=1e-3), simulator)
    context = simulator.get_mutable_context()
    port = (plant.get_actuation_input_port()
            if hasattr(plant, "get_actuation_input_port")
            else plant.GetInputPort("actuation"))
    port.FixValue(context, [torque])
    times = np.arange(0.0, t_end + dt / 2, dt)
    w = []
    for t in times:
        if t >= t_on:
            port.FixValue(context, [0.0])
        simulator.AdvanceTo(t)
        w.append(tip(context)[1])
    coasting = times > t_on + 0.1
    return times[coasting], np.array(w)[coasting]


def _vibration(times, w) -> tuple[float, float]:
    """(frequency [rad/s], peak |w| [m]) of the coasting vibration."""
    centred = w - w.mean()
    crossings = times[np.where(np.diff(np.sign(centred)) != 0)[0]]
    return np.pi / np.mean(np.diff(crossings)), float(np.max(np.abs(w)))


def _ours(stiffening: bool):
    params = FlexibleLinkParams(hub_damping=0.0)
    params.beam.damping_ratios = [0.0]
    params.beam.geometric_stiffening = stiffening
    plant = FlexibleLinkPlant(params, 5)
    model = plant.model

    def tip(context):
        x = context.get_continuous_state_vector().CopyToVector()
        c, s = np.cos(x[0]), np.sin(x[0])
        p = model.forward_kinematics(x[:model.n_q])
        return [c * p[0] + s * p[1], -s * p[0] + c * p[1]]

    return plant, tip


def test_spin_up_and_coasting_need_geometric_stiffening():
    """20 N m on the hub for 0.5 s, then coasting at about 14 rad/s, above
    half the link's first frequency: with stiffening the tip's vibration
    frequency is within 1% of the chain's (0.15% measured) and its peak
    within 10% (1.3%); without, the frequency is 13% low and the peak a
    sixth of the chain's."""
    chain = segment_chain(FlexibleLinkParams(), 20)
    f_chain, peak_chain = _vibration(*_spin_up(
        chain, lambda context: tip_in_hub_frame(chain, context)))
    f_stiff, peak_stiff = _vibration(*_spin_up(*_ours(True)))
    f_plain, peak_plain = _vibration(*_spin_up(*_ours(False)))
    assert abs(f_stiff / f_chain - 1.0) < 0.01
    assert abs(peak_stiff / peak_chain - 1.0) < 0.10
    assert f_plain < 0.9 * f_chain and peak_plain < 0.5 * peak_chain

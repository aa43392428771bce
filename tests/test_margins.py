"""The sampled loop's return ratios (design_margins.return_ratio, by the
Schur form) against closed forms and against a dense solve at each
frequency: what every margin of the sampled design rule is read from."""

import numpy as np
import pytest

from drake_flex.scenario.catalog import load_named
from drake_flex.scenario.overrides import apply
from drake_flex.systems.controllers import design_margins as dm
from drake_flex.systems.controllers.design import refined
from drake_flex.systems.controllers.design_sampled import (
    SampledLoop,
    sampled_loop,
    with_damping,
)

J, KP, KD, H = 0.5, 40.0, 6.0, 1e-3


def _held_pd(delay: int) -> SampledLoop:
    """A rigid inertia J under u = -KP theta - KD omega, sampled and held
    every H s, ``delay`` periods late: states [theta, omega] (and the
    torque computed at the last sample)."""
    Phi = np.array([[1.0, H], [0.0, 1.0]])
    Gp = np.array([H * H / (2 * J), H / J])
    law = np.array([-KP, -KD])
    N = 2 + delay
    M, G, Hm = np.zeros((N, N)), np.zeros((N, 1)), np.zeros((1, N))
    M[:2, :2], G[:2, 0] = Phi, Gp
    if delay:
        M[2, :2], Hm[0, 2] = law, 1.0
    else:
        Hm[0, :2] = law
    return SampledLoop(M, G, Hm, H)


@pytest.mark.parametrize("delay", [0, 1])
def test_a_held_pd_on_an_inertia_is_its_closed_form(delay):
    """L(z) = z^-delay (KP h^2 (z + 1) / (2 J (z - 1)^2) + KD h / (J (z -
    1))): the zero-order hold of 1 / (J s^2) and of 1 / (J s), the open
    loop's double pole at z = 1 included."""
    omega = np.geomspace(0.1, np.pi / H, 400)
    z = np.exp(1j * omega * H)
    exact = (KP * H * H * (z + 1) / (2 * J * (z - 1) ** 2)
             + KD * H / (J * (z - 1))) / z**delay
    found = dm.return_ratio(_held_pd(delay), 0, omega)
    np.testing.assert_allclose(found, exact, rtol=1e-9)
    np.testing.assert_allclose(dm.solved_return_ratio(_held_pd(delay), 0,
                                                      omega), exact,
                               rtol=1e-9)


@pytest.fixture(scope="module")
def main_loop() -> SampledLoop:
    """The main diagram's design at 1 kHz, on the beam it is checked on
    (refined, at the damping floor): two actuator inputs."""
    from drake_flex.diagram import build_diagram

    law = build_diagram(apply(load_named("main"),
                              {"control.sample_period": 0.001})).controller
    found = law.design.sampled
    return sampled_loop(law.design,
                        with_damping(refined(law.model), found.damping_floor),
                        found.period, found.delay_periods,
                        acceleration=law.acceleration)


def test_the_main_designs_ratios_are_the_dense_solves_and_its_sensitivity(
        main_loop):
    """Each L_j equals the dense solve (to 1e-6 of max(1, |L_j|) where
    |L_j| < 1e3: below, an open joint's double pole makes both a
    near-singular system's answer) and 1 / (1 + L_j) equals the diagonal
    of the input sensitivity I + H (zI - M)^-1 G with every loop closed;
    the margins of the two agree to 1e-5 dB and deg."""
    loop = main_loop
    omega = dm.frequency_grid(loop)
    z = np.exp(1j * omega * loop.period)
    every = np.arange(0, omega.size, 25)
    eye = np.eye(loop.M.shape[0])
    for j in range(loop.H.shape[0]):
        L = dm.return_ratio(loop, j, omega)
        dense = dm.solved_return_ratio(loop, j, omega)
        kept = np.abs(dense) < 1e3
        assert np.all(np.abs(L - dense)[kept]
                      <= 1e-6 * np.maximum(1.0, np.abs(dense[kept])))
        S = np.array([1.0 + loop.H[j] @ np.linalg.solve(
            zk * eye - loop.M, loop.G[:, j]) for zk in z[every]])
        sensitive = kept[every]
        np.testing.assert_allclose((1.0 / (1.0 + L[every]))[sensitive],
                                   S[sensitive], rtol=1e-6, atol=1e-9)
        a, b = dm.channel_margins(L), dm.channel_margins(dense)
        assert np.allclose(a, b, rtol=0, atol=1e-5), (a, b)

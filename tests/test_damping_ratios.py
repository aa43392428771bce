"""Measured modal damping, one ratio per mode: the clamped beam's free
vibration decays at exactly those ratios (from the eigenvalues of its
modal equations, independent of how E2 is built), a model refined past
them gives its higher modes the last one, and the design's check runs on
it (it used to fail on a broadcast)."""

import numpy as np
import pytest

from drake_flex import FlexibleLinkModel
from drake_flex.models.params import FlexibleLinkParams
from drake_flex.scenario import load_scenario
from drake_flex.systems.controllers.design_loop import refined


def decay_ratios(model) -> np.ndarray:
    """zeta of each mode of the link with its hub held: -Re(s) / |s| of
    the eigenvalues of M_dd d'' + E2 d' + K d = 0, slowest first."""
    n = model.n_u
    M = model.mass_matrix(np.zeros(model.n_q))[n:, n:]
    A = np.block([[np.zeros_like(M), np.eye(len(M))],
                  [-np.linalg.solve(M, model.K), -np.linalg.solve(M,
                                                                  model.E2)]])
    s = np.linalg.eigvals(A)
    s = s[s.imag > 0]
    s = s[np.argsort(np.abs(s))]
    return -s.real / np.abs(s)


def test_one_ratio_per_mode_is_the_beams_decay():
    ratios = [0.005, 0.01, 0.015, 0.02]
    params = FlexibleLinkParams()
    params.beam.damping_ratios = ratios
    model = FlexibleLinkModel(params, 4)
    np.testing.assert_allclose(decay_ratios(model), ratios, rtol=1e-9)
    same = FlexibleLinkParams()
    same.beam.damping_ratios = [0.01]
    every = FlexibleLinkModel(same, 4)
    np.testing.assert_allclose(decay_ratios(every), 0.01, rtol=1e-9)


def test_a_refined_beam_gives_its_higher_modes_the_last_ratio():
    params = FlexibleLinkParams()
    params.beam.damping_ratios = [0.01, 0.02]
    fine = refined(FlexibleLinkModel(params, 2), 6)
    np.testing.assert_allclose(decay_ratios(fine),
                               [0.01, 0.02, 0.02, 0.02, 0.02, 0.02],
                               rtol=1e-9)


@pytest.mark.parametrize("plant, n", [("flex1", 4), ("flex2", 3)])
def test_a_run_with_one_ratio_per_mode_is_designed_and_checked(plant, n):
    from drake_flex.run import run

    ratios = ", ".join(["0.015"] * n)
    result = run(load_scenario(data=(
        f"plant: {plant}\ncontroller: dynamic\nduration: 0.05\n"
        f"n_modes: {n}\n{plant}:\n  beam:\n"
        f"    damping_ratios: [{ratios}]\n")))
    assert result.metrics["t_final"] == pytest.approx(0.05)


def test_a_count_of_ratios_that_fits_no_rule_is_refused_in_one_line():
    with pytest.raises(ValueError, match=r"^flex1\.beam\.damping_ratios "
                       r"has 3 ratios: give one for every mode or one "
                       r"per mode \(n_modes = 4\)$"):
        load_scenario(data="plant: flex1\nn_modes: 4\nflex1:\n  beam:\n"
                      "    damping_ratios: [0.01, 0.02, 0.03]\n")

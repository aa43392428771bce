"""Input shaping: the shapers' impulses and Singer and Seering's residual
vibration formula, and the shaped step on flex1 under the hub PD measured
on the closed loop's first flexible mode (its modal coordinate, from
Drake's linearisation): the exact ZV leaves under 5% of the unshaped
vibration, a 20% frequency error leaves what the formula says (to 10%),
and ZVD is flatter than ZV there."""

import math

import numpy as np
import pytest

from drake_flex.analysis.closed_loop import linearize_closed_loop
from drake_flex.analysis.shaper_mode import first_flexible_mode
from drake_flex.analysis.study import scenario_for
from drake_flex.overrides import set_value
from drake_flex.run import run
from drake_flex.shaping import design, residual_vibration


@pytest.mark.parametrize("kind", ["zv", "zvd", "ei"])
@pytest.mark.parametrize("zeta", [0.0, 0.1])
def test_shapers_sum_to_one_and_cancel_their_mode(kind, zeta):
    shaper = design(kind, 20.0, zeta)
    assert sum(shaper.amplitudes) == pytest.approx(1.0, abs=1e-15)
    at_design = residual_vibration(shaper, 20.0, zeta)
    if kind == "ei":  # EI leaves its tolerance (undamped design)
        if zeta == 0.0:
            assert at_design == pytest.approx(0.05, abs=1e-12)
    else:
        assert at_design < 1e-12


def test_the_undamped_robustness_formulas():
    """ZV: V = |cos(pi/2 w/w_m)|; ZVD: cos^2 of the same."""
    w = np.linspace(0.5, 1.5, 11) * 10.0
    phase = 0.5 * math.pi * w / 10.0
    np.testing.assert_allclose(
        residual_vibration(design("zv", 10.0), w), np.abs(np.cos(phase)),
        atol=1e-12)
    np.testing.assert_allclose(
        residual_vibration(design("zvd", 10.0), w), np.cos(phase) ** 2,
        atol=1e-12)


@pytest.fixture(scope="module")
def loop():
    """flex1 under the hub PD, a 0.1 rad step (linear range), 1% beam
    damping; its first flexible mode and that mode's left eigenvector."""
    base = scenario_for("flex1", "pd", 2)
    for key, value in {"flex1.beam.damping_ratios": [0.01],
                       "reference.target": [0.1], "duration": 0.6}.items():
        base = set_value(base, key, value)
    omega, zeta = first_flexible_mode(base)
    linear, _ = linearize_closed_loop(base)
    lam, vectors = np.linalg.eig(linear.A())
    pole = complex(-zeta * omega, omega * math.sqrt(1.0 - zeta**2))
    left = np.linalg.inv(vectors)[np.argmin(np.abs(lam - pole))]
    x_final = np.zeros(lam.size)
    x_final[0] = 0.1

    def amplitude(kind: str, frequency: float, at: float = 0.3) -> float:
        s = base
        if kind != "none":
            for key, value in {"reference.shaper.kind": kind,
                               "reference.shaper.frequency": frequency,
                               "reference.shaper.damping": zeta}.items():
                s = set_value(s, key, value)
        t, x = run(s).signals["state"]
        return abs(left @ (x[:, np.searchsorted(t, at)] - x_final))

    return omega, zeta, amplitude, amplitude("none", omega)


def _formula(kind, frequency, omega, zeta):
    """Singer and Seering's V, turned into the ratio to the unshaped
    response at the same time after the last impulse (x exp(zeta w t_N)):
    what the modal amplitude at 0.3 s measures."""
    shaper = design(kind, frequency, zeta)
    return residual_vibration(shaper, omega, zeta) * math.exp(
        zeta * omega * shaper.duration)


def test_an_exact_zv_leaves_under_5_percent(loop):
    omega, zeta, amplitude, unshaped = loop
    assert amplitude("zv", omega) < 0.05 * unshaped


def test_a_20_percent_frequency_error_follows_the_formula(loop):
    omega, zeta, amplitude, unshaped = loop
    design_frequency = omega / 1.2  # the mode is 20% above the design
    zv = amplitude("zv", design_frequency) / unshaped
    zvd = amplitude("zvd", design_frequency) / unshaped
    assert zv == pytest.approx(_formula("zv", design_frequency, omega,
                                        zeta), rel=0.1)
    assert zvd == pytest.approx(_formula("zvd", design_frequency, omega,
                                         zeta), rel=0.1)
    assert zvd < 0.5 * zv  # ZVD: flatter


def test_the_shaped_scenarios_cut_the_residual_vibration():
    from drake_flex.catalog import resolve
    from drake_flex.scenario import load_scenario

    for name, factor in (("flex1_shaping_pd", 0.05),
                         ("flex1_shaping_ct", 0.5)):
        shaped = load_scenario(str(resolve(name)))
        plain = set_value(shaped, "reference.shaper.kind", "none")
        a, b = run(shaped), run(plain)
        assert a.fast_path  # the staircase compiles
        assert a.metrics["residual_vibration"] < \
            factor * b.metrics["residual_vibration"], name

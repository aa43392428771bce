"""Input shaping: the shapers' impulses and Singer and Seering's residual
vibration formula, and the shaped step on flex1 under the hub PD measured
on the closed loop's first flexible mode (its modal coordinate, from
Drake's linearisation): the exact ZV leaves under 5% of the unshaped
vibration, a 20% frequency error leaves what the formula says (to 10%),
and ZVD is flatter than ZV there."""

import math

import numpy as np
import pytest

from drake_flex.analysis.shaping_study import modal_probe, same_time_ratio
from drake_flex.analysis.study import scenario_for
from drake_flex.models.shaping import design, residual_vibration
from drake_flex.run import run
from drake_flex.scenario.overrides import set_value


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
def probe():
    """flex1 under the hub PD, a 0.1 rad step (linear range), 1% beam
    damping: its first flexible mode's amplitude at 0.3 s."""
    base = scenario_for("flex1", "pd", 2)
    for key, value in {"flex1.beam.damping_ratios": [0.01],
                       "reference.target": [0.1], "duration": 0.6}.items():
        base = set_value(base, key, value)
    found = modal_probe(base)
    return found, found.amplitude()


def test_an_exact_zv_leaves_under_5_percent(probe):
    found, unshaped = probe
    assert found.amplitude("zv") < 0.05 * unshaped


def test_a_20_percent_frequency_error_follows_the_formula(probe):
    found, unshaped = probe
    design_frequency = found.omega / 1.2  # the mode 20% above the design
    ratios = {}
    for kind in ("zv", "zvd"):
        ratios[kind] = found.amplitude(kind, design_frequency) / unshaped
        assert ratios[kind] == pytest.approx(same_time_ratio(
            kind, design_frequency, found.omega, found.zeta), rel=0.1)
    assert ratios["zvd"] < 0.5 * ratios["zv"]  # ZVD: flatter


def test_the_shaped_scenarios_cut_the_residual_vibration():
    from drake_flex.scenario import load_scenario
    from drake_flex.scenario.catalog import resolve

    for name, factor in (("flex1_shaping_pd", 0.05),
                         ("flex1_shaping_ct", 0.5)):
        shaped = load_scenario(str(resolve(name)))
        plain = set_value(shaped, "reference.shaper.kind", "none")
        a, b = run(shaped), run(plain)
        assert a.fast_path  # the staircase compiles
        assert a.metrics["residual_vibration"] < \
            factor * b.metrics["residual_vibration"], name


def test_the_robustness_script_writes_its_curves(tmp_path):
    import json
    import subprocess
    import sys

    from conftest import ROOT
    import matplotlib.image

    out = tmp_path / "shaping"
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "shaper_robustness.py"),
         "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    data = json.loads((out / "robustness.json").read_text())
    for kind in ("zv", "zvd"):
        curve = data["curves"][kind]
        np.testing.assert_allclose(curve["measured"][:3] + curve[
            "measured"][4:], curve["formula"][:3] + curve["formula"][4:],
            rtol=0.1)
    for figure in ("robustness", "tip_vibration"):
        image = matplotlib.image.imread(out / f"{figure}.png")[..., :3]
        assert image.std() > 0.05, f"{figure}.png is blank"

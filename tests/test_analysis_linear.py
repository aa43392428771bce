"""The linear analysis: frequencies from Drake's Linearize against the
generalised eigenvalues of (K, M) at rest, alpha* from the transmission
zeros against the zero dynamics' alpha*, the input sensitivity of the hub
PD against its loop gain built by hand from the plant's linearisation,
and the analysis script's files."""

import json

import numpy as np
import pytest

from drake_flex import (
    BeamParams,
    FlexibleLinkParams,
    FlexibleLinkPlant,
    RigidFlexibleParams,
    RigidFlexibleTwoLinkPlant,
)
from drake_flex.analysis import alpha_star
from drake_flex.analysis.sensitivity import input_sensitivity
from drake_flex.analysis.study import scenario_for
from drake_flex.systems.linear import (
    alpha_star_from_zeros,
    linearize_plant,
    modes,
    output_matrix,
    transmission_zeros,
)

PLANTS = {"flex1": FlexibleLinkPlant, "flex2": RigidFlexibleTwoLinkPlant}


def _undamped(name: str, n_modes: int):
    beam = BeamParams(damping_ratios=[0.0])
    if name == "flex1":
        return FlexibleLinkPlant(FlexibleLinkParams(beam=beam), n_modes)
    params = RigidFlexibleParams()
    params.beam.damping_ratios = [0.0]
    return RigidFlexibleTwoLinkPlant(params, n_modes)


@pytest.mark.parametrize("name", PLANTS)
@pytest.mark.parametrize("n_modes", [1, 2, 3])
def test_linearize_gives_the_generalised_eigenvalues(name, n_modes):
    """Undamped, the poles of Drake's linearisation at rest are 0 (the
    free joints) and +-j omega_i, omega_i^2 the eigenvalues of (K, M)."""
    plant = _undamped(name, n_modes)
    poles = np.linalg.eigvals(linearize_plant(plant).A)
    assert np.max(np.abs(poles.real)) < 1e-6 * np.max(np.abs(poles))
    omega = np.sort(poles.imag[poles.imag > 1e-6])
    expected = modes(plant.model).free
    assert omega.size == expected.size == n_modes
    np.testing.assert_allclose(omega, expected, rtol=1e-9)


def test_the_clamped_frequencies_are_the_beams():
    """Hub clamped, flex1 without payload is a clamped-free beam:
    omega_1 = 1.8751^2 sqrt(EI / (rho A l^4))."""
    plant = FlexibleLinkPlant(n_modes=3)
    link = plant.model.link
    beam = FlexibleLinkParams().beam
    first = 1.875104069**2 * np.sqrt(beam.EI / (beam.mass / beam.length
                                                * beam.length**4))
    assert modes(plant.model).clamped[0] == pytest.approx(first, rel=1e-6)
    assert link.payload_mass == 0.0


@pytest.mark.parametrize("name", PLANTS)
@pytest.mark.parametrize("n_modes", [1, 2, 3])
def test_alpha_star_from_the_zeros_is_the_zero_dynamics(name, n_modes):
    plant = PLANTS[name](n_modes=n_modes)
    found = alpha_star_from_zeros(plant)
    assert found == pytest.approx(alpha_star(plant.model, damped=True),
                                  abs=1e-3)
    lin = linearize_plant(plant)
    below = transmission_zeros(lin, output_matrix(plant.model, found - 0.01))
    above = transmission_zeros(lin, output_matrix(plant.model, found + 0.01))
    assert np.all(below.real < 0) and np.any(above.real > 0)


def test_the_hub_pd_sensitivity_is_one_over_one_plus_its_loop_gain():
    """flex1 under the hub PD: u = kp (r - theta) - kd thetadot, so L(s) =
    (kp + kd s) P(s) with P the plant's torque-to-theta channel
    (linearised alone); S = 1 / (1 + L)."""
    import control

    scenario = scenario_for("flex1", "pd", 2)
    kp, kd = scenario.pd.kp[0], scenario.pd.kd[0]
    omega = np.logspace(-1, 3, 60)
    found = input_sensitivity(scenario, omega)
    plant = FlexibleLinkPlant(n_modes=2)
    lin = linearize_plant(plant, [scenario.reference.target[0]])
    P = control.ss(lin.A, lin.B, output_matrix(plant.model, 0.0), 0.0)
    L = control.tf([kd, kp], [1.0]) * P
    s = 1j * omega
    L_values = np.array([complex(L(x)) for x in s])
    np.testing.assert_allclose(found.S[:, 0, 0], 1.0 / (1.0 + L_values),
                               rtol=1e-7)
    gm, pm, *_ = control.stability_margins(control.frd(L_values, omega))
    assert found.phase_margin[0] == pytest.approx(pm, rel=1e-6)
    assert found.peak[0] == pytest.approx(
        np.max(np.abs(1.0 / (1.0 + L_values))), rel=1e-9)


def test_the_analysis_script_writes_its_numbers_and_figures(tmp_path):
    import subprocess
    import sys

    from conftest import ROOT
    import matplotlib.image

    out = tmp_path / "analysis"
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "analyze.py"), "--plant",
         "flex1", "--n-modes", "2", "--out", str(out)],
        capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "alpha* from the transmission zeros (every flexible link's " \
        "alpha together): 0.7252" in done.stdout
    data = json.loads((out / "analysis.json").read_text())
    assert data["alpha_star_zeros"] == pytest.approx(
        data["alpha_star_zero_dynamics"], abs=1e-3)
    assert set(data["laws"]) == {"pd", "ct", "dynamic", "lqr", "lqg",
                                 "nmpc"}
    # a sampled law has no continuous linearisation: said, not a crash
    assert "samples its law" in data["laws"]["nmpc"]["refused"]
    lqr, lqg = data["laws"]["lqr"], data["laws"]["lqg"]
    assert lqr["phase_margin_deg"][0] > 60  # LQR's guarantee: >= 60 deg
    # LQG keeps no such guarantee (Doyle 1978): its margins are smaller
    assert lqg["phase_margin_deg"][0] < lqr["phase_margin_deg"][0]
    assert lqg["gain_margin"][0] < 1e3 <= float(lqr["gain_margin"][0])
    for figure in ("modes", "zeros", "bode", "sensitivity"):
        image = matplotlib.image.imread(out / f"{figure}.png")[..., :3]
        assert image.std() > 0.05, f"{figure}.png is blank"
    again = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "analyze.py"), "--plant",
         "flex2", "--out", str(out)], capture_output=True, text=True,
        timeout=600, cwd=tmp_path)
    assert again.returncode == 2  # another arm's analysis: not replaced
    assert "analysis_flex1" in again.stderr

"""Identification (drake_flex.identify, scripts/identify.py): known
parameters are fitted back from a log the package made from them, with
the encoder's quantisation and gauge noise added; the shipped record is
fitted and written as a runnable scenario; bad input is one line."""

import json

import numpy as np
import pytest

from drake_flex.analysis.replay_fit import (
    arm_signals,
    fit_percent,
    linear_replay,
)
from drake_flex.base.tables import Table, load_table
from drake_flex.identify import identify, replay
from drake_flex.models.rotflex import PUBLISHED_A, PUBLISHED_B
from drake_flex.models.sensing import encoder_resolution, quantise
from drake_flex.run import run
from drake_flex.scenario import load_scenario
from drake_flex.scenario.catalog import load_named
from drake_flex.scenario.overrides import apply

KEYS = ("rotflex.beam.youngs_modulus", "rotflex.beam.damping_ratios",
        "actuators.motor.viscous_friction")


def _drake_log(scenario, truth, columns, duration=None):
    """The scenario run by the package (Drake's Simulator on the
    nonlinear arm, not the fit's compiled rollout) with ``truth``: the
    record's ``columns`` and the run's theta and gauge angle at the
    record's times (up to ``duration``)."""
    if duration is not None:
        truth = {**truth, "duration": duration}
    record = load_table(scenario.input.path(), columns, "t_s")
    keep = record.time - record.time[0] <= (duration or scenario.duration)
    made = arm_signals(run(apply(scenario, truth)), record.time[keep])
    return Table(record.time[keep], {
        **{c: record.columns[c][keep] for c in columns},
        "theta": made["theta"], "alpha": made["alpha (gauge)"]})


def _assert_fitted_back(found, truth, keys):
    assert found.converged
    for key in keys:
        true = truth[key][0] if isinstance(truth[key], list) else truth[key]
        assert found.parameters[key] == pytest.approx(true, rel=0.02), key
        assert abs(found.parameters[key] - true) <= \
            3.0 * found.standard_errors[key], key


def test_known_parameters_are_fitted_back_within_2_percent():
    """The rotary link run by the package from the recorded voltage (the
    nonlinear arm in Drake's Simulator) with EI 10% stiffer, 1.2%
    damping and 0.025 N m s/rad of friction, read through a 4096-count
    encoder and with 2e-4 rad of gauge noise, fitted from the published
    figures by the compiled nonlinear replay: each value within 2%, and
    within three standard errors (the noise's, from the Jacobian at the
    optimum)."""
    scenario = load_named("rotflex_replay")
    E0 = scenario.plant_params().beam.youngs_modulus
    truth = {KEYS[0]: 1.1 * E0, KEYS[1]: [0.012], KEYS[2]: 0.025}
    made = _drake_log(scenario, truth, ["voltage_V"])
    rng = np.random.default_rng(7)
    log = Table(made.time, {
        "voltage_V": made.columns["voltage_V"],
        "theta": quantise(made.columns["theta"], encoder_resolution(4096)),
        "alpha": made.columns["alpha"]
        + 2e-4 * rng.standard_normal(made.time.size)})
    found = identify(scenario, log, {"theta": "theta", "alpha": "alpha"},
                     list(KEYS), (0.0, 2.5), (2.5, 5.0))
    _assert_fitted_back(found, truth, KEYS)
    assert found.replay == "nonlinear"
    assert min(found.fit_percent["validate"].values()) > 95.0


def test_a_prescribed_motion_fits_the_link_back():
    """The link under the record's servo angle as prescribed motion (the
    package's run, first 2 s) with EI 10% stiffer and 1.2% damping, 2e-4
    rad of gauge noise: the compiled nonlinear replay fits both back to
    2%, within three standard errors. (The linear replay's small-motion
    model leaves out the swing's centrifugal softening of the link, which
    the damping absorbs: its fit is biased there.)"""
    scenario = load_named("rotflex_motion")
    E0 = scenario.plant_params().beam.youngs_modulus
    truth = {KEYS[0]: 1.1 * E0, KEYS[1]: [0.012]}
    made = _drake_log(scenario, truth, ["theta_rad"], duration=2.0)
    rng = np.random.default_rng(8)
    log = Table(made.time, {
        "theta_rad": made.columns["theta_rad"],
        "alpha": made.columns["alpha"]
        + 2e-4 * rng.standard_normal(made.time.size)})
    found = identify(scenario, log, {"alpha": "alpha"}, list(KEYS[:2]),
                     (0.0, 1.2), (1.2, 2.0))
    _assert_fitted_back(found, truth, KEYS[:2])


def test_the_linear_replay_fits_its_own_log_back():
    """how="linear": a log the linearised arm made (its own model, so a
    check of that replay and the fitting alone) is fitted back to 0.5%."""
    scenario = load_named("rotflex_replay")
    record = load_table(scenario.input.path(), ["voltage_V"], "t_s")
    E0 = scenario.plant_params().beam.youngs_modulus
    truth = {KEYS[0]: 1.1 * E0, KEYS[1]: [0.012], KEYS[2]: 0.025}
    t = record.time - record.time[0]
    made = replay(apply(scenario, truth), t, record.signals(["voltage_V"]),
                  "linear")
    log = Table(record.time, {"voltage_V": record.columns["voltage_V"],
                              **made})
    found = identify(scenario, log, {"theta": "theta", "alpha": "alpha"},
                     list(KEYS), (0.0, 2.5), (2.5, 5.0), how="linear")
    assert found.replay == "linear"
    for key in KEYS:
        true = truth[key][0] if isinstance(truth[key], list) else truth[key]
        assert found.parameters[key] == pytest.approx(true, rel=5e-3), key


def test_the_record_is_fitted_and_written_as_a_scenario(cli, tmp_path):
    """scripts/identify.py on the shipped record (train on the first
    half, validate on the second): identified.yaml runs as a scenario,
    fit.json has the contract's fields, and on the held-out half the
    fitted model follows theta better than the published linear model."""
    out = tmp_path / "id"
    res = cli_identify(cli, "--out", str(out))
    assert res.returncode == 0, res.stderr
    found = json.loads((out / "fit.json").read_text())
    assert set(found) >= {"parameters", "standard_errors", "fit_percent",
                          "converged", "train", "validate", "replay"}
    assert found["replay"] == "nonlinear"
    assert set(found["parameters"]) == set(KEYS)
    assert (out / "fit.png").stat().st_size > 0
    scenario = load_scenario(filename=str(out / "identified.yaml"))
    for key in KEYS:
        value = scenario
        for part in key.split("."):
            value = getattr(value, part)
        value = value[0] if isinstance(value, list) else value
        assert value == pytest.approx(found["parameters"][key])
    record = load_table(scenario.input.path(),
                        ["voltage_V", "theta_rad", "alpha_rad"], "t_s")
    t = record.time - record.time[0]
    theirs = linear_replay(PUBLISHED_A, PUBLISHED_B, np.eye(4)[:2], t,
                           record.columns["voltage_V"])
    held_out = t >= 2.5
    published = fit_percent(record.columns["theta_rad"][held_out],
                            theirs[0][held_out])
    assert found["fit_percent"]["validate"]["theta"] > published


def cli_identify(cli, *args):
    from pathlib import Path
    import subprocess
    import sys

    script = Path(__file__).parents[1] / "scripts" / "identify.py"
    return subprocess.run([sys.executable, str(script), *args],
                          capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("args, what", [
    (["--train", "3,1"], "--train needs 0 <= T0 < T1"),
    (["--validate", "x"], "--validate takes T0,T1"),
    (["--weights", "1"], "--weights takes two numbers"),
    (["--fit", "rotflex.beam.length_of_it"], "length_of_it"),
    (["--scenario", "main"], "input must play the log's command"),
    (["--max-evaluations", "0"], "--max-evaluations takes a whole"),
    (["--replay", "exact"], "--replay: invalid choice"),
    (["--theta", "no_such"], "no column 'no_such'"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(cli, tmp_path,
                                                           args, what):
    out = tmp_path / "never"
    res = cli_identify(cli, *args, "--out", str(out))
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1, res.stderr
    assert what in lines[0] and "Traceback" not in res.stderr
    assert not out.exists()


def test_the_servo_angle_as_prescribed_motion_fits_alpha(cli, tmp_path):
    """scripts/identify.py on rotflex_motion: the link's keys only (a
    prescribed motion is given past the motor), fitted to alpha; its
    identified.yaml runs the same prescribed motion."""
    out = tmp_path / "motion"
    res = cli_identify(cli, "--scenario", "rotflex_motion", "--out",
                       str(out))
    assert res.returncode == 0, res.stderr
    found = json.loads((out / "fit.json").read_text())
    assert set(found["parameters"]) == set(KEYS[:2])
    assert set(found["fit_percent"]["validate"]) == {"alpha"}
    assert found["fit_percent"]["validate"]["alpha"] > 75.0
    scenario = load_scenario(filename=str(out / "identified.yaml"))
    assert scenario.input.kind == "motion"


def test_a_key_the_signals_do_not_depend_on_is_one_line(cli, tmp_path):
    out = tmp_path / "never"
    res = cli_identify(cli, "--scenario", "rotflex_motion", "--fit",
                       KEYS[2], "--out", str(out))
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1, res.stderr
    assert "do not depend on it" in lines[0] and not out.exists()


def test_a_voltage_offset_is_fitted_back():
    """input.offset, a key of any sign: a log the replay made with a -60
    mV offset of the voltage is fitted back to 1 mV."""
    scenario = load_named("rotflex_replay")
    record = load_table(scenario.input.path(), ["voltage_V"], "t_s")
    t = record.time - record.time[0]
    made = replay(apply(scenario, {"input.offset": [-0.06]}), t,
                  record.signals(["voltage_V"]))
    log = Table(record.time, {"voltage_V": record.columns["voltage_V"],
                              "theta": made["theta"],
                              "alpha": made["alpha"]})
    found = identify(scenario, log, {"theta": "theta", "alpha": "alpha"},
                     ["input.offset"], (0.0, 2.5), (2.5, 5.0))
    assert found.parameters["input.offset"] == pytest.approx(-0.06,
                                                             abs=1e-3)


def test_a_fit_that_does_not_converge_says_so_and_keeps_its_best(
        cli, tmp_path):
    """A budget of 2 replays: exit 1, the reason on stderr, and the best
    point written (converged false)."""
    out = tmp_path / "short"
    res = cli_identify(cli, "--max-evaluations", "2", "--out", str(out))
    assert res.returncode == 1, res.stderr
    assert "did not converge" in res.stderr
    found = json.loads((out / "fit.json").read_text())
    assert found["converged"] is False
    assert (out / "identified.yaml").exists()

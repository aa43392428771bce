"""Computed torque and dynamic control of the flexible arms on the
redefined output (thesis 4.9-4.11, 4.35-4.37)."""

import json
import math

import numpy as np
import pytest

from drake_flex import ComputedTorqueController
from drake_flex.models.flex1 import FlexibleLinkModel
from drake_flex.models.params import FlexibleLinkParams
from drake_flex.run import run
from drake_flex.scenario import Scenario


def second_order_error(t, e0, kp, kd):
    """e'' + kd e' + kp e = 0 from (e0, 0)."""
    disc = kd * kd - 4 * kp
    if disc == 0:
        return e0 * (1 + kd / 2 * t) * np.exp(-kd / 2 * t)
    if disc > 0:
        s1 = (-kd + math.sqrt(disc)) / 2
        s2 = (-kd - math.sqrt(disc)) / 2
        return e0 * (s2 * np.exp(s1 * t) - s1 * np.exp(s2 * t)) / (s2 - s1)
    wd = math.sqrt(-disc) / 2
    return e0 * np.exp(-kd / 2 * t) * (np.cos(wd * t)
                                       + kd / (2 * wd) * np.sin(wd * t))


@pytest.mark.parametrize("plant", ["flex1", "flex2"])
def test_computed_torque_tracks_the_prefiltered_reference_exactly(plant):
    """With the prefilter (3.14) started at the initial output, e = qd - y
    obeys e'' + Kd e' + Kp e = 0 from e = e' = 0: it stays at zero."""
    s = Scenario.for_plant(plant, "ct")
    n = s.num_joints()
    s.ct.kp, s.ct.kd = [100.0] * n, [14.0] * n  # lambda = 10, xi = 0.7
    s.reference.prefilter.enabled = True
    result = run(s)
    assert result.metrics["stable"]
    _, y = result.signals["controlled_output"]
    _, ref = result.signals["reference"]
    assert np.max(np.abs(ref[:n] - y[:n])) < 1e-4
    assert max(abs(e) for e in result.metrics["tip_error"]) < 5e-3


def test_computed_torque_step_follows_the_linear_error_dynamics_flex1():
    """A raw unit step on flex1: r - y follows e'' + Kd e' + Kp e = 0."""
    s = Scenario.for_plant("flex1", "ct")
    kp, kd = 100.0, 14.0
    s.ct.kp, s.ct.kd = [kp], [kd]
    s.duration = 4.0
    result = run(s)
    assert result.metrics["stable"]
    t, y = result.signals["controlled_output"]
    np.testing.assert_allclose(1.0 - y[0], second_order_error(t, 1.0, kp,
                                                              kd),
                               atol=1e-4)


def test_computed_torque_refuses_alpha_above_alpha_star():
    # the thesis's alpha = 0.84 for flex1 lies above alpha* = 0.725
    model = FlexibleLinkModel(FlexibleLinkParams(alpha=0.84))
    with pytest.raises(ValueError, match="alpha\\* = 0.72"):
        ComputedTorqueController(model, kp=100, kd=100)
    ComputedTorqueController(FlexibleLinkModel(), kp=100, kd=100)


def test_cli_refuses_alpha_above_alpha_star(cli, tmp_path):
    res = cli("--plant", "flex1", "--ctrl", "ct", "--set", "flex1.alpha=0.84",
              "--out", str(tmp_path / "x"))
    assert res.returncode == 2, res.stderr
    assert "alpha*" in res.stderr and len(res.stderr.splitlines()) == 1


def test_flex2_dynamic_regulation_ends_at_the_reference_models_residual():
    """The main command's run (K1 = 100) and K1 = 50: y from 0 to 1 rad on
    both joints; at 10 s r - y is the reference model's own residual
    (1 + t) e^-t = 4.99e-4 to 5% on both joints, for both gains (the
    design keeps the fast loop's lag at 2 ms for both, so the thesis's
    fall of the error with K1 is not there)."""
    residual = 11.0 * math.exp(-10.0)
    for K1 in (100.0, 50.0):
        s = Scenario.for_plant("flex2", "dynamic")
        s.dynamic.K1 = [K1, K1]
        m = run(s).metrics
        assert m["stable"]
        np.testing.assert_allclose(m["final_error"], residual, rtol=0.05)
        assert max(abs(e) for e in m["tip_error"]) < 1e-3


def _flex1_dynamic(**changes):
    s = Scenario.for_plant("flex1", "dynamic")
    s.flex1.beam.payload_mass, s.flex1.beam.payload_inertia = 0.2, 0.002
    for key, value in changes.items():
        section, field = key.split("__")
        setattr(getattr(s, section), field, value)
    return run(s)


def test_dynamic_output_is_insensitive_to_a_20_percent_payload_error():
    exact = _flex1_dynamic()
    wrong = _flex1_dynamic(model_error__payload_mass_scale=1.2,
                           model_error__payload_inertia_scale=1.2)
    assert exact.metrics["stable"] and wrong.metrics["stable"]
    y0 = exact.signals["controlled_output"][1][0]
    y1 = wrong.signals["controlled_output"][1][0]
    k = min(y0.size, y1.size)
    assert np.max(np.abs(y1[:k] - y0[:k])) < 1e-4  # measured 1.6e-5


def test_rigid_design_is_unstable_on_flex1_flexible_design_is_not(cli,
                                                                  tmp_path):
    out = tmp_path / "rigid"
    res = cli("--plant", "flex1", "--ctrl", "rigid-dynamic", "--out",
              str(out), "--no-plots")
    assert res.returncode == 3, res.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["stable"] is False and m["diverged_at"] < 1.0
    assert (out / "log.npz").exists()
    res = cli("--plant", "flex1", "--ctrl", "dynamic", "--duration", "3",
              "--out", str(tmp_path / "flex"), "--no-plots")
    assert res.returncode == 0, res.stderr
    m = json.loads((tmp_path / "flex" / "metrics.json").read_text())
    assert m["stable"]

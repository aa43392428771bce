"""Localization (3.17-3.22) and dynamic (3.33-3.35) control of rigid2,
against first principles and thesis tables 3-7 to 3-12."""

import math

import numpy as np
import pytest

from drake_flex import DynamicController, RigidTwoLinkModel
from drake_flex.kinds.arm_kinds.rigid2 import INITIAL_CONDITIONS
from drake_flex.run import run
from drake_flex.scenario import RIGID_TARGET, Scenario

LOC_PAIRS = [(100, 200), (200, 400), (400, 800), (1000, 1000)]
TAU_D = 10.0


def reference_model_response(t, q0, r):
    """xdd + 2 xd + x = r (Td = xi = 1, b0 = 1; rdot = 0 after the step)
    from rest at q0: x = r + (q0 - r)(1 + t) e^{-t}."""
    q0, r = np.asarray(q0)[:, None], np.asarray(r)[:, None]
    return r + (q0 - r) * (1 + t) * np.exp(-t)


def loc_scenario(K, disturbance=0.0, ic="I") -> Scenario:
    s = Scenario(controller="loc")
    s.loc.K = list(K)
    s.disturbance.torque = [disturbance, 0.0]
    s.initial_condition.q = list(INITIAL_CONDITIONS[ic])
    return s


@pytest.mark.parametrize("K", LOC_PAIRS)
def test_localization_settles_in_about_3_s(K):
    m = run(loc_scenario(K)).metrics
    assert m["stable"]
    for ts in m["settling_time"]:
        assert 2.5 <= ts <= 3.5  # thesis tables 3-7 to 3-9: 3 s
    assert max(abs(e) for e in m["final_error"]) < 2e-4


def test_localization_disturbance_error_follows_the_gain():
    errors = []
    for K in LOC_PAIRS:
        s = loc_scenario(K, TAU_D)
        s.duration = 20.0  # the disturbed transient is slower: reach rest
        result = run(s)
        q_f = result.signals["state"][1][:2, -1]
        # At rest u = D K F = -tau_d, so r - q = -Td^2 K^-1 D(q)^-1 tau_d.
        D = RigidTwoLinkModel().mass_matrix(q_f)
        expected = -np.linalg.solve(D, [TAU_D, 0.0]) / np.asarray(K)
        np.testing.assert_allclose(result.metrics["final_error"], expected,
                                   atol=1e-5)
        errors.append(abs(result.metrics["final_error"][0]))
    assert errors == sorted(errors, reverse=True)  # falls as gain rises


@pytest.mark.parametrize("K1", [40, 80, 200])
def test_dynamic_follows_the_reference_model(K1):
    s = Scenario(controller="dynamic")
    s.dynamic.K1 = [K1, K1]
    result = run(s)
    t, x = result.signals["state"]
    model = reference_model_response(t, INITIAL_CONDITIONS["I"],
                                     RIGID_TARGET)
    after = t > 0.5  # after the fast transient (time scale mu/sqrt(K1))
    assert np.max(np.abs(x[:2, after] - model[:, after])) < 1e-3
    # the 10 s error is the reference model's own residual (table 3-10)
    residual = (math.pi / 2) * 11 * math.exp(-10)
    np.testing.assert_allclose(np.abs(result.metrics["final_error"]),
                               residual, atol=1e-4)


@pytest.mark.parametrize("acceleration", ["filter", "exact"])
def test_dynamic_is_insensitive_to_the_disturbance(acceleration):
    finals = []
    for tau_d in (0.0, TAU_D):
        s = Scenario(controller="dynamic")
        s.dynamic.acceleration = acceleration
        s.disturbance.torque = [tau_d, 0.0]
        result = run(s)
        assert result.metrics["stable"]
        finals.append(np.asarray(result.metrics["final_error"]))
    assert np.max(np.abs(finals[1] - finals[0])) < 1e-3
    # the disturbance is rejected: its torque appears at the actuator
    assert result.metrics["max_abs_torque"][0] > TAU_D


def test_dynamic_with_disturbance_follows_the_reference_model_after_kick():
    """A step disturbance at t = 0 kicks the arm during the fast transient;
    from then on the joints obey the reference model from the kicked state."""
    s = Scenario(controller="dynamic")
    s.dynamic.K1 = [80.0, 80.0]
    s.disturbance.torque = [TAU_D, 0.0]
    t, x = run(s).signals["state"]
    k = np.searchsorted(t, 0.2)
    r = np.asarray(RIGID_TARGET)
    # xdd + 2 xd + x = r from (x_k, xd_k) at t_k: e = (A + B s) e^{-s}
    e0, ed0 = x[:2, k] - r, x[2:, k]
    s_ = t[k:] - t[k]
    model = r[:, None] + (e0[:, None] + (ed0 + e0)[:, None] * s_) * np.exp(
        -s_)
    assert np.max(np.abs(x[:2, k:] - model)) < 1e-3


def test_dynamic_controller_rejects_an_unstable_fast_subsystem():
    model = RigidTwoLinkModel()
    # K0 = -I: eig(B K0) negative, refused as Remark 4.2 asks, before the
    # fast subsystem (4.38) is even formed
    with pytest.raises(ValueError, match="Remark 4.2"):
        DynamicController(K1=40, model=model, K0=-np.eye(2))
    c = DynamicController(K1=40, model=model)
    eig = c.fast_subsystem_eigenvalues(model.output_gain(np.zeros(2)))
    # K0 = B^-1 at the nominal point: each channel mu^2 s^2 + mu D1 s + K1
    np.testing.assert_allclose(eig.real, -math.sqrt(40) / 0.01, rtol=1e-6)


def test_dynamic_tracking_runs():
    s = Scenario(controller="dynamic", duration=8.0)
    s.reference.kind = "sine"
    s.initial_condition.q = [0.0, 0.0]
    m = run(s).metrics
    assert m["stable"]
    # reference model (2s + 1)/(s + 1)^2 at w = 1: |H - 1| = 0.5
    assert 0.3 < max(m["tracking_error_bound"]) < 0.7


def test_filter_choice_for_the_dynamic_controller():
    """The linearised channel (analysis.dynamic_channel_poles): the thesis's
    filter (mu = 0.2, d = 3) destabilises the dynamic loop; the default
    mu_f = mu / (2 sqrt(K1)), d = 1 keeps it stable for B K0 between 0.25
    and 3.5, with the slow poles near the reference model's -1."""
    from drake_flex.analysis import dynamic_channel_poles

    mu = 0.01
    for K1 in (40.0, 80.0, 200.0, 400.0):
        D1 = 2 * math.sqrt(K1)
        thesis = dynamic_channel_poles(mu, D1, K1, 0.2, 3.0)
        assert np.max(thesis.real) > 0
        for b in (0.25, 0.5, 1.0, 2.0, 3.5):
            poles = dynamic_channel_poles(mu, D1, K1, mu / (2 * math.sqrt(
                K1)), 1.0, b)
            assert np.max(poles.real) < -0.7


def test_mu_0_1_leaves_ten_times_the_reference_model_deviation():
    """Why mu = 0.01: the realisation residual e_F ~ 2 mu v'/sqrt(K1)
    scales with mu; at mu = 0.1, K1 = 40 the joints leave the reference
    model by about 1e-2 rad (the default stays under 1e-3)."""
    s = Scenario(controller="dynamic")
    s.dynamic.mu = 0.1
    t, x = run(s).signals["state"]
    model = reference_model_response(t, INITIAL_CONDITIONS["I"],
                                     RIGID_TARGET)
    after = t > 0.5
    deviation = np.max(np.abs(x[:2, after] - model[:, after]))
    assert 5e-3 < deviation < 2e-2

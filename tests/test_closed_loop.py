"""Closed loops on rigid2 against first principles and thesis tables 3-1
to 3-6 (design section 4)."""

import math

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.controllers import PidController
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput
import pytest

from drake_flex import (
    ComputedTorqueController,
    PdController,
    RigidTwoLinkModel,
    RigidTwoLinkParams,
    RigidTwoLinkPlant,
)
from drake_flex.kinds.arm_kinds.rigid2 import INITIAL_CONDITIONS
from drake_flex.run import run
from drake_flex.scenario import RIGID_TARGET, Scenario

PD_ROWS = [(25, 10), (100, 20), (400, 40), (900, 60)]
# Thesis table 3-1 (set I): |tau|max for each PD row (both joints).
PD_PEAK_SET_I = {25: 40, 100: 160, 400: 600, 900: 1500}
TAU_D = 10.0


def pd_scenario(kp, kd, ic, disturbance=0.0) -> Scenario:
    s = Scenario(controller="pd")
    s.pd.kp, s.pd.kd = [kp, kp], [kd, kd]
    s.initial_condition.q = list(INITIAL_CONDITIONS[ic])
    s.disturbance.torque = [disturbance, 0.0]
    return s


@pytest.mark.parametrize("ic", ["I", "II", "III"])
@pytest.mark.parametrize("kp,kd", PD_ROWS)
def test_pd_disturbance_error_is_tau_d_over_kp(kp, kd, ic):
    m = run(pd_scenario(kp, kd, ic, TAU_D)).metrics
    assert m["stable"]
    # Steady state: -kp (q1 - qd1) + tau_d = 0, so r - y = -tau_d / kp.
    assert m["final_error"][0] == pytest.approx(-TAU_D / kp, rel=1e-6)
    assert abs(m["final_error"][1]) < 1e-6


@pytest.mark.parametrize("kp,kd", PD_ROWS)
def test_pd_peak_torque_table_3_1(kp, kd):
    m = run(pd_scenario(kp, kd, "I")).metrics
    # The peak is the first sample: kp times the initial error pi/2 on both
    # joints; the thesis rounds it (40, 160, 600, 1500).
    e0 = np.abs(np.subtract(RIGID_TARGET, INITIAL_CONDITIONS["I"]))
    np.testing.assert_allclose(m["max_abs_torque"], kp * e0, rtol=1e-9)
    for peak in m["max_abs_torque"]:
        assert peak == pytest.approx(PD_PEAK_SET_I[kp], rel=0.10)
    assert max(abs(e) for e in m["final_error"]) < 1e-6
    assert m["settling_time"][0] < 3.0


@pytest.mark.parametrize("ic", ["I", "II", "III"])
@pytest.mark.parametrize("T", [0.125, 0.5, 1.0])
def test_computed_torque_disturbance_error(T, ic):
    lam, xi = 10.0 / T, 0.7
    s = Scenario(controller="ct")
    s.ct.kp, s.ct.kd = [lam**2] * 2, [2 * xi * lam] * 2
    s.reference.prefilter.enabled = True
    s.reference.prefilter.T = T
    s.initial_condition.q = list(INITIAL_CONDITIONS[ic])
    s.disturbance.torque = [TAU_D, 0.0]
    result = run(s)
    assert result.metrics["stable"]
    x_f = result.signals["state"][1][:, -1]
    ref_f = result.signals["reference"][1][:, -1]
    e, e_dot = x_f[:2] - ref_f[:2], x_f[2:] - ref_f[2:4]
    # The loop makes e'' + Kd e' + Kp e = D(q)^-1 tau_d (e = q - qd). Near
    # rest (e'' ~ 0; the slow T = 1 prefilter still moves a little, so the
    # Kd e' term stays) that is Kp e + Kd e' = D(q)^-1 tau_d.
    D = RigidTwoLinkModel().mass_matrix(x_f[:2])
    expected = np.linalg.solve(D, [TAU_D, 0.0])
    np.testing.assert_allclose(lam**2 * e + 2 * xi * lam * e_dot, expected,
                               rtol=1e-5)
    expected = expected / lam**2
    # ... and close to D(q_d)^-1 tau_d / Kp at the target.
    D_target = RigidTwoLinkModel().mass_matrix(np.array(RIGID_TARGET))
    target = np.linalg.solve(D_target, [TAU_D, 0.0]) / lam**2
    np.testing.assert_allclose(expected, target, rtol=0.25)


def test_computed_torque_linearizes_the_loop_exactly():
    """Without disturbance the joint error obeys e'' + Kd e' + Kp e = 0
    exactly: with qd = q0 at t = 0 (prefilter started at rest at q0) and
    zero initial velocity, the error stays at zero up to the integrator."""
    s = Scenario(controller="ct")
    s.reference.prefilter.enabled = True
    result = run(s)
    t, x = result.signals["state"]
    _, ref = result.signals["reference"]
    assert np.max(np.abs(x[:2] - ref[:2])) < 1e-3  # tracking the prefilter
    s.reference.prefilter.enabled = False  # now a raw step: e0 = pi/2
    t, x = run(s).signals["state"]
    e = np.asarray(RIGID_TARGET)[:, None] - x[:2]
    lam, xi = 20.0, 0.7
    wd = lam * math.sqrt(1 - xi**2)
    e_exact = (math.pi / 2) * np.exp(-xi * lam * t) * (
        np.cos(wd * t) + xi * lam / wd * np.sin(wd * t))
    # e0 = r - q0 = (-pi/2, +pi/2), both joints the same decay
    np.testing.assert_allclose(e, np.vstack([-e_exact, e_exact]), atol=1e-5)


def test_saturation_limits_the_torque():
    s = pd_scenario(400, 40, "I")
    s.saturation.enabled = True
    m = run(s).metrics
    np.testing.assert_allclose(m["max_abs_torque"], [50.0, 50.0])
    assert max(abs(e) for e in m["final_error"]) < 1e-4


def test_pd_gravity_compensation_removes_the_gravity_error():
    s = pd_scenario(100, 20, "I")
    s.rigid2.gravity = 9.81
    without = run(s).metrics["final_error"]
    s.pd.gravity_compensation = True
    with_g = run(s).metrics["final_error"]
    assert max(abs(e) for e in without) > 1e-2  # gravity sags the arm
    assert max(abs(e) for e in with_g) < 1e-6


def test_tracking_sine_reports_error_bound():
    s = Scenario(controller="ct")
    s.reference.kind = "sine"
    s.initial_condition.q = [0.0, 0.0]
    s.initial_condition.v = [1.0, 1.0]  # on the trajectory r = sin t
    m = run(s).metrics
    assert m["settling_time"] == [None, None]
    assert max(m["tracking_error_bound"]) < 1e-5


def test_divergence_is_detected_and_logs_are_kept():
    """Explicit Euler at a step far beyond its stability limit blows up."""
    s = pd_scenario(900, 60, "I")
    s.fast_path_integrator = "drake"
    s.simulator_config.integration_scheme = "explicit_euler"
    s.simulator_config.use_error_control = False
    s.simulator_config.max_step_size = 0.05
    s.log_period = 0.05  # publish events would otherwise cap the step
    result = run(s)
    m = result.metrics
    assert result.diverged and not m["stable"]
    assert 0.0 < m["diverged_at"] < s.duration
    assert "exceeds" in m["reason"] or "not finite" in m["reason"]
    t = result.signals["state"][0]
    assert t[-1] <= m["diverged_at"] + 1e-9 and t.size > 1


def test_blocks_work_with_drakes_pid_controller():
    """A user closes our plant with Drake's own PidController by port."""
    builder = DiagramBuilder()
    plant = builder.AddSystem(RigidTwoLinkPlant(RigidTwoLinkParams()))
    pid = builder.AddSystem(PidController(kp=[100.0, 100.0], ki=[1.0, 1.0],
                                          kd=[20.0, 20.0]))
    desired = builder.AddSystem(ConstantVectorSource([0.5, -0.5, 0.0, 0.0]))
    builder.Connect(plant.GetOutputPort("state"),
                    pid.get_input_port_estimated_state())
    builder.Connect(desired.get_output_port(),
                    pid.get_input_port_desired_state())
    builder.Connect(pid.get_output_port_control(),
                    plant.GetInputPort("actuation"))
    logger = LogVectorOutput(plant.GetOutputPort("tip_position"), builder)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(8.0)
    x = plant.GetMyContextFromRoot(simulator.get_context())
    q = x.get_continuous_state_vector().CopyToVector()[:2]
    np.testing.assert_allclose(q, [0.5, -0.5], atol=1e-3)
    tip = logger.FindLog(simulator.get_context()).data()[:, -1]
    np.testing.assert_allclose(tip, plant.model.forward_kinematics(q))


def test_our_controllers_plug_into_a_users_diagram():
    builder = DiagramBuilder()
    plant = builder.AddSystem(RigidTwoLinkPlant())
    ct = builder.AddSystem(ComputedTorqueController(plant.model, kp=100,
                                                    kd=20))
    ref = builder.AddSystem(ConstantVectorSource([0.3, 0.2, 0, 0, 0, 0]))
    builder.Connect(ref.get_output_port(), ct.GetInputPort("reference"))
    builder.Connect(plant.GetOutputPort("state"),
                    ct.GetInputPort("estimated_state"))
    builder.Connect(ct.GetOutputPort("actuation"),
                    plant.GetInputPort("actuation"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(5.0)
    ctx = plant.GetMyContextFromRoot(simulator.get_context())
    np.testing.assert_allclose(
        ctx.get_continuous_state_vector().CopyToVector()[:2], [0.3, 0.2],
        atol=1e-6)
    # the same controller converts to AutoDiffXd with the diagram
    assert diagram.ToAutoDiffXd() is not None


def test_pd_controller_rejects_bad_gains():
    with pytest.raises(ValueError, match="kp must be"):
        PdController(kp=[1.0, 2.0, 3.0], kd=1.0, num_joints=2)
    with pytest.raises(ValueError, match="kd must be finite and >= 0"):
        PdController(kp=1.0, kd=-1.0)

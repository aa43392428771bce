"""LQR and LQG as law kinds: the closed loop's poles are Drake's design's
on the linearisation, the regulator stabilises the nonlinear arms from
the thesis's initial conditions, and the Kalman filter's deflection
estimate stays within 3 standard deviations of the truth."""

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput
import pytest

from drake_flex.analysis.closed_loop import linearize_closed_loop
from drake_flex.analysis.study import scenario_for
from drake_flex.diagram import make_law, make_plant
from drake_flex.run import run
from drake_flex.scenario.overrides import set_value
from drake_flex.systems.blocks import StepReference


@pytest.mark.parametrize("plant", ["rigid2", "flex1", "flex2", "flexflex"])
def test_the_closed_loop_has_the_designs_poles(plant):
    scenario = scenario_for(plant, "lqr")
    linear, built = linearize_closed_loop(scenario, "final")
    found = np.sort_complex(np.linalg.eigvals(linear.A()))
    design = built.controller.regulator
    expected = np.sort_complex(design.closed_loop_poles)
    np.testing.assert_allclose(found, expected, rtol=1e-8, atol=1e-8)
    assert np.all(expected.real < 0)


@pytest.mark.parametrize("plant,ic", [
    ("rigid2", "I"), ("rigid2", "II"), ("rigid2", "III"),
    ("flex1", None), ("flex2", None), ("flexflex", None)])
def test_lqr_stabilises_the_nonlinear_arm(plant, ic):
    """From the thesis's initial conditions (rigid2's sets I-III to
    (-pi, pi/2); the flexible arms from rest at 0 to 1 rad)."""
    from drake_flex import kinds

    scenario = scenario_for(plant, "lqr")
    if ic is not None:
        scenario = set_value(scenario, "initial_condition.q",
                             kinds.plant(plant).initial_conditions[ic])
    result = run(scenario)
    m = result.metrics
    assert m["stable"] and all(m["settled"]), m
    assert np.max(np.abs(m["final_error"])) < 0.02 * np.max(np.abs(
        np.asarray(scenario.reference.target)))
    if plant != "rigid2":
        assert m["max_tip_deflection"] < 0.1  # within the model's range


def test_lqg_is_refused_on_a_rigid_arm():
    from drake_flex.scenario import load_scenario

    with pytest.raises(ValueError, match="lqg"):
        load_scenario(data="plant: rigid2\ncontroller: lqg")


def test_the_kalman_filter_keeps_the_deflection_within_3_sigma():
    """flex1 under LQG, a 0.3 rad step, 2 s: the estimated modal
    amplitudes stay within 3 sqrt(P_ii) of the true ones (P the filter's
    steady-state covariance) on at least 95% of the samples."""
    scenario = set_value(scenario_for("flex1", "lqg"), "reference.target",
                         [0.3])
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", make_plant(scenario))
    law = builder.AddNamedSystem("controller",
                                 make_law(scenario, plant).controller)
    reference = builder.AddSystem(StepReference([0.3]))
    builder.Connect(reference.get_output_port(),
                    law.GetInputPort("reference"))
    builder.Connect(plant.GetOutputPort("state"),
                    law.GetInputPort("estimated_state"))
    builder.Connect(law.GetOutputPort("actuation"),
                    plant.GetInputPort("actuation"))
    truth = LogVectorOutput(plant.GetOutputPort("state"), builder, 1e-3)
    estimate = LogVectorOutput(law.GetOutputPort("state_estimate"),
                               builder, 1e-3)
    measured = LogVectorOutput(law.GetOutputPort("measurement"), builder,
                               1e-3)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_target_accuracy(1e-6)
    simulator.AdvanceTo(2.0)
    root = simulator.get_context()
    x, xhat = truth.FindLog(root).data(), estimate.FindLog(root).data()
    model = plant.model
    modes = slice(model.n_u, model.n_q)
    sd = np.sqrt(np.diag(law.regulator.P))[modes]
    inside = np.abs(xhat[modes] - x[modes]) <= 3.0 * sd[:, None]
    assert np.all(inside.mean(axis=1) >= 0.95), inside.mean(axis=1)
    # the sensors are noisy: the encoder reads the hub within its noise
    y = measured.FindLog(root).data()
    noise = y[0] - x[0]
    assert 0.5e-4 < np.std(noise) < 2e-4  # encoder_std = 1e-4 rad


def test_lqg_reads_a_strain_gauge_on_each_flexible_link():
    """flexflex: the joints, then one gauge per link reading (h/2) w''(0)
    of that link alone (w''(0) = 2 w(eps) / eps^2 of the clamped shape);
    the noise-free loop on its estimate settles both joints in 8 s, the
    links within 10% of their length."""
    from drake_flex.systems.controllers.lqg import sensor_matrix

    scenario = set_value(set_value(scenario_for("flexflex", "lqg"),
                                   "lqg.sensor_noise", False),
                         "duration", 8.0)
    model = make_plant(scenario).model
    C = sensor_matrix(model)
    n, nq = model.n_u, model.n_q
    assert C.shape == (n + 2, 2 * nq)
    eps = 1e-4
    for row, ((_, link, cols), beam) in enumerate(
            zip(model.flexible_links, model.link_beams(), strict=True),
            start=n):
        reads = np.flatnonzero(C[row])
        assert set(reads) <= set(range(n + cols.start, n + cols.stop))
        w_eps = link.shapes.phi(np.array([eps / link.length]))[:, 0]
        np.testing.assert_allclose(
            C[row, n + cols.start:n + cols.stop],
            0.5 * beam.thickness * 2.0 * w_eps / eps**2, rtol=1e-3)
    m = run(scenario).metrics
    assert m["fast_path"] and m["stable"] and all(m["settled"]), m
    assert m["max_tip_deflection"] < 0.1

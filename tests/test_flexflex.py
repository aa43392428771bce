"""The two-flexible-link arm (``flexflex``, De Luca and Siciliano's):
its plant integrates the planar chain, Drake's segment chain converges to
its frequencies, its default modes and alpha* follow from convergence and
its zero dynamics, and PD, computed torque and the dynamic controller run
on it, the last realising its reference model."""

import numpy as np
from pydrake.systems.analysis import (
    ApplySimulatorConfig,
    Simulator,
    SimulatorConfig,
)
import pytest
from segment_chain import free_frequencies, segment_chain_flexflex
from test_dynamic_design import assert_realises_reference_model

from drake_flex.analysis import closed_loop_poles, reference_model_deviation
from drake_flex.diagram import build_diagram
from drake_flex.models.chains import deluca_siciliano
from drake_flex.models.flexflex import TwoFlexibleLinkModel
from drake_flex.models.params import TwoFlexibleParams
from drake_flex.models.zero_dynamics import (
    alpha_star,
    is_minimum_phase,
    natural_frequencies,
)
from drake_flex.run import run
from drake_flex.scenario import Scenario, load_scenario
from drake_flex.scenario.catalog import scenario_dir
from drake_flex.systems.controllers.design import gain_growth_warning
from drake_flex.systems.linear import modes
from drake_flex.systems.plants import TwoFlexibleLinkPlant


def _free(model) -> np.ndarray:
    f = natural_frequencies(model)
    return f[f > 0.0]


def test_the_plant_integrates_de_luca_and_sicilianos_chain():
    """The plant's derivatives are the chain's forward dynamics."""
    plant = TwoFlexibleLinkPlant(n_modes=2)
    chain = deluca_siciliano(2)
    rng = np.random.default_rng(3)
    x = np.concatenate([rng.normal(size=2), 0.02 * rng.normal(size=4),
                        rng.normal(size=6)])
    tau = rng.normal(size=2)
    context = plant.CreateDefaultContext()
    context.SetContinuousState(x)
    plant.get_input_port(0).FixValue(context, tau)
    xdot = plant.EvalTimeDerivatives(context).CopyToVector()
    np.testing.assert_allclose(
        xdot[6:], chain.forward_dynamics(x[:6], x[6:], tau), rtol=1e-10,
        atol=1e-10 * np.max(np.abs(xdot)))


@pytest.mark.parametrize("n_modes", [2, 3])
def test_the_compiled_loop_is_the_python_systems(n_modes):
    """Computed torque, 0.5 s at accuracy 1e-8: the compiled loop (the
    symbolic Schur and LDL^T solves, traced with shared values) gives the
    Python systems' (float) trajectory to 1e-6 of its largest state."""
    runs = []
    for fast in (True, False):
        s = load_scenario(scenario_dir() / "flexflex_ct.yaml")
        s.duration, s.fast_path, s.n_modes = 0.5, fast, n_modes
        s.simulator_config.accuracy = 1e-8
        runs.append(run(s))
    assert runs[0].metrics["fast_path"] and not runs[1].metrics["fast_path"]
    (t, x), (t2, x2) = (r.signals["state"] for r in runs)
    np.testing.assert_allclose(t, t2)
    np.testing.assert_allclose(x, x2, rtol=0.0,
                               atol=1e-6 * max(1.0, np.max(np.abs(x2))))


def test_the_segment_chain_converges_to_our_frequencies():
    """Drake's MultibodyPlant with each link as N bars: the first two
    frequencies per link (the whole arm's first four) within 1% of ours
    (10 modes per link) at N = 40; they converge as 1/N (the bars' tip
    angle lags the slope by half a segment, and a 0.1 kg m^2 hub sits at
    link 1's tip), and the 1/N extrapolation from N = 80 and 160 agrees
    with ours to 2e-4."""
    ours = _free(TwoFlexibleLinkModel(n_modes=10))[:4]
    f40 = free_frequencies(segment_chain_flexflex(TwoFlexibleParams(),
                                                  40))[:4]
    assert np.max(np.abs(f40 / ours - 1.0)) < 0.01, f40 / ours - 1.0
    f80, f160 = (free_frequencies(segment_chain_flexflex(
        TwoFlexibleParams(), n))[:4] for n in (80, 160))
    np.testing.assert_allclose(2.0 * f160 - f80, ours, rtol=2e-4)


def test_two_modes_per_link_resolve_the_arms_first_two_frequencies():
    """The default (2 modes per link): the whole arm's first two
    frequencies within 1% of the converged model's; one mode is not
    (4.6% high on the first)."""
    converged = _free(TwoFlexibleLinkModel(n_modes=10))[:2]
    two = _free(TwoFlexibleLinkModel(n_modes=2))[:2]
    one = _free(TwoFlexibleLinkModel(n_modes=1))[:2]
    np.testing.assert_allclose(two, converged, rtol=0.01)
    assert np.max(np.abs(one / converged - 1.0)) > 0.01
    assert Scenario.for_plant("flexflex", "pd").n_modes == 2


def test_alpha_star_per_link_and_together():
    """alpha* of the undamped zero dynamics: 0.696 on link 1 and 0.739 on
    link 2 with the other link's output at its joint (alpha = 0), 0.454
    with both weights moved together, converged in the modes; the default
    alpha = 0.4 on both is minimum phase, 0.5 on both is not."""
    zero = TwoFlexibleLinkModel(TwoFlexibleParams(alpha=[0.0, 0.0]))
    assert alpha_star(zero, damped=False, link=0) == pytest.approx(
        0.696, abs=2e-3)
    assert alpha_star(zero, damped=False, link=1) == pytest.approx(
        0.739, abs=2e-3)
    together = [alpha_star(TwoFlexibleLinkModel(n_modes=n), damped=False,
                           link=None) for n in (2, 3, 5)]
    np.testing.assert_allclose(together, 0.454, atol=1e-3)
    model = TwoFlexibleLinkModel()
    assert list(model.alpha) == [0.4, 0.4]
    assert is_minimum_phase(model, 0.4, damped=False, link=None)
    assert not is_minimum_phase(model, 0.5, damped=False, link=None)


def test_the_analysis_reports_alpha_star_the_zeros_way_and_per_link():
    """The analysis's alpha* from the transmission zeros (both links'
    alpha together, the damped linearisation) is the damped zero
    dynamics' alpha* with both moved together, and each link's own alpha*
    (the other at 0.4) is reported beside it."""
    from drake_flex.analysis.study import _plant, per_link_alpha_star
    from drake_flex.systems.linear import alpha_star_from_zeros

    plant = _plant("flexflex")
    model = plant.model
    together = alpha_star(model, damped=True, link=None)
    assert alpha_star_from_zeros(plant) == pytest.approx(together, abs=1e-3)
    per_link = per_link_alpha_star(model)
    assert set(per_link) == {"1", "2"}
    for j, value in per_link.items():
        assert value == alpha_star(model, damped=True, link=int(j) - 1)
        assert not is_minimum_phase(model, value + 0.01, damped=True,
                                    link=int(j) - 1)
    assert per_link_alpha_star(_plant("flex2").model) == {}


@pytest.mark.parametrize("name", ["flexflex_pd", "flexflex_ct"])
def test_the_shipped_joint_and_computed_torque_runs(name):
    """The shipped scenarios, 4 s: stable, the tips within the
    small-deflection range, computed torque's outputs on the prefiltered
    reference (its error dynamics' job) to 1e-2 rad."""
    s = load_scenario(scenario_dir() / f"{name}.yaml")
    s.duration = 4.0
    result = run(s)
    m = result.metrics
    assert m["stable"], m.get("reason")
    assert m["max_tip_deflection"] < 0.1
    if name == "flexflex_ct":
        t, y = result.signals["controlled_output"]
        tr, r = result.signals["reference"]
        assert np.max(np.abs(np.interp(t, tr, r[0]) - y[0])) < 1e-2


@pytest.mark.parametrize("n_modes,payload,K1", [
    (1, 0.1, 40.0), (2, 0.1, 40.0), (3, 0.1, 40.0), (2, 0.0, 40.0),
    (2, 0.1, 100.0)])
def test_dynamic_slow_poles_are_the_reference_models(n_modes, payload, K1):
    """The design rule on flexflex: Drake's linearisation about the
    final equilibrium is stable and its slow poles have the reference
    model's polynomial to 5%."""
    s = Scenario.for_plant("flexflex", "dynamic")
    s.n_modes, s.dynamic.K1 = n_modes, [K1, K1]
    s.plant_params().beam2.payload_mass = payload
    poles = closed_loop_poles(s)
    assert poles.stable, poles.poles[np.argmax(poles.poles.real)]
    assert poles.slow_polynomial_error() < 0.05


def test_dynamic_realises_its_reference_model():
    """7 s with the exact acceleration: within 1e-3 rad of the reference
    model after 0.5 s, its settling time to 10%; the rule's filter over
    the first 1.5 s gives the same outputs to 1e-4 rad."""
    s = load_scenario(scenario_dir() / "flexflex_dynamic.yaml")
    s.duration, s.dynamic.acceleration = 7.0, "exact"
    exact = run(s)
    assert_realises_reference_model(exact)
    s = load_scenario(scenario_dir() / "flexflex_dynamic.yaml")
    s.duration, s.dynamic.acceleration = 1.5, "filter"
    filtered = run(s)
    assert filtered.metrics["stable"]
    assert any("follows the refinement" in w
               for w in filtered.metrics["warnings"])
    t, y = filtered.signals["controlled_output"]
    te, ye = exact.signals["controlled_output"]
    k = t.size
    np.testing.assert_allclose(te[:k], t)
    assert np.max(np.abs(y[:2] - ye[:2, :k])) < 1e-4
    assert max(reference_model_deviation(filtered)) < 1e-3


@pytest.mark.parametrize("plant", ["flex1", "flex2", "flexflex"])
def test_the_design_says_when_its_refined_model_has_not_converged(plant):
    """The output's high-frequency gain eig(B K0) on 6 and 12 modes per
    link: flex1 and flex2 converge (no warning); on flexflex it grows
    about tenfold, and the design says its filter follows the
    refinement."""
    s = Scenario.for_plant(plant, "dynamic")
    built = build_diagram(s)
    c = built.controller
    warning = gain_growth_warning(c.design, built.plant.model, c.nominal_q)
    if plant == "flexflex":
        assert warning and "follows the refinement" in warning
        assert c.design.lam_refined[-1] > 5.0 * c.design.lam[-1]
    else:
        assert warning is None


def test_the_analysis_reads_both_links():
    """analysis.linear.modes on flexflex: the hub-free frequencies are
    natural_frequencies', and each shape spans both links (xi on [0, 2],
    link 1 clamped at its root, both links deflected in the first
    mode)."""
    model = TwoFlexibleLinkModel()
    m = modes(model)
    np.testing.assert_allclose(m.free, _free(model), rtol=1e-9)
    assert m.xi[0] == 0.0 and m.xi[-1] == 2.0
    first = m.free_shapes[0]
    half = first.size // 2
    assert first[0] == 0.0
    assert np.max(np.abs(first[:half])) > 0.05
    assert np.max(np.abs(first[half:])) > 0.05


def test_a_payload_change_keeps_the_mode_basis():
    """with_payload (a payload change mid-run): the same shapes on both
    links and the same E2, so the state keeps its meaning; a heavier
    payload lowers every hub-free frequency."""
    model = TwoFlexibleLinkModel()
    heavy = model.with_payload(0.3, 0.001)
    for a, b in zip(model.chain.modal, heavy.chain.modal, strict=True):
        assert a.shapes is b.shapes
    np.testing.assert_array_equal(heavy.E2, model.E2)
    assert heavy.payload == (0.3, 0.001)
    assert np.all(_free(heavy)[:4] < _free(model)[:4])


def _pulse_response(system, port, tip, tau, t_on=0.3, t_end=1.0,
                    dt=0.01) -> np.ndarray:
    """The tip's path [m] while ``tau`` acts on the joints for t_on s,
    then while the undamped arm swings freely."""
    simulator = Simulator(system)
    ApplySimulatorConfig(SimulatorConfig(
        integration_scheme="runge_kutta5", accuracy=1e-6,
        max_step_size=1e-2), simulator)
    context = simulator.get_mutable_context()
    port.FixValue(context, tau)
    path = []
    for t in np.arange(0.0, t_end + dt / 2, dt):
        if t >= t_on:
            port.FixValue(context, [0.0, 0.0])
        simulator.AdvanceTo(t)
        path.append(tip(context))
    return np.array(path)


def test_a_torque_pulse_moves_the_tip_as_the_segment_chain_does():
    """0.1 and 0.03 N m on the joints for 0.3 s, then 0.7 s of free swing
    (undamped, 3 modes per link): the tip's path stays within 2% of its
    travel (about 37 mm) of Drake's 10-bar-per-link chain's (0.84%
    measured)."""
    params = TwoFlexibleParams()
    params.beam1.damping_ratios = params.beam2.damping_ratios = [0.0]
    tau = [0.1, 0.03]
    ours = TwoFlexibleLinkPlant(params, 3)
    n_q = ours.model.n_q
    a = _pulse_response(
        ours, ours.get_input_port(0), lambda c: ours.model.forward_kinematics(
            c.get_continuous_state_vector().CopyToVector()[:n_q]), tau)
    chain = segment_chain_flexflex(params, 10)
    end = chain.GetFrameByName("end9")
    b = _pulse_response(
        chain, chain.get_actuation_input_port(),
        lambda c: chain.CalcPointsPositions(
            c, end, [0.0, 0.0, 0.0], chain.world_frame()).ravel()[:2], tau)
    travel = np.max(np.linalg.norm(a - a[0], axis=1))
    assert travel > 0.02
    assert np.max(np.linalg.norm(a - b, axis=1)) < 0.02 * travel

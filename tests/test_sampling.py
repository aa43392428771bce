"""The laws as digital controllers: the sampled loop's one-period map
simulated by Drake's Simulator (plant continuous, law discrete) against
the exact zero-order-hold discretisation of the linearised continuous
design (independent: scipy's matrix exponential on the linear plant); the
continuous limit by extrapolation in the period; and the design rule at a
period (its margins, and its runs on a lightly damped beam)."""


import math

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, Demultiplexer
import pytest

from drake_flex.analysis.closed_loop import (
    reference_model_deviation,
    reference_model_response,
)
from drake_flex.diagram import build_diagram
from drake_flex.run import run
from drake_flex.scenario import load_scenario
from drake_flex.systems.controllers import (
    ComputedTorqueController,
    DynamicController,
)
from drake_flex.systems.controllers import design_sampled as ds
from drake_flex.systems.controllers.design_loop import refined
from drake_flex.systems.filters import DifferentiatingFilter
from drake_flex.systems.plants import (
    RigidFlexibleTwoLinkPlant,
    RigidTwoLinkPlant,
)
from drake_flex.systems.sampling import check_sampling


def loop(plant, law, reference):
    builder = DiagramBuilder()
    builder.AddSystem(plant)
    builder.AddSystem(law)
    source = builder.AddSystem(ConstantVectorSource(reference))
    name = ("controlled_output" if law.HasInputPort("controlled_output")
            else "estimated_state")
    builder.Connect(plant.GetOutputPort(name if name == "controlled_output"
                                        else "state"),
                    law.GetInputPort(name))
    builder.Connect(source.get_output_port(), law.GetInputPort("reference"))
    builder.Connect(law.GetOutputPort("actuation"), plant.get_input_port(0))
    return builder.Build()


def one_period_map(diagram, plant, law, z, h, accuracy=1e-13):
    """z = [plant state, law state, (the torque queued for the next
    period)] just before a sample -> the same one period later."""
    sim = Simulator(diagram)
    sim.get_mutable_integrator().set_target_accuracy(accuracy)
    context = sim.get_mutable_context()
    nx = plant.num_continuous_states()
    plant.GetMyMutableContextFromRoot(context).SetContinuousState(z[:nx])
    law_context = law.GetMyMutableContextFromRoot(context)
    nc = law_context.get_discrete_state(0).size()
    law_context.SetDiscreteState(0, z[nx:nx + nc])
    if law.delay_periods:
        n = law.GetOutputPort("actuation").size()
        law_context.SetDiscreteState(1, np.concatenate(
            [np.zeros(n), z[nx + nc:]]))
    sim.Initialize()
    sim.AdvanceTo(h)  # the sample at 0, not yet the one at h
    out = [plant.GetMyContextFromRoot(context).get_continuous_state_vector()
           .CopyToVector(), law_context.get_discrete_state(0).CopyToVector()]
    if law.delay_periods:
        out.append(law_context.get_discrete_state(1).CopyToVector()[n:])
    return np.concatenate(out)


def jacobian(f, z0, eps=1e-5):
    cols = [(f(z0 + eps * e) - f(z0 - eps * e)) / (2 * eps)
            for e in np.eye(z0.size)]
    return np.array(cols).T


def sorted_poles(M):
    p = np.linalg.eigvals(M)
    return p[np.lexsort((p.imag, p.real))]


@pytest.mark.parametrize("delay", [0, 1])
def test_sampled_rigid2_poles_are_the_discretised_design(delay):
    h = 2e-3
    plant = RigidTwoLinkPlant()
    law = DynamicController(K1=40.0, model=plant.model, acceleration="none",
                            mu=0.05, sample_period=h, delay_periods=delay)
    diagram = loop(plant, law, np.zeros(6))
    z0 = np.zeros(4 + 4 + (2 if delay else 0))
    simulated = jacobian(
        lambda z: one_period_map(diagram, plant, law, z, h), z0)
    ours = ds.sampled_loop(law.design, plant.model, h, delay)
    np.testing.assert_allclose(sorted_poles(simulated),
                               sorted_poles(ours.M), atol=1e-6)
    assert ours.spectral_radius() < 1.0


def test_the_rules_report_on_flex2_agrees_with_drakes_sampled_loop():
    """The ideal-torque flex2 at 1 kHz: no mu gives the margins on the
    refined beam at the damping floor, and the rule says so in one line.
    Drake's simulated sampled loop agrees with the rule's: at the
    continuous rule's mu it is unstable, and at the mu the rule keeps its
    poles are the rule's to 1e-6."""
    h = 1e-3
    plant = RigidFlexibleTwoLinkPlant(n_modes=1)
    law = DynamicController(K1=[100.0, 100.0], model=plant.model,
                            acceleration="none", sample_period=h)
    report = law.design.sampled
    assert not report.realised
    assert "\n" not in report.report and "0.001 s" in report.report
    assert min(report.margins.phase_deg) < ds.PHASE_MARGIN_DEG
    fast = DynamicController(K1=[100.0, 100.0], model=plant.model,
                             acceleration="none", sample_period=h,
                             mu=DynamicController(
                                 K1=[100.0, 100.0], model=plant.model,
                                 acceleration="none").mu)
    other = RigidFlexibleTwoLinkPlant(n_modes=1)
    fast_loop = loop(other, fast, np.zeros(6))
    z0 = np.zeros(other.num_continuous_states() + 4)
    unstable = jacobian(lambda z: one_period_map(
        fast_loop, other, fast, z, h), z0)
    assert np.max(np.abs(np.linalg.eigvals(unstable))) > 1.0
    assert ds.sampled_loop(fast.design, plant.model, h).spectral_radius() \
        > 1.0
    diagram = loop(RigidFlexibleTwoLinkPlant(n_modes=1), law, np.zeros(6))
    kept = diagram.GetSystems()[0]
    simulated = jacobian(
        lambda z: one_period_map(diagram, kept, law, z, h), z0)
    ours = ds.sampled_loop(law.design, plant.model, h, 0)
    np.testing.assert_allclose(sorted_poles(simulated),
                               sorted_poles(ours.M), atol=1e-6)


def sampled_ct_output(h):
    plant = RigidTwoLinkPlant()
    law = ComputedTorqueController(plant.model, kp=100.0, kd=20.0,
                                   sample_period=h)
    diagram = loop(plant, law, np.array([0.5, -0.3, 0, 0, 0, 0]))
    sim = Simulator(diagram)
    sim.get_mutable_integrator().set_target_accuracy(1e-12)
    sim.AdvanceTo(0.2)
    return plant.GetMyContextFromRoot(sim.get_context()) \
        .get_continuous_state_vector().CopyToVector()


def test_the_continuous_limit_is_todays_run():
    """The zero-order hold's error is first order in h: Richardson's
    extrapolation of h and h / 2 to h = 0 is the continuous law's run."""
    continuous = sampled_ct_output(None)
    h = 2e-4
    limit = 2.0 * sampled_ct_output(h / 2) - sampled_ct_output(h)
    assert np.max(np.abs(sampled_ct_output(h) - continuous)) > 1e-5
    np.testing.assert_allclose(limit, continuous, atol=1e-6)


def test_sampling_arguments_are_checked():
    for period, delay in ((0.0, 0), (float("nan"), 0), (1e-3, -1),
                          (1e-3, 0.5), (None, 1)):
        with pytest.raises(ValueError, match="sample_period|delay_periods"):
            check_sampling("law", period, delay)
    scenario = load_scenario(None)
    scenario.control.sample_period = -1.0
    with pytest.raises(ValueError, match="control.sample_period"):
        scenario.validate()


@pytest.fixture(scope="module", params=[1000.0, 500.0])
def lab_rate_run(request):
    """flex1 + dynamic designed by the rule at the period (a computation
    delay of one period), run on the beam refined to 8 modes at 0.5%
    damping, to 0.7 s past the reference model's settling time (its
    response and settling time returned). 12 modes and 8 s give the same
    settling time and deviations to 3e-4 of them, in twice the time."""
    rate = request.param
    scenario = load_scenario(data=f"""
plant: flex1
controller: dynamic
n_modes: 8
flex1: {{beam: {{damping_ratios: [0.005]}}}}
model_error: {{n_modes: 2}}
control: {{sample_period: {1.0 / rate}, delay_periods: 1}}
duration: {reference_settling_time(1.0) + 0.7}
""")
    result = run(scenario)
    return result, reference_settling_time(1.0)


def assert_designed_and_settled(result, t_s_target: float) -> dict:
    """The rule's design at the period realised with its margins, the run
    stable and settled within 10% of the target's time; the design."""
    design = result.metrics["sampled_design"]
    assert design["realised"] and result.metrics["stable"]
    assert min(design["gain_margin_db"]) >= ds.GAIN_MARGIN_DB
    assert min(design["phase_margin_deg"]) >= ds.PHASE_MARGIN_DEG
    assert result.metrics["settling_time"][0] <= 1.1 * t_s_target
    return design


def reference_settling_time(Td: float) -> float:
    """The 2% settling time of the reference model's unit step (Drake's
    simulation of it, sampled every 1 ms)."""
    t = np.arange(0.0, 12.0 * Td, 1e-3)
    r = np.ones_like(t)
    target = reference_model_response(t, r, 0 * r, 0.0, 0.0, Td=Td)
    return float(t[np.flatnonzero(np.abs(target - 1.0) > 0.02)[-1] + 1])


def test_flex1_integrated_at_lab_rates_keeps_its_margins_and_its_lag(
        lab_rate_run):
    """The law integrated once, designed at the period: margins met on
    the refined beam and settled within 10% of the reference model's
    time. It does not follow the reference model within 1e-3 rad: its
    slower fast loop lags (1.6e-3 rad at 1 kHz, 2.6e-3 at 500 Hz), as the
    rule's deviation (its sampled loop's linear step response,
    fast_lag.loop_deviation) says, within 20% of the run, and its report
    names the Td it would follow (next test).
    One test per run: a module fixture is built once per worker."""
    result, t_s_target = lab_rate_run
    design = assert_designed_and_settled(result, t_s_target)
    estimate = design["settled_deviation"]
    measured = max(reference_model_deviation(result, after=t_s_target))
    assert 1e-3 < measured
    assert 0.8 * estimate <= measured <= 1.02 * estimate
    assert "Td >=" in " ".join(result.metrics["warnings"])


def test_flex1_at_1khz_follows_the_slowest_reference_model_it_names():
    """The rule's fastest Td at 1 kHz (one period of delay), rounded up to
    0.1 s: followed within 1e-3 rad after settling and settling within
    10% of the reference model (on the law's 2 modes at 0.5% damping; the
    refined beam's runs are the lab-rate tests')."""
    text = ("plant: flex1\ncontroller: dynamic\n"
            "control: {sample_period: 0.001, delay_periods: 1}\n")
    law = build_diagram(load_scenario(data=text)).controller
    Td = math.ceil(10.0 * law.design.sampled.fastest_Td) / 10.0
    assert Td > 1.0  # the default Td = 1 s is out of reach at 1 kHz
    t_s_target = Td * reference_settling_time(1.0)
    result = run(load_scenario(data=text + f"""dynamic: {{Td: {Td}}}
flex1: {{beam: {{damping_ratios: [0.005]}}}}
duration: {t_s_target + 1.5}
"""))
    assert result.metrics["sampled_design"]["realised"]
    assert result.metrics["settling_time"][0] <= 1.1 * t_s_target
    deviation = reference_model_deviation(result, after=t_s_target)
    assert max(deviation) < 1e-3


def test_the_damping_floor_is_the_scenarios():
    """design.damping_floor reaches the rule at a period: the margins it
    reports are those of the refined beam at that floor, and a floor out
    of [0, 1) is refused in one line."""
    text = ("plant: flex1\ncontroller: dynamic\n"
            "control: {sample_period: 0.001, delay_periods: 1}\n")
    designs = {}
    for floor in (0.005, 0.02):
        scenario = load_scenario(data=text + f"design: {{damping_floor: "
                                 f"{floor}}}\n")
        law = build_diagram(scenario).controller
        designs[floor] = law.design.sampled
        assert designs[floor].damping_floor == floor
        fine = ds.with_damping(refined(law.model), floor)
        again = ds.margins(ds.sampled_loop(law.design, fine, 1e-3, 1))
        np.testing.assert_allclose(again.phase_deg,
                                   designs[floor].margins.phase_deg)
    assert not np.allclose(designs[0.005].margins.gain_db,
                           designs[0.02].margins.gain_db)
    with pytest.raises(ValueError, match=r"design.damping_floor .*\[0, 1\)"):
        load_scenario(data=text + "design: {damping_floor: -0.1}\n")


def filter_loop(plant, law, filt):
    """plant -> [law reading y, ydot and the filter's yddot_hat]."""
    builder = DiagramBuilder()
    for system in (plant, law, filt):
        builder.AddSystem(system)
    source = builder.AddSystem(ConstantVectorSource(np.zeros(3 * law.n)))
    split = builder.AddSystem(Demultiplexer([law.n, law.n]))
    y = plant.GetOutputPort("controlled_output")
    builder.Connect(y, law.GetInputPort("controlled_output"))
    builder.Connect(y, split.get_input_port())
    builder.Connect(split.get_output_port(0), filt.GetInputPort("y"))
    builder.Connect(filt.GetOutputPort("yddot_hat"), law.GetInputPort("yddot"))
    builder.Connect(source.get_output_port(), law.GetInputPort("reference"))
    builder.Connect(law.GetOutputPort("actuation"), plant.get_input_port(0))
    return builder.Build()


def filter_period_map(diagram, plant, law, filt, z, h):
    """As one_period_map, with the filter's state after the law's."""
    sim = Simulator(diagram)
    sim.get_mutable_integrator().set_target_accuracy(1e-13)
    context = sim.get_mutable_context()
    nx, n = plant.num_continuous_states(), law.n
    plant.GetMyMutableContextFromRoot(context).SetContinuousState(z[:nx])
    law_context = law.GetMyMutableContextFromRoot(context)
    law_context.SetDiscreteState(0, z[nx:nx + 2 * n])
    filt_context = filt.GetMyMutableContextFromRoot(context)
    filt_context.SetDiscreteState(0, z[nx + 2 * n:nx + 4 * n])
    if law.delay_periods:
        law_context.SetDiscreteState(1, np.concatenate(
            [np.zeros(n), z[nx + 4 * n:]]))
    sim.Initialize()
    sim.AdvanceTo(h)
    out = [plant.GetMyContextFromRoot(context).get_continuous_state_vector()
           .CopyToVector(), law_context.get_discrete_state(0).CopyToVector(),
           filt_context.get_discrete_state(0).CopyToVector()]
    if law.delay_periods:
        out.append(law_context.get_discrete_state(1).CopyToVector()[n:])
    return np.concatenate(out)


@pytest.mark.parametrize("arm", ["rigid2", "flex2"])
@pytest.mark.parametrize("delay", [0, 1])
def test_the_sampled_law_with_its_filter_is_drakes_loop(arm, delay):
    """The law (3.33) on [v, v'] reading the sampled differentiating
    filter's yddot_hat: the rule's one-period map (design_sampled,
    acceleration filter) has the poles of Drake's simulated loop."""
    h = 2e-3
    plant = (RigidTwoLinkPlant() if arm == "rigid2"
             else RigidFlexibleTwoLinkPlant(n_modes=1))
    law = DynamicController(
        K1=40.0 if arm == "rigid2" else [100.0, 100.0], model=plant.model,
        acceleration="filter", mu=0.05, filter_mu=0.01, sample_period=h,
        delay_periods=delay)
    filt = DifferentiatingFilter(law.n, law.design.filter_mu,
                                 law.design.filter_d, h)
    diagram = filter_loop(plant, law, filt)
    z0 = np.zeros(plant.num_continuous_states() + 8 + (2 if delay else 0))
    simulated = jacobian(
        lambda z: filter_period_map(diagram, plant, law, filt, z, h), z0)
    ours = ds.sampled_loop(law.design, plant.model, h, delay,
                           acceleration="filter")
    np.testing.assert_allclose(sorted_poles(simulated),
                               sorted_poles(ours.M), atol=1e-6)


def test_the_rule_at_a_period_designs_the_filter_too():
    """acceleration filter at 1 kHz (one period of delay): flex1 gets a
    mu and a filter that keep the margins on the refined, lightly damped
    beam; the thesis's flex2 gets none, and the report says so in one
    line naming the filter."""
    text = ("controller: dynamic\ndynamic: {acceleration: filter}\n"
            "control: {sample_period: 0.001, delay_periods: 1}\n")
    law = build_diagram(load_scenario(data="plant: flex1\n" + text)) \
        .controller
    found = law.design.sampled
    assert found.realised and found.margins.meets(ds.GAIN_MARGIN_DB,
                                                  ds.PHASE_MARGIN_DEG)
    fine = ds.with_damping(refined(law.model), ds.DAMPING_FLOOR)
    again = ds.sampled_loop(law.design, fine, 1e-3, 1,
                            acceleration="filter")
    assert again.spectral_radius() < 1.0
    assert np.isfinite(law.design.filter_mu) and law.design.filter_mu > 0
    flex2 = build_diagram(load_scenario(data="plant: flex2\n" + text)) \
        .controller.design.sampled
    assert not flex2.realised
    assert "differentiating filter" in flex2.report
    assert "\n" not in flex2.report


def test_the_sampled_filters_acceleration_is_unbiased():
    """y = a t^2 / 2 into the filter sampled at 1 ms (mu = 0.02: mu^2 is
    0.4 h): once its transient has passed, yddot_hat at the samples is a
    to 0.1% (the mean of yhat'' over each period; 2e-4 measured), where
    reading (3.24) at the sample would be off by about ydot h / (2 mu^2),
    here 1.25 ydot, more than a itself."""
    from pydrake.systems.primitives import TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    h, a = 1e-3, 0.7
    builder = DiagramBuilder()
    t = np.linspace(0.0, 2.0, 201)
    source = builder.AddSystem(TrajectorySource(
        PiecewisePolynomial.CubicHermite(  # exact for a quadratic
            t, (0.5 * a * t**2)[None, :], (a * t)[None, :])))
    filt = builder.AddSystem(DifferentiatingFilter(1, 0.02, 1.0, h))
    builder.Connect(source.get_output_port(), filt.GetInputPort("y"))
    sim = Simulator(builder.Build())
    context = sim.get_mutable_context()
    values = []
    for k in range(1, 1501):
        sim.AdvanceTo(k * h)
        if k * h >= 1.0:
            values.append(filt.GetOutputPort("yddot_hat").Eval(
                filt.GetMyContextFromRoot(context))[0])
    np.testing.assert_allclose(values, a, rtol=1e-3)


@pytest.fixture(scope="module", params=[1000.0, 500.0])
def lab_rate_filter_run(request):
    """As lab_rate_run, with the thesis's differentiating filter."""
    scenario = load_scenario(data=f"""
plant: flex1
controller: dynamic
dynamic: {{acceleration: filter}}
n_modes: 8
flex1: {{beam: {{damping_ratios: [0.005]}}}}
model_error: {{n_modes: 2}}
control: {{sample_period: {1.0 / request.param}, delay_periods: 1}}
duration: {reference_settling_time(1.0) + 0.7}
""")
    return run(scenario), reference_settling_time(1.0)


def test_flex1_with_its_filter_at_lab_rates_follows_the_reference_model(
        lab_rate_filter_run):
    """The law with its filter, designed at the period: margins met on
    the refined beam, settled within 10% of the reference model's time,
    within 1e-3 rad of it after, and the rule's deviation (its sampled
    loop's linear step response) within 20% of what the run shows."""
    result, t_s_target = lab_rate_filter_run
    design = assert_designed_and_settled(result, t_s_target)
    measured = max(reference_model_deviation(result, after=t_s_target))
    assert measured < 1e-3
    estimate = design["settled_deviation"]
    assert 0.8 * estimate <= measured <= 1.02 * estimate

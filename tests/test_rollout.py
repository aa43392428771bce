"""The compiled rollout of an open-loop system (drake_flex.compiled.rollout)
against independent solutions: the exact discretisation of a linear
system under each hold (matrix exponentials), a double integrator that
must give back a cubic spline's own values, and Drake's Simulator on the
nonlinear rotary link driven by its recorded voltage."""

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LinearSystem, VectorLogSink
import pytest

from drake_flex.analysis.replay_fit import linear_replay
from drake_flex.base.tables import load_table
from drake_flex.compiled.rollout import Rollout, hold_pieces, spline_pieces
from drake_flex.identify import open_loop_arm
from drake_flex.models.sensing import gauge_angle_matrix
from drake_flex.scenario.catalog import load_named
from drake_flex.systems.recorded import SampledTable, motion_at_samples

A = np.array([[0.0, 1.0], [-400.0, -4.0]])  # a 3.2 Hz mode, 10% damped
B = np.array([[0.0], [1.0]])


@pytest.mark.parametrize("hold", ["zoh", "foh"])
def test_a_linear_system_equals_its_exact_discretisation(hold):
    """x' = A x + B u, u a random sequence held zero- or first-order
    over 2 ms samples: the rollout at every sample converges to the
    matrix exponential's exact solution for that hold at the fourth
    order (twice the steps, a sixteenth of the error: a wrong hold would
    leave an error that does not shrink), within 1e-6 of its peak at the
    default steps."""
    t = np.arange(400) * 0.002
    u = np.random.default_rng(3).standard_normal((1, t.size))
    system = LinearSystem(A, B, np.eye(2), np.zeros((2, 1)))
    exact = linear_replay(A, B, np.eye(2), t, u, hold=hold)
    rollout = Rollout(system)
    pieces = hold_pieces(t, u, hold)
    error = [np.abs(rollout.outputs(t, pieces, substeps=n) - exact).max()
             for n in (1, 2)]
    assert error[1] == pytest.approx(error[0] / 16, rel=0.1)
    ours = rollout.outputs(t, pieces)
    assert np.abs(ours - exact).max() <= 1e-6 * np.abs(exact).max()


def test_a_cubic_spline_is_played_exactly():
    """A double integrator fed a cubic spline's acceleration (the third
    of its [q; q'; q''] inputs) gives back the spline's angle and rate
    at every sample, to rounding: the pieces hold the spline itself."""
    t = np.arange(300) * 0.002
    angles = np.sin(3.0 * t) + 0.2 * np.sign(np.sin(11.0 * t))
    motion = motion_at_samples(t, angles[None, :])
    system = LinearSystem(np.array([[0.0, 1.0], [0.0, 0.0]]),
                          np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
                          np.eye(2), np.zeros((2, 3)))
    ours = Rollout(system).outputs(t, spline_pieces(t, motion),
                                   x0=motion[:2, 0], substeps=1)
    np.testing.assert_allclose(ours, motion[:2], rtol=0, atol=1e-11)


def test_a_diverging_system_is_nan_from_where_it_leaves_the_numbers():
    t = np.arange(2000) * 0.002
    system = LinearSystem([[400.0]], [[1.0]], [[1.0]], [[0.0]])
    y = Rollout(system).outputs(t, hold_pieces(t, np.ones((1, t.size)),
                                               "zoh"), substeps=1)[0]
    assert np.isfinite(y[0]) and np.isnan(y[-1])
    first = int(np.argmax(~np.isfinite(y)))
    assert np.all(np.isnan(y[first:]))


def test_the_rotary_link_equals_drakes_simulator():
    """The nonlinear rotary link and its voltage drive (the open-loop arm
    drake_flex.identify fits) played the record's first 0.5 s of
    voltage: the rollout's hub angle and gauge angle equal Drake's
    Simulator at an accuracy of 1e-8 (its error-controlled integrator,
    stepping to each sample) to 1e-5 of their peaks."""
    scenario = load_named("rotflex_replay")
    record = load_table(scenario.input.path(), ["voltage_V"], "t_s")
    t = (record.time - record.time[0])[:251]
    volts = record.signals(["voltage_V"])[:, :251]
    diagram, model = open_loop_arm(scenario)
    ours = Rollout(diagram).outputs(t, hold_pieces(t, volts, "zoh"))
    builder = DiagramBuilder()
    arm = builder.AddSystem(diagram)
    source = builder.AddSystem(SampledTable(t, volts))
    builder.Connect(source.get_output_port(), arm.get_input_port(0))
    log = builder.AddSystem(VectorLogSink(ours.shape[0], t[1]))
    builder.Connect(arm.get_output_port(0), log.get_input_port())
    simulator = Simulator(builder.Build())
    simulator.get_mutable_integrator().set_target_accuracy(1e-8)
    simulator.AdvanceTo(t[-1])
    theirs = log.FindLog(simulator.get_context()).data()[:, :t.size]
    rows = np.vstack([np.eye(ours.shape[0])[0], gauge_angle_matrix(model)])
    for row in rows:
        peak = np.abs(row @ theirs).max()
        assert np.abs(row @ (ours - theirs)).max() <= 1e-5 * peak

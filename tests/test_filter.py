"""The differentiating filter (3.23)-(3.24) against its closed form."""

import math

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    ConstantVectorSource,
    LogVectorOutput,
    Sine,
)
import pytest

from drake_flex import DifferentiatingFilter


def simulate(filt, source, t_end, period=1e-3):
    builder = DiagramBuilder()
    builder.AddSystem(filt)
    builder.AddSystem(source)
    builder.Connect(source.get_output_port(0), filt.GetInputPort("y"))
    log = LogVectorOutput(filt.GetOutputPort("estimate"), builder, period)
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.get_mutable_integrator().set_target_accuracy(1e-8)
    sim.AdvanceTo(t_end)
    data = log.FindLog(sim.get_context())
    return data.sample_times(), data.data()


def test_step_response_matches_closed_form():
    """Overdamped (thesis d = 3): yhat = 1 - (p2 e^{p1 t} - p1 e^{p2 t})
    / (p2 - p1), with p1,2 = (-d +- sqrt(d^2 - 1)) / mu."""
    mu, d = 0.2, 3.0
    t, est = simulate(DifferentiatingFilter(1, mu, d),
                      ConstantVectorSource([1.0]), 5.0)
    p1 = (-d + math.sqrt(d * d - 1)) / mu
    p2 = (-d - math.sqrt(d * d - 1)) / mu
    e1, e2 = np.exp(p1 * t), np.exp(p2 * t)
    y = 1 - (p2 * e1 - p1 * e2) / (p2 - p1)
    yd = -(p2 * p1 * e1 - p1 * p2 * e2) / (p2 - p1)
    ydd = -(p2 * p1**2 * e1 - p1 * p2**2 * e2) / (p2 - p1)
    np.testing.assert_allclose(est[0], y, atol=1e-7)
    np.testing.assert_allclose(est[1], yd, atol=1e-6)
    # yddot jumps to 1/mu^2 at t = 0+ (direct feedthrough of the step)
    np.testing.assert_allclose(est[2][1:], ydd[1:], atol=1e-5)
    assert est[2][0] == pytest.approx(1 / mu**2)


@pytest.mark.parametrize("w", [0.5, 2.0, 10.0])
def test_frequency_response_matches_transfer_function(w):
    mu, d = 0.05, 0.7
    t, est = simulate(DifferentiatingFilter(1, mu, d),
                      Sine([1.0], [w], [0.0], 1), 1.0 + 4 * math.pi / w)
    H = 1.0 / ((1j * w * mu) ** 2 + 2j * mu * d * w + 1.0)
    late = t > t[-1] - 2 * math.pi / w
    tt = t[late]
    for k, est_k in enumerate(est):
        # the k-th derivative of Im(H e^{jwt})
        expected = np.imag(H * (1j * w) ** k * np.exp(1j * w * tt))
        np.testing.assert_allclose(est_k[late], expected,
                                   atol=2e-5 * max(1.0, w**k))


def test_initial_output_and_bad_parameters():
    f = DifferentiatingFilter(2, 0.1, 1.0)
    ctx = f.CreateDefaultContext()
    f.set_initial_output(ctx, [0.3, -0.2])
    f.GetInputPort("y").FixValue(ctx, [0.3, -0.2])
    np.testing.assert_allclose(f.GetOutputPort("estimate").Eval(ctx),
                               [0.3, -0.2, 0, 0, 0, 0])
    assert not f.HasDirectFeedthrough(0, f.GetOutputPort("y_hat").
                                      get_index())
    with pytest.raises(ValueError, match="mu must be > 0"):
        DifferentiatingFilter(2, 0.0, 1.0)
    with pytest.raises(ValueError, match="d must be > 0"):
        DifferentiatingFilter(2, 0.1, -1.0)

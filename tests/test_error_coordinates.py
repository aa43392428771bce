"""Error coordinates (drake_flex.compiled.error_coordinates): the traced loop
integrates a filter's y - y_hat instead of y_hat. The same ODE (its
derivatives are the diagram's, mapped, against the plant model's own
output), the same runs, without the rounding that the thesis filter's
division by mu^2 amplified; and only where they apply."""

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Integrator,
    Saturation,
    VectorLogSink,
)
import pytest

from drake_flex.compiled import error_coordinates
from drake_flex.compiled.backends import compile_loop
from drake_flex.compiled.backends.native import native_loop
from drake_flex.compiled.tracing import trace
from drake_flex.diagram import build_diagram
from drake_flex.run import initial_state, run
from drake_flex.simulate import log_times
from drake_flex.systems.filters import DifferentiatingFilter
from tests.test_backend_choice import thesis_filter


def _filter_loop(k1: float = 1e4):
    s = thesis_filter(k1)
    built = build_diagram(s)
    return s, built


def _states(built, scenario) -> tuple[int, np.ndarray]:
    """The filter's y_hat entries' offset and a state mid-motion: joint
    angles near 1 rad, the filter lagging the output a little."""
    x0 = initial_state(built, scenario)
    model = built.plant.model
    n = model.n_q
    rng = np.random.default_rng(3)
    plant_x = np.concatenate([rng.uniform(0.5, 1.2, n),
                              rng.uniform(-1.0, 1.0, n)])
    plant_x[2:n] *= 1e-2  # modal amplitudes [m]
    y = model.controlled_output(plant_x)
    x = x0.copy()
    x[:2 * n] = plant_x  # the plant's state leads the diagram's
    k = x0.size - 4  # the filter's [y_hat, y_hat'] close the state
    x[k:k + 2] = y[:2] - 1e-4
    x[k + 2:] = y[2:] + 1e-3
    return k, x


def test_the_loop_is_the_diagrams_ode_in_error_coordinates():
    """Entry k of the traced loop is e = y - y_hat, with y the plant
    model's controlled output (thesis 4.22); the other derivatives are
    the diagram's, and e' = y' - y_hat'."""
    s, built = _filter_loop()
    value = trace(built.diagram, built.loggers, errors=False)
    error = trace(built.diagram, built.loggers)
    k, x = _states(built, s)
    assert sorted(error.errors) == [k, k + 1]
    model = built.plant.model
    y, ydot = np.split(model.controlled_output(x[:2 * model.n_q]), 2)
    z = error.loop_state(x)
    np.testing.assert_allclose(z[k:k + 2], y - x[k:k + 2], rtol=1e-12)
    mask = np.ones(x.size, bool)
    mask[k:k + 2] = False
    np.testing.assert_array_equal(z[mask], x[mask])
    f_value = native_loop(value, "value").derivatives(0.0, x)
    f_error = native_loop(error, "error").derivatives(0.0, z)
    scale = np.maximum(1.0, np.abs(f_value))
    assert np.all(np.abs(f_error[mask] - f_value[mask]) < 1e-6 * scale[mask])
    np.testing.assert_allclose(f_error[k:k + 2], ydot - f_value[k:k + 2],
                               rtol=1e-10, atol=1e-12)


def test_error_coordinates_take_the_rounding_out_of_the_derivatives():
    """One rounding step (nextafter) of any state moved a derivative of
    the K1 = 1e4 thesis-filter loop by about 4 in value coordinates
    (docs/performance.md); in error coordinates by far less."""
    s, built = _filter_loop()

    def largest_change(errors: bool) -> float:
        traced = trace(built.diagram, built.loggers, errors=errors)
        f = native_loop(traced, "loop").derivatives
        x = traced.loop_state(_states(built, s)[1])
        base, change = f(0.0, x), 0.0
        for j in range(x.size):
            xj = x.copy()
            xj[j] = np.nextafter(xj[j], np.inf)
            change = max(change, float(np.max(np.abs(f(0.0, xj) - base))))
        return change

    value, error = largest_change(False), largest_change(True)
    assert value > 1.0
    assert error < 1e-3 * value


def test_cvodes_steps_over_the_high_gain_filter_loop():
    """The thesis filter at K1 = 1e4 over its 10 s: CVODES took 1.6
    million steps in value coordinates; in error coordinates a few
    thousand, and it ends where dopri5 does."""
    s = thesis_filter(1e4)
    s.fast_path_backend = "casadi"
    fast = run(s)
    assert not fast.diverged
    assert fast.metrics["integrator"]["num_steps_taken"] < 2e4
    s.fast_path_backend = "native"
    ref = run(s)
    a, b = fast.signals["state"][1][:, -1], ref.signals["state"][1][:, -1]
    assert np.max(np.abs(a - b)) < 1e-5


@pytest.mark.parametrize("change", ["thesis", "5 modes", "payload",
                                    "gravity"])
def test_value_and_error_coordinates_give_the_same_run(change):
    """The K1 = 100 thesis filter loop, both ways on dopri5 for 2 s, as
    the thesis has it and with the changes a user tries."""
    s = thesis_filter(100.0)
    if change == "5 modes":
        s.n_modes = 5
    elif change == "payload":
        s.flex2.beam.payload_mass = 0.5
    elif change == "gravity":
        s.flex2.gravity = 9.81
    built = build_diagram(s)
    x0 = initial_state(built, s)
    times = log_times(2.0, 0.01)
    states = []
    for errors in (False, True):
        traced = trace(built.diagram, built.loggers, errors=errors)
        assert len(traced.errors) == (2 if errors else 0)
        loop = native_loop(traced, "loop", accuracy=1e-8)
        loop.prepare(times, np.full(x0.size, 1e9), [""] * x0.size)
        loop.set_state(x0)
        assert loop.advance(2.0) is None
        states.append(loop.collect(times)["state"][1])
    scale = max(1.0, float(np.max(np.abs(states[0]))))
    assert np.max(np.abs(states[1] - states[0])) < 1e-6 * scale


def _filtered(source_builder) -> tuple:
    builder = DiagramBuilder()
    y = source_builder(builder)
    f = builder.AddSystem(DifferentiatingFilter(1, 0.1, 1.0))
    builder.Connect(y, f.get_input_port())
    log = builder.AddSystem(VectorLogSink(3))
    builder.Connect(f.GetOutputPort("estimate"), log.get_input_port())
    return builder.Build(), {"estimate": log}


def _ramp(builder):
    one = builder.AddSystem(ConstantVectorSource([1.0]))
    ramp = builder.AddSystem(Integrator(1))
    builder.Connect(one.get_output_port(), ramp.get_input_port())
    return ramp


def test_a_smooth_input_is_tracked_in_error_coordinates():
    diagram, loggers = _filtered(lambda b: _ramp(b).get_output_port())
    traced = trace(diagram, loggers)
    assert list(traced.errors) == [1]  # the ramp's state leads
    loop = compile_loop(diagram, loggers, "casadi")
    times = log_times(1.0, 0.01)
    loop.prepare(times, np.full(3, 1e9), [""] * 3)
    loop.set_state(np.zeros(3))
    assert loop.advance(1.0) is None
    y_hat = loop.collect(times)["estimate"][1][0]
    # y = t into y_hat = y / (mu^2 s^2 + 2 mu d s + 1): the lag 2 mu d
    # = 0.2 s and a critically damped transient
    t = times
    exact = t - 0.2 + (0.2 + t) * np.exp(-t / 0.1)
    np.testing.assert_allclose(y_hat, exact, atol=1e-5)


@pytest.mark.parametrize("why", ["not differentiable", "a tracked input"])
def test_error_coordinates_apply_only_where_they_can(why):
    def source(builder):
        ramp = _ramp(builder)
        if why == "not differentiable":
            limit = builder.AddSystem(Saturation([-0.5], [0.5]))
            builder.Connect(ramp.get_output_port(), limit.get_input_port())
            return limit.get_output_port()
        first = builder.AddSystem(DifferentiatingFilter(1, 0.1, 1.0))
        builder.Connect(ramp.get_output_port(), first.get_input_port())
        return first.GetOutputPort("y_hat")

    diagram, loggers = _filtered(source)
    traced = trace(diagram, loggers)
    if why == "not differentiable":
        assert traced.errors == {}
    else:  # the first filter's y_hat tracks the ramp; the second reads it
        assert len(traced.errors) == 1


def test_a_wrong_tracking_declaration_is_named():
    """A system of one's own that names a state or input it does not
    have is told so, by name, when its diagram is traced."""

    diagram, loggers = _filtered(lambda b: _ramp(b).get_output_port())
    sym = diagram.ToSymbolic()
    system = next(s for s in sym.GetSystems()
                  if hasattr(s, "tracking_states"))
    system.tracking_states = lambda: [(5, 0, 0)]
    traced = trace(diagram, loggers, errors=False)
    with pytest.raises(ValueError, match=r"names \(state 5, input port 0"):
        error_coordinates.tracked(sym, traced.x, traced.t)

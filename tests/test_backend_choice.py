"""The auto backend's choice (drake_flex.compiled.backends.choice): its
estimates are the loop's own, a loop it calls rounding-bound steps with its
rounding (and error coordinates take that rounding out), and it picks
the backends the benchmarks found faster."""

import numpy as np
import pytest

from drake_flex.compiled.backends import compile_loop
from drake_flex.compiled.backends.casadi import CasadiLoop
from drake_flex.compiled.backends.choice import (
    ROUNDING_INDEX,
    STIFF_STEPS,
    estimate,
)
from drake_flex.compiled.backends.native import native_loop
from drake_flex.compiled.tracing import trace
from drake_flex.diagram import build_diagram
from drake_flex.run import initial_state
from drake_flex.scenario import Scenario
from drake_flex.simulate import log_times


def test_the_estimates_of_a_linear_loop():
    """A linear loop's rate is its spectral radius, and its index is the
    rounding of its largest row at unit states."""
    A = np.array([[0.0, 1.0, 0.0], [-4e8, -2e4, 1e3], [0.0, 0.0, -5.0]])
    e = estimate(lambda t, x: A @ x, 0.0, np.zeros(3), 2.0, 1e-6)
    rate = np.max(np.abs(np.linalg.eigvals(A)))
    assert e.rate == pytest.approx(rate, rel=1e-6)
    assert e.steps == pytest.approx(2.0 * rate / 3.3, rel=1e-6)
    row = 4e8 + 2e4 + 1e3
    assert e.index == pytest.approx(2.0 * np.finfo(float).eps * row / 1e-6,
                                    rel=1e-6)


def thesis_filter(k1: float) -> Scenario:
    """flex2 + dynamic with the thesis's filter, K0 = B(0)^-1, mu = 0.01
    and filter_mu = mu / (2 sqrt(K1)) (benchmarks/bench.py's loops)."""
    s = Scenario.for_plant("flex2", "dynamic")
    s.n_modes = 2
    model = build_diagram(s).plant.model
    s.dynamic.K0 = np.linalg.inv(
        model.output_gain(np.zeros(model.n_q))).tolist()
    s.dynamic.K1, s.dynamic.mu = [k1, k1], 0.01
    s.dynamic.filter_mu = 0.01 / (2.0 * np.sqrt(k1))
    s.dynamic.acceleration = "filter"
    return s


def design_rule(k1: float) -> Scenario:
    """flex2 + dynamic by the design rule (the law integrated once)."""
    s = Scenario.for_plant("flex2", "dynamic")
    s.n_modes = 2
    s.dynamic.K1 = [k1, k1]
    return s


def _loop(scenario: Scenario, backend: str, errors: bool = True):
    """(loop, its start) on ``backend``, the filter's entries in error
    coordinates or (``errors`` False) as the diagram has them."""
    built = build_diagram(scenario)
    traced = trace(built.diagram, built.loggers, errors=errors)
    loop = (CasadiLoop(traced, "loop") if backend == "casadi" else
            native_loop(traced, "loop"))
    return loop, initial_state(built, scenario), tuple(traced.errors)


def window_steps(scenario: Scenario, errors: bool = True, t0: float = 3.0,
                 window: float = 0.05) -> tuple[int, int]:
    """CVODES's steps over ``window`` from the state the loop reaches at
    t0, at accuracy 1e-4 and 1e-6."""
    loop, x0, _ = _loop(scenario, "casadi", errors)
    loop.prepare(log_times(t0, 0.01), np.full(x0.size, 1e9),
                 [str(i) for i in range(x0.size)])
    loop.set_state(x0)
    assert loop.advance(t0) is None
    x = loop.kept()[1][-1]
    return tuple(loop.steps_over(x, t0, window, a) for a in (1e-4, 1e-6))


def test_a_rounding_bound_loop_steps_with_its_rounding():
    """The thesis's filter at K1 = 1e4 integrated as the diagram has it
    (rounding index above the threshold): CVODES's steps grow about as
    1 / accuracy, as steps that follow rounding do. In error coordinates
    (drake_flex.compiled.error_coordinates), and the design rule's loop at the
    same gain, take a few more steps per 100x (a smooth solution:
    100^(1/(q+1)), q <= 5 its order)."""
    noisy = window_steps(thesis_filter(1e4), errors=False)
    assert noisy[1] / noisy[0] > 30.0, noisy
    for clean in (window_steps(thesis_filter(1e4)),
                  window_steps(design_rule(1e4))):
        assert clean[1] / clean[0] < 5.0, clean


@pytest.mark.parametrize("make, backend", [
    (lambda: Scenario.for_plant("rigid2", "pd"), "native"),  # not stiff
    (lambda: thesis_filter(1e4), "casadi"),  # stiff, clean in errors
    (lambda: design_rule(1e4), "casadi"),  # stiff and clean
])
def test_auto_picks_by_the_estimates(make, backend):
    scenario = make()
    built = build_diagram(scenario)
    x0 = initial_state(built, scenario)
    loop = compile_loop(built.diagram, built.loggers, "auto", x0=x0,
                        t_final=scenario.duration)
    assert loop.backend == backend
    assert loop.choice.startswith(backend + ": ")
    # without the start, auto is native where it builds
    assert compile_loop(built.diagram, built.loggers).backend == "native"


def test_the_thresholds_sit_between_the_benchmarks_loops():
    """The main command's loop is stiff and clean; the thesis filter at
    K1 = 1e4 is rounding-bound as the diagram has it, clean in error
    coordinates (benchmarks/bench_choice.py)."""
    for scenario, errors, stiff, clean in (
            (design_rule(100.0), True, True, True),
            (thesis_filter(1e4), False, True, False),
            (thesis_filter(1e4), True, True, True),
            (thesis_filter(100.0), True, False, True)):
        loop, x0, entries = _loop(scenario, "native", errors)
        e = estimate(loop.derivatives, 0.0, loop.loop_state(x0),
                     scenario.duration, 1e-6, errors=entries)
        assert (e.steps > STIFF_STEPS) == stiff
        assert (e.index < ROUNDING_INDEX) == clean

"""The native module's own integrator (drake_flex/dopri5.c): the exact
solution of a linear system, scipy's RK45 step for step, a trajectory
independent of how often Drake hands over, and its stops."""

import numpy as np
from pydrake.symbolic import Variable, sqrt
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from drake_flex.compiled import codegen, native
from drake_flex.compiled.tracing import trace
from drake_flex.diagram import build_diagram
from drake_flex.run import initialize
from drake_flex.scenario import Scenario

t = Variable("t")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("DRAKE_FLEX_CACHE", str(tmp_path / "cache"))


def _module(x, f):
    source, p = codegen.c_source(t, x, [], {"rhs": f, "signals": []})
    return native.build(source, len(x), 0, len(p)), np.array(p)


def _start(module, x0, t0=0.0):
    n = module.n
    w = np.zeros(module.w_size)
    w[0] = w[1] = t0
    w[3 + n:3 + 2 * n] = x0
    return w


def _integrate(module, p, x0, t_end, rtol, max_step=np.inf, grid=None,
               hand_over=None, limits=None):
    """advance() from 0 to t_end in one call, or in calls every
    ``hand_over`` s; returns (status, x(t_end), samples, stats)."""
    n = module.n
    w = _start(module, x0)
    grid = np.array([t_end]) if grid is None else grid
    samples, stats, x = np.zeros((grid.size, n)), np.zeros(4), np.zeros(n)
    opts = np.array([rtol, rtol, max_step, t_end, np.inf])  # no budget
    limits = np.full(n, np.inf) if limits is None else limits
    ends = [t_end] if hand_over is None else \
        list(np.arange(hand_over, t_end, hand_over)) + [t_end]
    for end in ends:
        status = module.advance(end, w, p, opts, limits, grid, samples,
                                stats, x)
        if status:
            break
    return status, x, samples, stats


def _oscillator():
    """x'' + 2 zeta w x' + w^2 x = 0 as x' = A x (w = 40 rad/s)."""
    w0, zeta = 40.0, 0.05
    A = np.array([[0.0, 1.0], [-w0 ** 2, -2 * zeta * w0]])
    x = [Variable("q"), Variable("v")]
    return A, x, list(A @ np.array(x))


def test_a_linear_system_is_solved_to_its_tolerance(cache):
    A, x, f = _oscillator()
    module, p = _module(x, f)
    x0 = np.array([1.0, 0.0])
    grid = np.linspace(0.0, 2.0, 401)
    exact = np.array([expm(A * tk) @ x0 for tk in grid])
    errors = []
    for rtol in (1e-4, 1e-6, 1e-8, 1e-10):
        status, x_end, samples, stats = _integrate(module, p, x0, 2.0, rtol,
                                                   grid=grid)
        assert status == 0 and stats[3] == grid.size
        np.testing.assert_allclose(x_end, exact[-1], rtol=0, atol=1e-15 +
                                   np.max(np.abs(samples[-1] - exact[-1])))
        errors.append(np.max(np.abs(samples - exact)) / 40.0)  # v ~ 40 q
    # global error of order rtol, falling with it (5th order: about 100x
    # per 100x of tolerance)
    assert errors[0] < 1e-2 and errors[-1] < 1e-8
    assert all(b < 0.1 * a for a, b in zip(errors[:-1], errors[1:],
                                           strict=True))


def _loop(plant: str, ctrl: str, **changes):
    s = Scenario.for_plant(plant, ctrl)
    for key, value in changes.items():
        setattr(s, key, value)
    built = build_diagram(s)
    context = built.diagram.CreateDefaultContext()
    initialize(built, s, context)
    traced = trace(built.diagram, built.loggers)
    source, p = codegen.c_source(traced.t, traced.x, traced.levels,
                                 {"rhs": traced.f, "signals": []})
    module = native.build(source, len(traced.x), 0, len(p))
    return module, np.array(p), \
        context.get_continuous_state_vector().CopyToVector()


@pytest.mark.parametrize(("plant", "ctrl", "t_end"), [
    ("rigid2", "pd", 3.0), ("rigid2", "ct", 3.0), ("flex2", "ct", 1.0)])
def test_the_steps_are_scipys_rk45_steps(cache, plant, ctrl, t_end):
    module, p, x0 = _loop(plant, ctrl)

    def f(tk, xk):
        out = np.empty(module.n)
        module.rhs(tk, np.ascontiguousarray(xk), p, out)
        return out

    grid = np.linspace(0.0, t_end, 101)
    sol = solve_ivp(f, (0.0, t_end), x0, method="RK45", rtol=1e-7,
                    atol=1e-7, max_step=0.01, dense_output=True)
    status, x_end, samples, stats = _integrate(
        module, p, x0, t_end, 1e-7, max_step=0.01, grid=grid)
    assert status == 0
    # the same steps (scipy counts the same evaluations; its sums are
    # numpy's, so the states agree to round-off, not bit for bit)
    assert stats[0] == sol.nfev and stats[1] == sol.t.size - 1
    scale = np.max(np.abs(sol.y))
    assert np.max(np.abs(x_end - sol.y[:, -1])) < 1e-10 * scale
    assert np.max(np.abs(samples - sol.sol(grid).T)) < 1e-10 * scale


def test_handing_over_often_does_not_change_the_trajectory(cache):
    module, p, x0 = _loop("flex2", "dynamic")
    grid = np.linspace(0.0, 0.5, 501)
    one = _integrate(module, p, x0, 0.5, 1e-6, max_step=0.01, grid=grid)
    many = _integrate(module, p, x0, 0.5, 1e-6, max_step=0.01, grid=grid,
                      hand_over=0.01)
    assert one[0] == many[0] == 0
    np.testing.assert_array_equal(one[2], many[2])  # bit for bit
    np.testing.assert_array_equal(one[3], many[3])


def test_a_state_out_of_its_limits_stops_at_that_step(cache):
    x = [Variable("x")]
    module, p = _module(x, [2.0 * x[0]])  # x = e^(2 t)
    grid = np.linspace(0.0, 3.0, 31)
    status, x_end, samples, stats = _integrate(
        module, p, np.array([1.0]), 3.0, 1e-8, grid=grid,
        limits=np.array([100.0]))
    assert status == 1  # DP_LIMIT
    assert 100.0 < x_end[0] < 100.0 * np.exp(2 * 0.1)  # the first step out
    k = int(stats[3])  # the grid times before it, from the dense output
    assert grid[k - 1] < np.log(100.0) / 2 < grid[k] + 0.1
    np.testing.assert_allclose(samples[:k, 0], np.exp(2 * grid[:k]),
                               rtol=1e-6)


def test_derivatives_that_are_not_finite_stop_the_integration(cache):
    x = [Variable("x")]
    module, p = _module(x, [-1.0 / sqrt(x[0] - 0.5)])  # NaN below 0.5
    status, x_end, _, _ = _integrate(module, p, np.array([1.0]), 2.0, 1e-6)
    assert status == 3  # DP_NOT_FINITE
    assert 0.5 <= x_end[0] < 1.0

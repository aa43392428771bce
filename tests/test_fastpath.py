"""The compiled loops (drake_flex.compiled.backends): every backend (generated C
integrating itself or integrated by Drake, CasADi with CVODES) gives the
Python systems' trajectories, for every plant and law, with disturbance
and saturation; it falls back where it cannot apply."""

import numpy as np
import pytest

from drake_flex import kinds
from drake_flex.compiled import native
from drake_flex.run import run, use_fast_path
from drake_flex.scenario import Scenario

# flexflex + dynamic is left out: even with the exact acceleration its
# fast loop makes the Python systems' reference run take about 100 s
# (53 k steps of Drake's integrator for 0.1 s at accuracy 1e-8);
# tests/test_flexflex.py checks its compiled runs against the reference
# model, and computed torque's against the Python systems
# rotflex is flex1's plant behind a geared motor: its cheap laws check the
# motor compiled; computed torque and the dynamic law are flex1's cases
CASES = [(p, c) for p in kinds.plants() for c, law in kinds.laws().items()
         if law.supports(p) and law.symbolic is None
         and (p, c) not in {("flexflex", "dynamic"), ("rotflex", "ct"),
                            ("rotflex", "dynamic")}]
COMPILED = [("native", "dopri5"), ("native", "drake"), ("casadi", "cvodes")]


def _pair(scenario: Scenario, backend: str = "native"):
    results = []
    for fast in (False, True):
        scenario.fast_path = fast
        scenario.fast_path_backend = backend
        results.append(run(scenario))
    return results


def _same_run(slow, fast) -> None:
    t0, x0 = slow.signals["state"]
    t1, x1 = fast.signals["state"]
    np.testing.assert_allclose(t1, t0, atol=1e-12)
    scale = max(1.0, np.max(np.abs(x0)))
    assert np.max(np.abs(x1 - x0)) < 1e-5 * scale
    for name in ("torque", "controlled_output", "tip_position", "reference"):
        a, b = slow.signals[name][1], fast.signals[name][1]
        assert a.shape == b.shape, name
        assert np.max(np.abs(a - b)) < 1e-4 * max(1.0, np.max(np.abs(a))), \
            name
    for key in ("final_error", "max_abs_torque"):
        np.testing.assert_allclose(fast.metrics[key], slow.metrics[key],
                                   rtol=1e-4, atol=1e-6)


def test_a_law_without_a_symbolic_form_runs_the_python_systems(capsys):
    s = Scenario.for_plant("flex1", "lqg")
    s.duration = 0.05
    result = run(s, progress=True)
    assert result.metrics["backend"] == "python" and not result.fast_path
    assert "sampled sensor noise has no symbolic form" in \
        capsys.readouterr().err


@pytest.mark.parametrize(("plant", "ctrl"), CASES)
def test_fast_path_gives_the_python_systems_trajectories(plant, ctrl):
    s = Scenario.for_plant(plant, ctrl)
    s.duration = 0.6
    s.disturbance.torque[0] = 10.0 if plant == "rigid2" else 0.3
    s.disturbance.start_time = 0.2
    s.saturation.enabled = True
    # tight enough that the two paths' integration errors (their step
    # sequences differ; the difference falls 100x per 100x accuracy,
    # 8e-5 at 1e-6 for flex1 + ct) do not hide a compilation error
    s.simulator_config.accuracy = 1e-8
    if (plant, ctrl) == ("flex2", "dynamic"):
        # its design's filter (about 5e5 rad/s) would take the Python
        # systems minutes: the exact acceleration compiles the same law;
        # its fast loop, sqrt(K1 lambda) / mu = 2e4 rad/s at the design's
        # mu = 0.01, would take them 240 k evaluations for 0.1 s at this
        # accuracy: mu = 0.1 (2e3 rad/s, the same law and code) takes 40 k
        s.dynamic.acceleration = "exact"
        s.dynamic.mu = 0.1
        s.disturbance.start_time = 0.0
        s.duration = 0.1
    scenario = s
    scenario.fast_path = False
    slow = run(scenario)
    assert not slow.fast_path and slow.metrics["backend"] == "python"
    for backend, integrator in COMPILED:
        scenario.fast_path, scenario.fast_path_backend = True, backend
        scenario.fast_path_integrator = integrator
        fast = run(scenario)
        assert fast.fast_path and fast.metrics["backend"] == backend
        scheme = fast.metrics["integrator"].get("scheme", "drake")
        assert scheme.startswith(integrator)
        _same_run(slow, fast)


def test_fast_path_needs_fewer_evaluations_than_the_logger_capped_loop():
    s = Scenario.for_plant("rigid2", "pd")
    s.duration = 3.0
    slow, fast = _pair(s)
    # a periodic logger bounds the step at 1 ms; dense output does not
    assert fast.derivative_evaluations < 0.5 * slow.derivative_evaluations


def test_fast_path_stops_a_diverging_run_and_keeps_its_logs():
    """Every backend stops where the Python systems stop (their run made
    once, at an accuracy of 1e-4: tiny steps into the divergence, 12 s
    where 1e-6 takes 50, and the same time to 2e-5)."""
    s = Scenario.for_plant("flex1", "rigid-dynamic")
    s.duration = 0.1
    s.fast_path = False
    s.simulator_config.accuracy = 1e-4
    slow = run(s)
    s.simulator_config.accuracy = 1e-6
    assert slow.diverged and slow.metrics["backend"] == "python"
    s.fast_path = True
    for backend, integrator in COMPILED:
        s.fast_path_backend, s.fast_path_integrator = backend, integrator
        result = run(s)
        assert result.fast_path and result.diverged
        assert result.metrics["backend"] == backend
        assert 0.005 < result.metrics["diverged_at"] < 0.05
        assert "exceeds its divergence limit" in result.metrics["reason"]
        t, x = result.signals["state"]
        assert t[-1] == pytest.approx(result.metrics["diverged_at"])
        assert np.all(np.isfinite(x))
        assert slow.metrics["diverged_at"] == pytest.approx(
            result.metrics["diverged_at"], rel=1e-2), backend


def test_meshcat_uses_the_python_systems():
    s = Scenario.for_plant("flex2", "dynamic")
    assert use_fast_path(s)
    assert not use_fast_path(s, meshcat=object())


@pytest.mark.parametrize("backend", ["native", "casadi"])
def test_a_payload_change_runs_compiled_with_the_python_systems_result(
        backend):
    """The switch of models is an if-then-else on the traced time."""
    s = Scenario.for_plant("flex2", "pd")
    s.payload_change.time, s.payload_change.mass = 0.1, 0.5
    s.duration = 0.25
    s.simulator_config.accuracy = 1e-8
    assert use_fast_path(s)
    slow, fast = _pair(s, backend)
    assert fast.fast_path and fast.metrics["backend"] == backend
    _same_run(slow, fast)
    s.payload_change.time = None  # the change is seen in the trajectory
    unchanged = run(s)
    assert np.max(np.abs(unchanged.signals["state"][1]
                         - fast.signals["state"][1])) > 1e-4


def test_without_a_compiler_the_casadi_backend_runs(monkeypatch, tmp_path):
    monkeypatch.setenv("DRAKE_FLEX_CACHE", str(tmp_path))

    def no_compiler(*args):  # what native.build raises without one
        raise native.CompileError("no C compiler found (set CC, or "
                                  "install gcc)")

    monkeypatch.setattr(native, "build", no_compiler)
    s = Scenario.for_plant("rigid2", "pd")
    s.duration = 0.5
    # tight, as above: at 1e-6 the comparison would measure the two
    # integrators (CVODES's global error there is about 3e-6), not the
    # compilation
    s.simulator_config.accuracy = 1e-8
    result = run(s)
    assert result.fast_path and result.metrics["backend"] == "casadi"
    assert "no C compiler" in result.metrics["fast_path_fallback"]
    s.fast_path = False
    _same_run(run(s), result)


def test_a_solver_out_of_work_stops_the_run_saying_when():
    """CVODES's "too much work" is a one-line reason with the interval it
    happened in; the logs up to it are kept."""
    s = Scenario.for_plant("flex2", "dynamic")
    s.duration, s.max_steps = 0.5, 5
    s.fast_path_backend = "casadi"
    result = run(s)
    assert result.diverged and result.metrics["backend"] == "casadi"
    reason = result.metrics["reason"]
    assert reason.startswith("the integrator failed: CVODES: it took more "
                             "than max_steps steps between t = ")
    assert "\n" not in reason
    t, x = result.signals["state"]
    assert t[-1] == pytest.approx(result.metrics["diverged_at"])
    assert np.all(np.isfinite(x))

"""``drake_flex.simulate``: a diagram built by hand runs on the compiled
path and gives Drake's Simulator's trajectory; a diagram that cannot be
compiled runs on the Simulator, saying why; and without a C compiler the
main command runs on the casadi backend."""

import io
import json
import os
from pathlib import Path
import subprocess
import sys

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput
import pytest

from drake_flex import DynamicController, RigidFlexibleTwoLinkPlant, simulate
from drake_flex.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def flex2_loop(reference_source=None):
    """flex2 + the dynamic controller on the exact acceleration, stepping
    y to (0.5, 0.5), as the README builds it, with mu = 0.1 (its fast
    loop at 2e3 rad/s, where the design's mu = 0.01 puts it at 2e4 and
    makes the Simulator's reference run at accuracy 1e-8 six times
    longer); its output's logger."""
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", RigidFlexibleTwoLinkPlant())
    controller = builder.AddNamedSystem("controller", DynamicController(
        K1=[100.0, 100.0], mu=0.1, model=plant.model,
        acceleration="exact"))
    target = builder.AddSystem(reference_source or ConstantVectorSource(
        [0.5, 0.5, 0.0, 0.0, 0.0, 0.0]))
    builder.Connect(target.get_output_port(0),
                    controller.GetInputPort("reference"))
    builder.Connect(plant.GetOutputPort("controlled_output"),
                    controller.GetInputPort("controlled_output"))
    builder.Connect(plant.GetOutputPort("controlled_acceleration"),
                    controller.GetInputPort("yddot"))
    builder.Connect(controller.GetOutputPort("actuation"),
                    plant.GetInputPort("actuation"))
    log = LogVectorOutput(plant.GetOutputPort("controlled_output"), builder)
    return builder.Build(), log


def test_a_hand_built_loop_compiles_and_matches_the_simulator():
    diagram, log = flex2_loop()
    simulator = Simulator(diagram)  # the reference: the Python systems
    simulator.get_mutable_integrator().set_target_accuracy(1e-8)
    simulator.AdvanceTo(0.2)
    drake_log = log.FindLog(simulator.get_context())
    assert drake_log.sample_times()[-1] == pytest.approx(0.2)
    # the arm has moved: the comparison is not of two resting states
    assert np.max(np.abs(drake_log.data()[:2, -1])) > 0.005
    for backend in ("native", "casadi"):
        result = simulate(diagram, 0.2, loggers={"y": log},
                          backend=backend, accuracy=1e-8)
        assert result.backend == backend and result.reason is None
        assert result.stop is None
        t, y = result.signals["y"]
        assert t[-1] == pytest.approx(0.2) and y.shape == (4, t.size)
        np.testing.assert_allclose(y[:, -1], drake_log.data()[:, -1],
                                   rtol=1e-5, atol=1e-7)


class _PythonOnlyStep(LeafSystem):
    """A reference source written in Python without a scalar conversion."""

    def __init__(self) -> None:
        LeafSystem.__init__(self)
        self.DeclareVectorOutputPort(
            "reference", 6, lambda c, o: o.SetFromVector(
                [0.5, 0.5, 0.0, 0.0, 0.0, 0.0]))


def test_a_diagram_without_a_symbolic_form_runs_on_the_simulator():
    diagram, log = flex2_loop(_PythonOnlyStep())
    result = simulate(diagram, 0.05, loggers={"y": log})
    assert result.backend == "python"
    assert result.reason.startswith("not compiled:")
    t, y = result.signals["y"]
    assert t[-1] == pytest.approx(0.05) and np.all(np.isfinite(y))


def test_a_state_out_of_its_limit_stops_the_run_with_its_logs():
    diagram, log = flex2_loop()
    result = simulate(diagram, 1.0, loggers={"y": log}, max_abs_state=0.2)
    assert result.stop is not None
    assert 0.0 < result.stop.time < 1.0
    assert "exceeds its divergence limit 0.2" in result.stop.reason
    t, _ = result.signals["y"]
    assert t[-1] == pytest.approx(result.stop.time)


def test_without_a_compiler_the_main_command_runs_on_casadi(tmp_path):
    """PATH holds only the Python interpreter's folder (no cc, no gcc) and
    the library cache is empty: the run compiles nothing, says why, and
    runs on the casadi backend."""
    bin_dir = Path(sys.executable).parent
    assert not any((bin_dir / cc).exists() for cc in ("cc", "gcc", "clang"))
    env = {k: v for k, v in os.environ.items() if k != "CC"}
    env.update(PATH=str(bin_dir), MPLBACKEND="Agg",
               DRAKE_FLEX_CACHE=str(tmp_path / "cache"))
    out = tmp_path / "run"
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "run_diagram.py"),
         "--plant", "flex2", "--ctrl", "dynamic", "--duration", "0.3",
         "--no-plots", "--out", str(out)],
        capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["backend"] == "casadi" and metrics["fast_path"]
    assert "no C compiler" in metrics["fast_path_fallback"]
    assert not list((tmp_path / "cache").glob("*.so"))


class _Terminal(io.StringIO):
    """stderr as a terminal, so that tqdm draws its bar into it."""

    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize("fast_path", [True, False])
def test_a_run_shows_its_simulated_time_on_a_terminal(monkeypatch,
                                                      fast_path):
    from drake_flex import run as run_module

    monkeypatch.setattr(run_module, "PROGRESS_DELAY", 0.0)
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    scenario = load_scenario(data=f"duration: 0.5\nfast_path: {fast_path}")
    result = run_module.run(scenario, progress=True)
    assert result.fast_path == fast_path
    text = terminal.getvalue()
    assert "simulated: 0.50/0.5 s" in text, text  # moved to the end
    assert ("Python systems run" in text) != fast_path

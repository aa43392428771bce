"""Run a scenario: Drake's Simulator under the scenario's SimulatorConfig.

A divergence monitor stops a run whose state leaves the finite box
|x_i| <= divergence.max_abs_state (or becomes NaN), and an integrator
failure is caught the same way: a diverged run is a result, with its logs
kept up to the time it stopped.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import EventStatus

from drake_flex.controllers.design_loop import damping_warning
from drake_flex.diagram import BuiltDiagram, build_diagram
from drake_flex.metrics import compute_metrics, flag_large_deflection
from drake_flex.scenario import Scenario


@dataclasses.dataclass
class RunResult:
    """Logged signals (name -> (times, values[size, samples])), metrics."""

    scenario: Scenario
    built: BuiltDiagram
    signals: dict[str, tuple[np.ndarray, np.ndarray]]
    metrics: dict
    derivative_evaluations: int = 0

    @property
    def fast_path(self) -> bool:
        """Whether the compiled loop ran (drake_flex.fastpath)."""
        return bool(self.metrics.get("fast_path"))

    @property
    def diverged(self) -> bool:
        return "diverged_at" in self.metrics


def state_owners(diagram) -> list[str]:
    """For each entry of the diagram's continuous state, its system's name
    and index (e.g. "plant[3]")."""
    names = []
    for system in diagram.GetSystems():
        n = system.CreateDefaultContext().num_continuous_states()
        names += [f"{system.get_name()}[{i}]" for i in range(n)]
    return names


def run(scenario: Scenario, meshcat=None,
        realtime_rate: float | None = None,
        progress: bool = False) -> RunResult:
    """Build, initialise and simulate ``scenario``; return logs and metrics.

    With ``meshcat`` the arm is drawn while it runs and recorded (publish
    the recording, or save ``meshcat.StaticHtml()``, afterwards);
    ``realtime_rate`` overrides the scenario's target real-time rate.
    ``progress``: when the Python systems run (the compiled loop takes
    well under a second), say why on stderr and, on a terminal, show the
    simulated time (tqdm).
    """
    scenario.validate()
    built = build_diagram(scenario, meshcat)
    plant = built.plant
    initial = built.diagram.CreateDefaultContext()
    initialize(built, scenario, initial)
    fast, fallback = None, None
    if use_fast_path(scenario, meshcat):
        fast, fallback = _compile(built, scenario)
    diagram = fast.diagram if fast else built.diagram
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    if realtime_rate is not None:
        simulator.set_target_realtime_rate(realtime_rate)
    if meshcat is not None:
        meshcat.StartRecording(set_visualizations_while_recording=True)
    context = simulator.get_mutable_context()
    if fast:
        fast.set_state(context,
                       initial.get_continuous_state_vector().CopyToVector())
    else:
        context.SetTimeStateAndParametersFrom(initial)

    failure: dict = {}
    names = state_owners(built.diagram)
    plant_name = plant.get_name()
    limits = np.array([
        scenario.divergence.max_abs_state if n.startswith(f"{plant_name}[")
        else scenario.divergence.max_abs_internal_state for n in names
    ], dtype=float)

    check = fast.watch(limits) if fast else None
    succeeded = EventStatus.Succeeded()  # one object: called every step
    bar = None
    if progress and not fast:
        import sys

        from tqdm import tqdm

        why = python_systems_reason(scenario, meshcat) or fallback
        print(f"note: the Python systems run, not the compiled loop: {why}",
              file=sys.stderr)

        bar = tqdm(total=scenario.duration, unit="s", mininterval=0.5,
                   disable=None,  # a terminal only, not a log
                   desc="simulated", bar_format="{desc}: {n:.2f}/"
                   "{total:g} s |{bar}| {elapsed}<{remaining}")

    def monitor(root_context):
        # every continuous state of the diagram: a controller or filter
        # state can blow up before the plant's does
        if check is not None and check(root_context):  # native: in C
            return succeeded
        stop = fast.stopped() if fast else None
        if stop is not None:  # the loop integrating itself stopped
            failure["time"], x, why = stop
            if why is not None:
                failure["reason"] = f"the integrator failed: {why}"
                return EventStatus.ReachedTermination(diagram, why)
        elif fast:
            x = fast.state(root_context)
        else:
            x = root_context.get_continuous_state_vector().CopyToVector()[
                : len(names)]
            if bar is not None:
                bar.update(root_context.get_time() - bar.n)
        if not np.all(np.isfinite(x)):
            i = int(np.flatnonzero(~np.isfinite(x))[0])
            failure["reason"] = f"the state of {names[i]} is not finite"
        elif np.any(np.abs(x) > limits):
            i = int(np.argmax(np.abs(x) / limits))
            failure["reason"] = (
                f"|x| = {abs(x[i]):.3g} in {names[i]} exceeds "
                f"its divergence limit {limits[i]:g}"
            )
        else:
            return succeeded
        failure.setdefault("time", root_context.get_time())
        # Failed/ReachedTermination must name the root Diagram (design 5).
        return EventStatus.ReachedTermination(diagram, failure["reason"])

    simulator.set_monitor(monitor)
    period = scenario.log_period
    try:
        simulator.Initialize()
        if fast:
            fast.begin(simulator, _log_times(scenario.duration, period))
        simulator.AdvanceTo(scenario.duration)
    except RuntimeError as err:
        failure.setdefault("time", context.get_time())
        failure.setdefault(
            "reason", f"the integrator failed: {str(err).splitlines()[0]}"
        )
    finally:
        if bar is not None:
            bar.close()

    if meshcat is not None:
        meshcat.StopRecording()
        meshcat.PublishRecording()
    if fast:
        signals = fast.collect(simulator, _log_times(
            failure.get("time", context.get_time()), period))
    else:
        signals = {}
        for name, logger in built.loggers.items():
            log = logger.FindLog(context)
            signals[name] = (log.sample_times().copy(), log.data().copy())
    metrics = compute_metrics(
        scenario.plant,
        scenario.law_label(),
        scenario.reference.kind,
        signals,
        plant.model.n_u,
        diverged_at=failure.get("time"),
        reason=failure.get("reason"),
    )
    flag_large_deflection(metrics, plant.model, signals)
    metrics["fast_path"] = fast is not None
    # Drake's own counters: steps, evaluations, Newton iterations, ...
    own = fast.integrator_statistics() if fast else None
    metrics["integrator"] = own or {
        key.removeprefix("integrator_"): value for key, value in
        simulator.get_integrator().GetStatisticsSummary()}
    metrics["backend"] = fast.backend if fast else "python"
    if fast is not None and fast.backend == "native":
        from drake_flex import native

        metrics.setdefault("warnings", []).extend(native.NOTES)
        if not metrics["warnings"]:
            del metrics["warnings"]
    design = getattr(built.controller, "design", None)
    warning = design and damping_warning(design, plant.model)
    if warning:
        metrics.setdefault("warnings", []).append(warning)
    if fallback:
        metrics["fast_path_fallback"] = fallback
    return RunResult(scenario, built, signals, metrics,
                     derivative_evaluations=metrics["integrator"][
                         "num_derivative_evaluations"])


def _log_times(t_end: float, period: float) -> np.ndarray:
    """The log grid 0, period, 2 period, ... up to and with t_end."""
    times = np.arange(0.0, t_end + 0.5 * period, period)
    return np.unique(np.append(times[times <= t_end], t_end))


def _compile(built: BuiltDiagram, scenario: Scenario):
    """The fast path's compiled loop by the scenario's backend and
    integrator, falling back from native to symbolic when no module can
    be built here; (None, reason) for a diagram without a symbolic form.
    Returns (fast, fallback)."""
    from drake_flex.fastpath import compile_diagram
    from drake_flex.native import CompileError

    config = scenario.simulator_config
    try:
        return compile_diagram(
            built.diagram, built.loggers, scenario.fast_path_backend,
            scenario.fast_path_integrator, config.accuracy,
            config.max_step_size, scenario.max_steps), None
    except CompileError as err:
        reason = f"native backend unavailable ({err}); ran symbolic"
        try:
            return compile_diagram(built.diagram, built.loggers,
                                   "symbolic"), reason
        except RuntimeError as err2:
            return None, f"{reason}; no symbolic form: {err2}"
    except RuntimeError as err:  # a system without a symbolic form
        return None, f"no symbolic form: {str(err).splitlines()[0]}"


def python_systems_reason(scenario: Scenario, meshcat=None) -> str | None:
    """Why a run integrates the Python systems instead of compiling its
    diagram (drake_flex.fastpath), or None when it compiles."""
    if not scenario.fast_path:
        return "fast_path is false"
    if meshcat is not None:
        return "Meshcat draws the arm as it runs (--meshcat, --html)"
    if scenario.payload_change.time is not None:
        return (f"the payload changes at t = {scenario.payload_change.time:g}"
                " s (payload_change)")
    return None


def use_fast_path(scenario: Scenario, meshcat=None) -> bool:
    """Whether a run compiles its diagram: asked for by
    ``scenario.fast_path`` and possible (no Meshcat drawing, which is
    Python, and no payload change, which switches models in time)."""
    return python_systems_reason(scenario, meshcat) is None


def initialize(built: BuiltDiagram, scenario: Scenario, context) -> None:
    """Initial state: the scenario's q, v; prefilter and filter at rest at
    the initial output."""
    plant = built.plant
    plant_context = plant.GetMyMutableContextFromRoot(context)
    ic = scenario.initial_condition
    nq = plant.model.n_q
    q0 = np.zeros(nq)
    v0 = np.zeros(nq)
    q0[: len(ic.q)] = ic.q
    v0[: len(ic.v)] = ic.v
    plant_context.SetContinuousState(np.concatenate([q0, v0]))
    if built.prefilter is not None:
        built.prefilter.set_initial_output(
            built.prefilter.GetMyMutableContextFromRoot(context),
            q0[: plant.model.n_u],
        )
    if built.filter is not None:
        y0 = plant.GetOutputPort("controlled_output").Eval(plant_context)
        built.filter.set_initial_output(
            built.filter.GetMyMutableContextFromRoot(context),
            y0[: plant.model.n_u],
        )

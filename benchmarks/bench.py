#!/usr/bin/env python3
"""The same closed loops, at the same accuracy, side by side in one run.

    python benchmarks/bench.py [--repeats 3] [--out results/bench]
        [--loops rigid2_pd,flex2_dynamic] [--peers casadi,LSODA]
        [--skip-control] [--slow-peers]

Loops: rigid2 + PD with a 10 N m disturbance and saturation at 50 N m;
rigid2 + computed torque tracking r = sin t; flex2 + dynamic control
(K1 = 100, the main command); flex2 + computed torque (table 4-2's
prefiltered step, gains 100); the flex2 + dynamic loop at K1 = 400,
1000 and 1e4 (its filter scaled with the gain: stiffer) and with five
modes, where only the compiled peers run (at K1 = 1e4 only our default
and casadi: Drake's explicit methods and RK45 need about 1e7 evaluations
there, and LSODA had not finished after 6 minutes); and the design rule's
flex2 + dynamic loop (the law integrated once, no filter) at K1 = 1e4,
stiff but clean of rounding (benchmarks/bench_choice.py), with our
default, casadi and LSODA. Each 10 s, accuracy 1e-6.
Peers:

- ours: ``auto``, what a run takes by default where a compiler exists
  (native or casadi by drake_flex.compiled.backends.choice); the default of the
  ratios (the native backend: the loop as generated C in a
  cached shared library, integrating itself by Dormand-Prince 5(4) in
  C inside a discrete Drake system, rtol = atol = accuracy); the same
  library integrated by Drake's Simulator (runge_kutta3, the scenario's
  integrator; also bogacki_shampine3 and runge_kutta5); the casadi
  backend, which needs no compiler (CasADi SX, CVODES BDF with exact
  Jacobians, rtol = atol = accuracy / 10: drake_flex.compiled.backends.casadi);
  the Python systems (``fast_path: false``, runge_kutta3), and with
  ``--slow-peers``
  bogacki_shampine3 on them, whose loggers cut its steps (radau3 and
  radau1, with finite-difference Jacobians, take several seconds on the
  flex2 + dynamic loop and are left out);
- scipy's ``solve_ivp`` (RK45, LSODA; rtol = atol = 1e-6, the tolerances
  of our default) on the same right-hand side: the native fast path's
  compiled C function (LSODA also returning the states on the run's log
  grid, ``t_eval``, as every run of ours does), and for LSODA also the
  Python systems' derivatives (our model functions);
- python-control: each of our systems as a ``NonlinearIOSystem`` block
  (its update and output call the same model code), ``interconnect``,
  ``input_output_response`` (RK45, same tolerances);
- for rigid2, the same loop on Drake's ``MultibodyPlant`` (RK3).

Prints, per loop and peer: median wall time over the repeats (after an
untimed run; a short run repeated until half a second in all), derivative
evaluations, time per evaluation, the peer's time divided by our
default's, and the final state's error: its largest difference from a
reference solution (scipy's RK45 at rtol = atol = 1e-10 on the compiled
C function: errors below about 1e-9 are the reference's own; DOP853 and
Radau at such tolerances take minutes on the stiff flex2 + dynamic
loop; for the stiffer loops the same RK45 in C, reference_state). Also the
CLI's start-up time (``--help``) and the peak memory of one main-command
run. Writes bench.json and bench.md under --out.
"""

import argparse
import copy
import json
import os
from pathlib import Path
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
from pydrake.systems.analysis import SimulatorConfig

from drake_flex.compiled.backends import compile_loop
from drake_flex.diagram import build_diagram
from drake_flex.run import initialize, run, state_owners
from drake_flex.scenario import Scenario, load_scenario
from drake_flex.scenario.catalog import resolve
from drake_flex.simulate import log_times

ROOT = Path(__file__).resolve().parents[1]
RTOL, ATOL = 1e-6, 1e-6
DEFAULT = "ours (default: native, dopri5 in C)"


def loops() -> dict[str, Scenario]:
    pd = Scenario.for_plant("rigid2", "pd")
    pd.disturbance.torque = [10.0, 0.0]
    pd.saturation.enabled = True
    ct = Scenario.for_plant("rigid2", "ct")
    ct.reference.kind = "sine"
    ct.initial_condition.q = [0.0, 0.0]
    dyn = Scenario.for_plant("flex2", "dynamic")
    dyn.n_modes = 2  # the thesis's two modes, as this loop has always had
    # the loop this benchmark has always timed: the earlier dynamic design
    # (K0 = B(0)^-1, the thesis's filter, mu / (2 sqrt(K1))), kept so that
    # its figures and ratios stay comparable; the design rule's filter is
    # stiffer (near 5e5 rad/s) and the default runs the law integrated
    # (benchmarks/bench_main.py times both)
    model = build_diagram(dyn).plant.model
    dyn.dynamic.K0 = np.linalg.inv(
        model.output_gain(np.zeros(model.n_q))).tolist()
    dyn.dynamic.mu = 0.01
    dyn.dynamic.filter_mu = 0.01 / (2.0 * np.sqrt(100.0))
    dyn.dynamic.acceleration = "filter"
    fct = load_scenario(filename=str(resolve("table4-2")))
    fct.ct.kp, fct.ct.kd = [100.0, 100.0], [100.0, 100.0]
    out = {"rigid2_pd": pd, "rigid2_ct_sine": ct, "flex2_dynamic": dyn,
           "flex2_ct": fct}
    # the same design at higher gains (a faster filter: stiffer) and with
    # five modes; compiled peers only (STIFF)
    for k1 in (400.0, 1000.0, 1e4):
        s = copy.deepcopy(dyn)
        s.dynamic.K1 = [k1, k1]
        s.dynamic.filter_mu = 0.01 / (2.0 * np.sqrt(k1))
        out[f"flex2_dynamic_K1_{k1:g}"] = s
    s = copy.deepcopy(dyn)
    s.n_modes = 5
    out["flex2_dynamic_5_modes"] = s
    s = Scenario.for_plant("flex2", "dynamic")  # the design rule
    s.n_modes = 2
    s.dynamic.K1 = [1e4, 1e4]
    out["flex2_rule_K1_10000"] = s
    return out


# loops on which only the compiled peers run (the Python systems and
# python-control would take minutes to hours)
STIFF = ("flex2_dynamic_K1_400", "flex2_dynamic_K1_1000",
         "flex2_dynamic_K1_10000", "flex2_dynamic_5_modes",
         "flex2_rule_K1_10000")


def reference_state(name: str, scenario: Scenario) -> np.ndarray:
    """The final plant state to compare with: scipy's RK45 at rtol = atol
    = 1e-10 on the compiled C function; for the STIFF loops, where that
    takes many minutes in Python, the same method step for step in C
    (our dopri5, drake_flex/dopri5.c, at accuracy 1e-10, 1e-8 for K1 =
    1e4; CVODES at such tolerances resolves the loop's fast components
    and takes longer)."""
    if name not in STIFF:
        return scipy_peer(scenario, "RK45", True, 1e-10, 1e-10)[1]
    s = copy.deepcopy(scenario)
    # K1 = 1e4 at 1e-10 takes over ten minutes even in C: 1e-8 there
    s.simulator_config.accuracy = 1e-8 if name.endswith("10000") else 1e-10
    s.max_steps = 1e12
    return ours(s, True)[1]


# a short run is repeated until its runs take BUDGET s in all (at most
# MAX_REPEATS): on a busy machine one run of 10 ms can take 15
BUDGET, MAX_REPEATS = 0.5, 15


def timed(fn, repeats: int, warm: bool = True):
    """Median wall time of ``fn()`` over at least ``repeats`` calls (more
    while they are short, see BUDGET), after one untimed call with
    ``warm``, and its last result."""
    out = fn() if warm else None
    times = []
    while len(times) < repeats or (sum(times) < BUDGET
                                   and len(times) < MAX_REPEATS):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


RAN = {}  # the backend of ours' last run


def ours(scenario: Scenario, fast: bool, scheme: str | None = None,
         backend: str = "native", integrator: str = "dopri5"):
    """Our run; ``scheme`` None keeps the scenario's Drake integrator
    (runge_kutta3), used unless the native loop integrates itself."""
    s = copy.copy(scenario)
    s.fast_path = fast
    s.fast_path_backend = backend
    s.fast_path_integrator = integrator
    config = scenario.simulator_config
    s.simulator_config = SimulatorConfig(
        integration_scheme=scheme or config.integration_scheme,
        accuracy=config.accuracy, max_step_size=config.max_step_size)
    r = run(s)
    RAN["backend"] = r.metrics["backend"]
    if fast and backend != "auto" and r.metrics["backend"] != backend:
        raise RuntimeError(f"the {backend} backend did not run: "
                           f"{r.metrics.get('fast_path_fallback')}")
    return r.derivative_evaluations, r.signals["state"][1][:, -1]


class Rhs:
    """x' = f(t, x) of a diagram, counting evaluations."""

    def __init__(self, scenario: Scenario, fast: bool) -> None:
        built = build_diagram(scenario)
        initial = built.diagram.CreateDefaultContext()
        initialize(built, scenario, initial)
        self.x0 = initial.get_continuous_state_vector().CopyToVector()
        self.n_plant = 2 * built.plant.model.n_q
        self.plant_offset = _plant_offset(built)
        self.evals = 0
        if fast:  # the native fast path's C function
            f = compile_loop(built.diagram, built.loggers, "native",
                             "drake").derivatives
        else:
            context = initial

            def f(t, x):
                context.SetTime(t)
                context.SetContinuousState(x)
                return built.diagram.EvalTimeDerivatives(
                    context).CopyToVector()
        self.f = f

    def __call__(self, t, x):
        self.evals += 1
        return self.f(t, x)


def _plant_offset(built) -> int:
    """Where the plant's state starts in the diagram's state vector."""
    return state_owners(built.diagram).index(f"{built.plant.get_name()}[0]")


def scipy_peer(scenario: Scenario, method: str, fast: bool,
               rtol: float = RTOL, atol: float = ATOL, grid: bool = False):
    """``solve_ivp``'s final state; with ``grid`` also the states on the
    run's log grid (``t_eval``), which every run of ours returns."""
    from scipy.integrate import solve_ivp

    rhs = Rhs(scenario, fast)
    t_eval = (log_times(scenario.duration, scenario.log_period) if grid
              else None)
    sol = solve_ivp(rhs, (0.0, scenario.duration), rhs.x0, method=method,
                    rtol=rtol, atol=atol, t_eval=t_eval)
    x = sol.y[:, -1]
    o = rhs.plant_offset
    return rhs.evals, x[o:o + rhs.n_plant]


def control_peer(scenario: Scenario):
    """Our systems as python-control blocks, wired by signal names."""
    import control

    built = build_diagram(scenario)
    initial = built.diagram.CreateDefaultContext()
    initialize(built, scenario, initial)
    counter = {"evals": 0}
    blocks, x0 = [], []
    names = {}
    for system in built.diagram.GetSystems():
        if system.get_name().startswith("log_"):
            continue
        blocks.append(_block(control, system, counter))
        names[system.get_name()] = system
        x0.append(system.GetMyContextFromRoot(initial)
                  .get_continuous_state_vector().CopyToVector())
    connections = []
    for (sys_in, port_in), (sys_out, port_out) in \
            built.diagram.connection_map().items():
        if sys_in.get_name().startswith("log_"):
            continue
        n = sys_in.get_input_port(port_in).size()
        connections += [[f"{sys_in.get_name()}.u{int(port_in)}_{i}",
                         f"{sys_out.get_name()}.y{int(port_out)}_{i}"]
                        for i in range(n)]
    plant = built.plant
    nx = 2 * plant.model.n_q
    loop = control.interconnect(
        blocks, connections=connections, inplist=[],
        outlist=[f"plant.y0_{i}" for i in range(nx)])
    T = np.array([0.0, scenario.duration])
    res = control.input_output_response(
        loop, T, 0.0, X0=np.concatenate(x0), solve_ivp_method="RK45",
        solve_ivp_kwargs={"rtol": RTOL, "atol": ATOL})
    return counter["evals"], np.asarray(res.outputs)[:, -1]


def _block(control, system, counter):
    """A NonlinearIOSystem whose update and output are the Drake system's
    (the same model code as our diagram)."""
    context = system.CreateDefaultContext()
    nx = context.num_continuous_states()
    inputs = [system.get_input_port(i) for i in range(system.num_input_ports())]
    outputs = [system.get_output_port(i)
               for i in range(system.num_output_ports())]
    sizes_in = [p.size() for p in inputs]
    splits = np.cumsum(sizes_in)[:-1]

    def load(t, x, u):
        context.SetTime(t)
        if nx:
            context.SetContinuousState(x)
        if inputs:
            for port, value in zip(inputs, np.split(np.asarray(u), splits),
                                   strict=True):
                port.FixValue(context, value)

    def update(t, x, u, params=None):
        counter["evals"] += 1
        load(t, x, u)
        return system.EvalTimeDerivatives(context).CopyToVector()

    def output(t, x, u, params=None):
        load(t, x, u)
        return np.concatenate([p.Eval(context) for p in outputs]) \
            if outputs else np.zeros(0)

    in_names = [f"u{i}_{k}" for i, n in enumerate(sizes_in) for k in range(n)]
    out_names = [f"y{i}_{k}" for i, p in enumerate(outputs)
                 for k in range(p.size())]
    if nx:
        return control.nlsys(update, output, inputs=in_names,
                             outputs=out_names, states=nx,
                             name=system.get_name())
    return control.nlsys(None, output, inputs=in_names, outputs=out_names,
                         name=system.get_name())


def mbp_peer(scenario: Scenario):
    """The same rigid2 loop on Drake's MultibodyPlant (our controller,
    reference, saturation and disturbance blocks)."""
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import Adder, Saturation

    from drake_flex.diagram import add_reference, make_controller, make_plant
    from drake_flex.systems.blocks import StepDisturbance
    from drake_flex.systems.multibody import make_multibody_rigid2

    builder = DiagramBuilder()
    mbp = builder.AddNamedSystem("mbp", make_multibody_rigid2(
        scenario.rigid2))
    controller = builder.AddNamedSystem(
        "controller", make_controller(scenario, make_plant(scenario)))
    reference, _ = add_reference(builder, scenario, {}, 1.0)
    torque = controller.GetOutputPort("actuation")
    if scenario.saturation.enabled:
        limit = np.asarray(scenario.saturation.limit, float)
        sat = builder.AddSystem(Saturation(-limit, limit))
        builder.Connect(torque, sat.get_input_port(0))
        torque = sat.get_output_port(0)
    if any(scenario.disturbance.torque):
        dist = builder.AddSystem(StepDisturbance(scenario.disturbance.torque))
        adder = builder.AddSystem(Adder(2, 2))
        builder.Connect(torque, adder.get_input_port(0))
        builder.Connect(dist.get_output_port(0), adder.get_input_port(1))
        torque = adder.get_output_port(0)
    builder.Connect(torque, mbp.get_actuation_input_port())
    builder.Connect(mbp.get_state_output_port(),
                    controller.GetInputPort("estimated_state"))
    builder.Connect(reference, controller.GetInputPort("reference"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    ctx = mbp.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    mbp.SetPositionsAndVelocities(ctx, np.concatenate([
        scenario.initial_condition.q, scenario.initial_condition.v]))
    simulator.AdvanceTo(scenario.duration)
    return (simulator.get_integrator().get_num_derivative_evaluations(),
            mbp.GetPositionsAndVelocities(ctx))


def startup_and_memory() -> dict:
    script = str(ROOT / "scripts" / "run_diagram.py")
    times = []
    for _ in range(5):
        start = time.perf_counter()
        subprocess.run([sys.executable, script, "--help"], check=True,
                       capture_output=True)
        times.append(time.perf_counter() - start)
    # peak RSS through a small wrapper process: a child forked from this
    # (large) benchmark process would count our pages until its exec
    wrapper = ("import resource, subprocess, sys, time\n"
               "t = time.perf_counter()\n"
               "subprocess.run(sys.argv[1:], check=True, capture_output=True)\n"
               "print(time.perf_counter() - t, resource.getrusage("
               "resource.RUSAGE_CHILDREN).ru_maxrss)")
    res = subprocess.run(
        [sys.executable, "-c", wrapper, sys.executable, script, "--plant",
         "flex2", "--ctrl", "dynamic", "--out", "results/bench_main",
         "--no-plots"], check=True, capture_output=True, text=True,
        env=dict(os.environ, MPLBACKEND="Agg"))
    wall, peak = (float(v) for v in res.stdout.split())
    # the same with an empty cache: the native module is compiled first
    with tempfile.TemporaryDirectory() as cache:
        cold = subprocess.run(
            [sys.executable, "-c", wrapper, sys.executable, script,
             "--plant", "flex2", "--ctrl", "dynamic", "--out",
             "results/bench_main", "--no-plots"], check=True,
            capture_output=True, text=True,
            env=dict(os.environ, MPLBACKEND="Agg", DRAKE_FLEX_CACHE=cache))
    return {"help_median_s": statistics.median(times),
            "main_command_wall_s": wall,
            "main_command_cold_cache_wall_s": float(cold.stdout.split()[0]),
            "main_command_peak_rss_mb": peak / 1024.0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default="results/bench")
    ap.add_argument("--loops", help="comma-separated subset ('none': only "
                    "the start-up and memory figures)")
    ap.add_argument("--peers", help="comma-separated words; only the "
                    "peers whose name contains one of them (e.g. "
                    "'default,casadi')")
    ap.add_argument("--skip-control", action="store_true",
                    help="leave out python-control (the slowest peer)")
    ap.add_argument("--slow-peers", action="store_true",
                    help="add bogacki_shampine3 on the Python systems "
                    "(flex2 + dynamic: 830k evaluations, minutes)")
    args = ap.parse_args()
    chosen = loops()
    if args.loops:
        chosen = {k: v for k, v in chosen.items()
                  if k in args.loops.split(",")}
    results = {}
    for name, scenario in chosen.items():
        reference = reference_state(name, scenario)
        peers = {
            "ours (default: native, dopri5 in C)":
                lambda s=scenario: ours(s, True),
            "ours (auto)":
                lambda s=scenario: ours(s, True, backend="auto",
                                        integrator="auto"),
            "ours (native, Drake runge_kutta3)":
                lambda s=scenario: ours(s, True, integrator="drake"),
            "ours (native, Drake bogacki_shampine3)":
                lambda s=scenario: ours(s, True, "bogacki_shampine3",
                                        integrator="drake"),
            "ours (native, Drake runge_kutta5)":
                lambda s=scenario: ours(s, True, "runge_kutta5",
                                        integrator="drake"),
            "ours (casadi, CVODES; no compiler)":
                lambda s=scenario: ours(s, True, backend="casadi",
                                        integrator="cvodes"),
            "ours (Python systems, Drake runge_kutta3)":
                lambda s=scenario: ours(s, False),
            "scipy RK45 (compiled C rhs)":
                lambda s=scenario: scipy_peer(s, "RK45", True),
            "scipy LSODA (compiled C rhs)":
                lambda s=scenario: scipy_peer(s, "LSODA", True),
            "scipy LSODA (compiled C rhs, log grid)":
                lambda s=scenario: scipy_peer(s, "LSODA", True, grid=True),
            "scipy LSODA (Python rhs)":
                lambda s=scenario: scipy_peer(s, "LSODA", False),
        }
        if name in STIFF:
            peers = {k: v for k, v in peers.items()
                     if "Python" not in k}
        if name == "flex2_dynamic_K1_10000":  # the others take minutes
            peers = {k: v for k, v in peers.items()
                     if k == DEFAULT or "casadi" in k or "auto" in k}
        if name == "flex2_rule_K1_10000":  # Drake's explicit methods and
            peers = {k: v for k, v in peers.items()  # RK45: 4e6 evaluations
                     if "Drake" not in k and "RK45" not in k}
        if args.slow_peers:
            peers["ours (Python systems, Drake bogacki_shampine3)"] = \
                lambda s=scenario: ours(s, False, "bogacki_shampine3")
        if not args.skip_control and name not in STIFF:
            peers["python-control interconnect"] = \
                lambda s=scenario: control_peer(s)
        if name.startswith("rigid2"):
            peers["MultibodyPlant (RK3)"] = lambda s=scenario: mbp_peer(s)
        if args.peers:
            peers = {k: v for k, v in peers.items() if k == DEFAULT or any(
                word in k for word in args.peers.split(","))}
        rows = {}
        for peer, fn in peers.items():
            slow = "control" in peer or "Python" in peer
            try:
                wall, (evals, x) = timed(fn, 1 if slow else args.repeats,
                                         warm=not slow)
            except Exception as err:  # a peer that fails is reported
                rows[peer] = {"error": str(err).splitlines()[0][:120]}
                print(f"{name:15} {peer:42} failed: {rows[peer]['error']}",
                      flush=True)
                continue
            if peer == "ours (auto)":
                peer = f"ours (auto: {RAN['backend']})"
            rows[peer] = {"wall_s": wall, "evals": int(evals),
                          "us_per_eval": 1e6 * wall / max(evals, 1),
                          "x_final": np.asarray(x, float).tolist()}
            rows[peer]["final_state_error"] = float(np.max(np.abs(
                np.asarray(x) - reference)))
            print(f"{name:15} {peer:42} {wall:8.3f} s {evals:8d} evals "
                  f"{rows[peer]['us_per_eval']:7.1f} us/eval  "
                  f"error {rows[peer]['final_state_error']:.1e}",
                  flush=True)
        base = rows[DEFAULT]["wall_s"]
        for row in rows.values():
            if "wall_s" in row:
                row["ratio_to_default"] = row["wall_s"] / base
        results[name] = rows
    results["startup"] = startup_and_memory()
    print(json.dumps(results["startup"]))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench.json").write_text(json.dumps(results, indent=1))
    (out / "bench.md").write_text("\n".join(markdown(results)) + "\n")
    print(f"wrote {out}/bench.json and {out}/bench.md")


def markdown(results: dict) -> list[str]:
    lines = ["| loop | peer | wall [s] | evaluations | us/eval | "
             "ratio to our default | final-state error |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for name, rows in results.items():
        if name == "startup":
            continue
        for peer, row in rows.items():
            if "error" in row:
                lines.append(f"| {name} | {peer} | failed: {row['error']} "
                             "| | | | |")
                continue
            lines.append(
                f"| {name} | {peer} | {row['wall_s']:.3f} | {row['evals']} "
                f"| {row['us_per_eval']:.1f} | "
                f"{row['ratio_to_default']:.2f} | "
                f"{row['final_state_error']:.1e} |")
    s = results["startup"]
    lines += ["", f"CLI start-up (`run_diagram.py --help`, median of 5): "
              f"{s['help_median_s']:.2f} s. Main command "
              f"(`--plant flex2 --ctrl dynamic --no-plots`): "
              f"{s['main_command_wall_s']:.2f} s wall, peak RSS "
              f"{s['main_command_peak_rss_mb']:.0f} MB; with an empty "
              f"native-module cache (compiler run first) "
              f"{s['main_command_cold_cache_wall_s']:.2f} s."]
    return lines


if __name__ == "__main__":
    main()

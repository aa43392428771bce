"""The command line: ``run_diagram.py`` and the ``drake-flex`` entry point.

Exit status: 0 when the run reached its final time, 2 for bad input (one
line on stderr, no traceback, nothing written), 3 when the run diverged and
was stopped (its outputs up to that time are still written).
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
import re
import sys

from pydrake.common.yaml import yaml_load_typed

from drake_flex.errors import first_line
from drake_flex.scenario import (
    CONTROLLERS,
    INITIAL_CONDITIONS,
    PLANTS,
    Scenario,
    thesis_ct_gains,
)

EXIT_OK, EXIT_BAD_INPUT, EXIT_DIVERGED = 0, 2, 3


class BadInput(Exception):
    """Invalid user input; the message is one line."""


def require_writable(folder: Path, what: str, create: bool = False) -> None:
    """BadInput naming ``what`` when files cannot be written in ``folder``
    (created only with ``create``: a command refused later leaves no empty
    folder)."""
    from drake_flex.outputs import check_writable

    try:
        check_writable(folder, create)
    except OSError as err:
        raise BadInput(f"{what} is not writable: "
                       f"{err.strerror or err}") from None


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, no usage dump
        raise BadInput(message)


def build_parser() -> argparse.ArgumentParser:
    """The CLI's argument parser (every default None = 'not given')."""
    p = _Parser(
        prog="run_diagram.py",
        description="Simulate an arm under a controller and write logs, "
        "metrics and plots.",
    )
    p.add_argument("--plant", choices=PLANTS, help="plant (default rigid2)")
    p.add_argument("--ctrl", choices=CONTROLLERS, help="controller "
                   "(default pd)")
    p.add_argument("--scenario", metavar="FILE", help="YAML scenario file, "
                   "or the name of a shipped one (see --list)")
    p.add_argument("--list", action="store_true", help="list the shipped "
                   "scenarios, one line each, and exit")
    p.add_argument("--set", metavar="KEY=VALUE", action="append",
                   default=[], help="override a scenario field, e.g. "
                   "pd.kp=[400,400] (repeatable)")
    p.add_argument("--duration", type=float, help="simulated time [s] "
                   "(default 10)")
    p.add_argument("--out", metavar="DIR", help="output folder (default "
                   "results/<scenario name>, or results/<plant>_<ctrl>); "
                   "new, empty, or an earlier run of the same scenario")
    p.add_argument("--ic", choices=sorted(INITIAL_CONDITIONS),
                   help="thesis initial condition set (default I)")
    p.add_argument("--reference", choices=("step", "sine"),
                   help="step to the target (default) or r = sin t")
    p.add_argument("--disturbance", type=float, metavar="TAU",
                   help="constant torque on joint 1 [N m] (thesis: 10)")
    p.add_argument("--disturbance-start", type=float, metavar="T",
                   help="time the disturbance switches on [s] (default 0)")
    p.add_argument("--saturation", type=float, nargs="?", const=50.0,
                   metavar="LIMIT", help="saturate torques at +-LIMIT "
                   "[N m] (default 50 when given)")
    p.add_argument("--kp", metavar="K", help="proportional gain, one value "
                   "or one per joint (comma separated)")
    p.add_argument("--kd", metavar="K", help="derivative gain, likewise")
    p.add_argument("--T", type=float, dest="design_T", metavar="T",
                   help="ct: thesis design with prefilter time constant T "
                   "(lambda = 10/T, xi = 0.7); default T = 0.5")
    p.add_argument("--K", metavar="K", help="loc: the gain pair (K1, K2), "
                   "read as k = D(q) diag(K) (default 100,200)")
    p.add_argument("--K1", metavar="K", help="dynamic: K1, one value or one "
                   "per joint (default 40 on rigid2, 100 on flex1 and flex2)")
    p.add_argument("--mu", type=float, help="dynamic: the fast time scale "
                   "mu (default: the design rule, 0.01 or less on flexible "
                   "arms; see --poles)")
    p.add_argument("--acceleration", choices=("filter", "exact"),
                   help="dynamic: ydd from a differentiating filter "
                   "(default) or the plant's exact acceleration")
    p.add_argument("--no-prefilter", action="store_true",
                   help="ct: feed the step to the law directly")
    p.add_argument("--gravity", type=float, metavar="G",
                   help="gravity along -Y [m/s^2] (default 0)")
    p.add_argument("--gravity-compensation", action="store_true",
                   help="pd: add g(q) to the law (thesis 3.9)")
    p.add_argument("--n-modes", type=int, help="flex1, flex2: assumed "
                   "modes of the flexible link (default 2)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNGs")
    p.add_argument("--meshcat-host", default="localhost", metavar="HOST",
                   help="the address Meshcat listens on with --meshcat or "
                   "--html (default localhost; 0.0.0.0 opens it on every "
                   "interface, as a container needs)")
    p.add_argument("--poles", nargs="?", const="final",
                   choices=("final", "start"), help="print the closed "
                   "loop linearised by Drake about the step's final "
                   "equilibrium (or the start): slow, fast and internal "
                   "poles beside the reference model's, and the dynamic "
                   "controller's design; no simulation")
    p.add_argument("--meshcat", action="store_true", help="animate the arm "
                   "live in Meshcat (real time; the URL is printed)")
    p.add_argument("--html", metavar="FILE", help="save a self-contained "
                   "Meshcat recording of the run (StaticHtml) to FILE")
    return p


def _gains(text: str, n: int, flag: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise BadInput(f"{flag} must be numbers separated by commas, "
                       f"got {text!r}") from None
    if len(values) == 1:
        values = values * n
    if len(values) != n:
        raise BadInput(f"{flag} takes 1 or {n} values, got {len(values)}")
    return values


def _one_value(text: str, item: str) -> str:
    """``text`` as exactly one YAML value, re-emitted in flow style with
    every string quoted (null, booleans and numbers plain), so that no
    value can add keys to the scenario
    (``--set "duration=0.2, plant: flex2"``)."""
    import json

    import yaml

    if not text:
        return '""'
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as err:
        raise BadInput(f"--set {item}: the value must be one YAML value "
                       f"({str(err).splitlines()[0]})") from None

    def emit(n) -> str:
        if isinstance(n, yaml.SequenceNode):
            return "[" + ", ".join(emit(v) for v in n.value) + "]"
        if isinstance(n, yaml.MappingNode):
            return "{" + ", ".join(f"{emit(k)}: {emit(v)}"
                                   for k, v in n.value) + "}"
        if n.tag.endswith((":null", ":bool", ":int", ":float")):
            return n.value or "null"  # plain: no ',' or ': ' in them
        return json.dumps(n.value)

    return emit(node)


def apply_override(scenario: Scenario, item: str) -> Scenario:
    """Apply one ``dotted.key=value`` (value in YAML) to the scenario."""
    key, sep, value = item.partition("=")
    if not sep or not key.strip():
        raise BadInput(f"--set takes KEY=VALUE, got {item!r}")
    parts = key.strip().split(".")
    if not all(re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", p) for p in parts):
        raise BadInput(f"--set {key.strip()!r}: a key is dotted names "
                       "(letters, digits, _)")
    text = _one_value(value.strip(), item)
    for part in reversed(parts):
        text = f"{{{part}: {text}}}"
    try:
        return yaml_load_typed(
            schema=Scenario, data=text, defaults=scenario,
            retain_map_defaults=True,
        )
    except Exception as err:  # Drake raises RuntimeError for schema errors
        raise BadInput(f"--set {item}: {first_line(err)}") from None


def scenario_from_args(args) -> Scenario:
    """The scenario a command line asks for (file, then flags, then --set)."""
    if args.scenario is not None and not args.scenario.strip():
        raise BadInput("--scenario is empty: name a scenario file or a "
                       "shipped scenario (see --list)")
    if args.scenario:
        from drake_flex.catalog import load_named

        try:
            scenario = load_named(args.scenario)
        except ValueError as err:
            raise BadInput(f"--scenario {args.scenario}: {err}") from None
    else:
        scenario = Scenario.for_plant(args.plant or "rigid2",
                                      args.ctrl or "pd")
    if args.plant and args.plant != scenario.plant:
        scenario.plant = args.plant
    if args.ctrl:
        scenario.controller = args.ctrl
    n = scenario.num_joints()
    if args.duration is not None:
        if not (math.isfinite(args.duration) and args.duration > 0):
            raise BadInput(f"--duration must be > 0 s, got {args.duration}")
        scenario.duration = args.duration
    if args.ic:
        if scenario.plant != "rigid2":
            raise BadInput("--ic selects the thesis's rigid2 initial "
                           "conditions; use --set initial_condition.q=[...]")
        scenario.initial_condition.q = list(INITIAL_CONDITIONS[args.ic])
        scenario.initial_condition.v = [0.0] * n
    if args.reference:
        scenario.reference.kind = args.reference
    if args.disturbance is not None:
        scenario.disturbance.torque = [args.disturbance] + [0.0] * (n - 1)
    if args.disturbance_start is not None:
        scenario.disturbance.start_time = args.disturbance_start
    if args.saturation is not None:
        if not args.saturation > 0:
            raise BadInput(f"--saturation must be > 0 N m, "
                           f"got {args.saturation}")
        scenario.saturation.enabled = True
        scenario.saturation.limit = [args.saturation] * n
    if args.n_modes is not None:
        scenario.n_modes = args.n_modes
    if args.gravity is not None:
        scenario.plant_params().gravity = args.gravity
    if args.gravity_compensation:
        scenario.pd.gravity_compensation = True
    if scenario.controller == "ct":
        _apply_ct_design(scenario, args, n)
    gains = {"pd": scenario.pd, "ct": scenario.ct}.get(scenario.controller)
    for flag, value in (("--kp", args.kp), ("--kd", args.kd)):
        if value is not None:
            if gains is None:
                raise BadInput(f"{flag} is for --ctrl pd or ct; use --K "
                               "(loc) or --K1 (dynamic)")
            setattr(gains, flag[2:], _gains(value, n, flag))
    if args.K is not None:
        scenario.loc.K = _gains(args.K, n, "--K")
    if args.K1 is not None and scenario.controller == "loc":
        raise BadInput("--K1 is for --ctrl dynamic or rigid-dynamic")
    if args.K1 is not None:
        scenario.dynamic.K1 = _gains(args.K1, n, "--K1")
    if args.mu is not None:
        scenario.dynamic.mu = args.mu
    if args.acceleration is not None:
        scenario.dynamic.acceleration = args.acceleration
    for item in args.set:
        scenario = apply_override(scenario, item)
    try:
        scenario.validate()
    except ValueError as err:
        raise BadInput(str(err)) from None
    _check_log_memory(scenario)
    return scenario


def _check_log_memory(scenario: Scenario) -> None:
    """BadInput when the run's logs could not fit in half of this machine's
    memory (every logged channel, 8 bytes per sample)."""
    samples = scenario.duration / scenario.log_period + 1.0
    n = scenario.num_joints()
    n_q = n + (scenario.n_modes if scenario.plant != "rigid2" else 0)
    channels = 4 * n_q + 10 * n + 8  # state, outputs, tip, torques, ...
    need = samples * channels * 8.0
    try:
        have = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError):
        return
    if need > 0.5 * have:
        raise BadInput(
            f"the logs of {samples:.3g} samples (duration / log_period = "
            f"{scenario.duration:g} / {scenario.log_period:g} s) would need "
            f"about {need / 2**30:.3g} GiB, more than half of this "
            f"machine's {have / 2**30:.3g} GiB: raise log_period or shorten "
            "the run")


def _apply_ct_design(scenario: Scenario, args, n: int) -> None:
    """Thesis section 3.2.1: a step goes through the prefilter of time
    constant T and the loop is ten times faster. Without a scenario file the
    default is design (b), T = 0.5; --T picks another design."""
    prefilter = scenario.reference.prefilter
    if args.design_T is not None:
        if not (math.isfinite(args.design_T) and args.design_T > 0):
            raise BadInput(f"--T must be > 0 s, got {args.design_T}")
        try:
            kp, kd = thesis_ct_gains(args.design_T)
        except OverflowError:
            kp = math.inf
        if not math.isfinite(kp):
            raise BadInput(f"--T {args.design_T:g} s gives gains (Kp = "
                           "(10/T)^2) beyond floating point; take T >= "
                           "1e-150 s")
        scenario.ct.kp, scenario.ct.kd = [kp] * n, [kd] * n
        prefilter.T = args.design_T
        prefilter.enabled = True
    elif not args.scenario:
        prefilter.enabled = True
    if args.no_prefilter or scenario.reference.kind == "sine":
        prefilter.enabled = False


def format_summary(metrics: dict, out: Path) -> str:
    """A short table of the run's metrics."""
    status = "stable" if metrics["stable"] else "UNSTABLE"
    backend = metrics.get("backend", "python")
    scheme = metrics.get("integrator", {}).get("scheme")
    path = f"{backend} {'systems' if backend == 'python' else 'fast path'}"
    if scheme:  # the loop integrated itself
        path += f", {scheme.split(' ')[0]} in C"
    lines = [
        f"{metrics['plant']} + {metrics['ctrl']}: {status}, "
        f"t_final = {metrics['t_final']:.3f} s ({path})",
    ]
    if metrics.get("fast_path_fallback"):
        lines.append(f"note: {metrics['fast_path_fallback']}")
    for warning in metrics.get("warnings", []):
        lines.append(f"warning: {warning}")
    if "diverged_at" in metrics:
        lines.append(f"diverged at t = {metrics['diverged_at']:.4g} s: "
                     f"{metrics['reason']}")
    lines.append(f"{'output':>8} {'t_s [s]':>11} {'r - y [rad]':>12} "
                 f"{'r - tip [rad]':>13} {'|tau| [N m]':>11}")
    track = metrics.get("tracking_error_bound")
    settled = metrics.get("settled")
    for i, err in enumerate(metrics["final_error"]):
        ts = metrics["settling_time"][i]
        ts_text = f"{ts:11.3f}" if ts is not None else f"{'-':>11}"
        if ts is not None and settled is not None and not settled[i]:
            ts_text = f"{'not settled':>11}"
        lines.append(
            f"{i + 1:>8} {ts_text} {err:12.4e} "
            f"{metrics['tip_error'][i]:13.4e} "
            f"{metrics['max_abs_torque'][i]:11.3f}"
        )
    if track:
        lines.append("tracking error bound after 5 s: " + ", ".join(
            f"{v:.4e}" for v in track if v is not None))
    lines.append(f"outputs in {out}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Parse, run, write outputs, print the summary; return the exit code."""
    prog = "run_diagram.py"
    try:
        args = build_parser().parse_args(argv)
        if args.list:
            from drake_flex.catalog import listing

            print("\n".join(listing()))
            return EXIT_OK
        scenario = scenario_from_args(args)
        if args.poles:
            return _print_poles(scenario, args.poles, prog)
        name = run_name(args, scenario)
        out = Path(args.out or f"results/{name}")
        if args.html and Path(args.html).is_dir():
            raise BadInput(f"--html {args.html} is a folder; name the file "
                           "to write")
        if args.html:
            require_writable(Path(args.html).resolve().parent,
                             f"--html {args.html}: the folder")
        meshcat = _meshcat(args)
        require_writable(out, f"--out {out}")
        _claim(out, name)
    except BadInput as err:
        print(f"{prog}: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT

    from drake_flex.outputs import write_outputs
    from drake_flex.run import run

    try:
        result = run(scenario, meshcat=meshcat,
                     realtime_rate=1.0 if args.meshcat else None)
    except ValueError as err:  # a law refusing its model (e.g. alpha*)
        print(f"{prog}: error: {first_line(err)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    write_outputs(result, out, plots=not args.no_plots, name=name)
    print(format_summary(result.metrics, out))
    if args.html:
        from drake_flex.outputs import write_text

        write_text(Path(args.html), meshcat.StaticHtml())
        print(f"Meshcat recording in {args.html}")
    if args.meshcat:
        print(f"Meshcat: {meshcat.web_url()} (replay with its Animation "
              "controls)")
        if sys.stdin.isatty():
            input("press Enter to quit ")
    return EXIT_DIVERGED if result.diverged else EXIT_OK


def run_name(args, scenario: Scenario) -> str:
    """A run's name (its default folder, results/NAME): the scenario
    file's name, the name of the run whose saved ``scenario.yaml`` it is,
    or plant_ctrl."""
    if args.scenario:
        path = Path(args.scenario)
        if path.name == "scenario.yaml":
            from drake_flex.outputs import run_marker

            marker = run_marker(path.parent)
            if marker is not None:
                return str(marker["name"])
        return path.stem
    return f"{scenario.plant}_{scenario.controller}"


def _claim(out: Path, name: str) -> None:
    """BadInput unless ``out`` may take the run called ``name``."""
    from drake_flex.outputs import OutputConflict, claim_folder

    try:
        claim_folder(out, name)
    except OutputConflict as err:
        raise BadInput(f"--out: {err}") from None


def _print_poles(scenario: Scenario, about: str, prog: str) -> int:
    """``--poles``: the linearised closed loop's report, exit 0."""
    from drake_flex.analysis.report import format_poles

    try:
        print(format_poles(scenario, about))
    except ValueError as err:
        raise BadInput(f"--poles: {first_line(err)}") from None
    return EXIT_OK


def _meshcat(args):
    """The Meshcat instance --meshcat or --html need, or None."""
    if not (args.meshcat or args.html):
        return None
    try:
        from drake_flex.visualization import start_meshcat

        return start_meshcat(args.meshcat_host)
    except Exception as err:  # e.g. DRAKE_ALLOW_NETWORK forbids it
        flag = "--meshcat" if args.meshcat else "--html"
        raise BadInput(f"{flag}: Meshcat cannot start here: "
                       f"{first_line(err)}") from None


if __name__ == "__main__":
    sys.exit(main())

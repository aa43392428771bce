#!/usr/bin/env python3
"""The dynamic law designed at a sample period: per arm, rate and motor,
the mu the rule chooses, whether the sampled loop on the beam refined to
12 modes at the damping floor keeps 6 dB and 30 degrees at every actuator
input, and its worst margins; with ``--run``, each design run on that
refined, lightly damped beam (the law on its default modes) and compared
with its reference model.

    python scripts/sampled_design.py [--plants flex1,flex2]
        [--rates 1000,500] [--delay 1] [--reflected 0,2.1e-3] [--geared]
        [--acceleration none] [--floors 0.005] [--n-modes N] [--run]
        [--step 1.0] [--law-at-floor] [--inductances 0,8.23e-5]
        [--sensors]

``--reflected``: a DC motor on every joint whose rotor's inertia J_m G^2
takes each value [kg m^2] (0: ideal torque; as scripts/motor_effect.py).
``--geared``: instead, the geared motor of diagrams/flex2_geared_1khz.yaml
(J_m G^2 = 0.026 kg m^2). ``--inductances``: the motors' armature
inductances [H] to try (the torque lag L / R the rules judge their loops
behind, drake_flex.systems.controllers.actuator_lag).
``--acceleration filter``: the law with the thesis's differentiating
filter instead of integrated once;
``--acceleration ct``: computed torque at its defaults instead (its
margins checked at the period, drake_flex.systems.controllers.ct_sampled).
``--floors``: the modal damping floors (design.damping_floor) the designs
must survive, and the refined beam's damping in the runs.
``--law-at-floor``: the law's own model damped at the floor too (its
beams' damping_ratios), not at its nominal damping: computed torque
cancels the damping its model has.
``--sensors``: the law reads 4096-count encoders and a root strain gauge
per flexible link through the observer (sensors.kind measured), and the
rule judges that loop on the beam at 1, 2 and 4 times the floor
(drake_flex.systems.controllers.design_observed).
Rate 0 is the continuous design (the continuous rule's mu and filter,
no search), its loop on the refined beam read at a period of 1e-5 s
with no delay (CONTINUOUS_H: the zero-order hold's lag there is below
0.1 degree up to 300 rad/s).
``--run`` prints the settling time t_s against the reference model's and
the largest |y - y_m| after the reference model has settled, per radian
of the step ``--step`` (1 rad; a small one shows the linear loop's).
"""

import argparse
import dataclasses
import math
import sys

import numpy as np

from drake_flex.analysis.closed_loop import (
    reference_model_deviation,
    reference_model_response,
)
from drake_flex.base import interrupts
from drake_flex.diagram import build_diagram
from drake_flex.run import run
from drake_flex.scenario import load_scenario
from drake_flex.scenario.catalog import load_named

NAME = "sampled_design.py"


CONTINUOUS_H = 1.0e-5  # the continuous design's loop read at this period
GEARED = "flex2_geared_1khz"  # the shipped scenario whose motor --geared takes


def geared_motor(inductance: float = 0.0) -> str:
    """The actuators section of the geared scenario, as scenario text,
    its motors' armature ``inductance`` [H] set."""
    motor = dataclasses.replace(load_named(GEARED).actuators.motor,
                                inductance=inductance)
    fields = ", ".join(f"{f.name}: {getattr(motor, f.name)!r}"
                       for f in dataclasses.fields(motor))
    return f"actuators: {{kind: dc_motor, motor: {{{fields}}}}}\n"


def beams(plant: str, floor: float) -> str:
    """Every flexible link's beam at the damping ``floor``, as YAML."""
    names = [f.name for f in dataclasses.fields(
        load_scenario(data=f"plant: {plant}").plant_params())
        if f.name.startswith("beam")]
    return ", ".join(f"{name}: {{damping_ratios: [{floor!r}]}}"
                     for name in names)


def scenario_text(plant: str, rate: float, delay: int, reflected,
                  n_modes: int | None, refined: bool,
                  acceleration: str = "none", floor: float = 0.005,
                  step: float = 1.0, law_at_floor: bool = False,
                  inductance: float = 0.0, sensors: bool = False) -> str:
    law = ("controller: ct\n" if acceleration == "ct" else
           f"controller: dynamic\ndynamic: {{acceleration: {acceleration}}}\n")
    text = f"plant: {plant}\n{law}design: {{damping_floor: {floor!r}}}\n"
    if law_at_floor and not refined:  # the law's model damped at the floor
        text += f"{plant}: {{{beams(plant, floor)}}}\n"
    if rate > 0.0:
        text += (f"control: {{sample_period: {1.0 / rate!r}, "
                 f"delay_periods: {delay}}}\n")
    if n_modes is not None and not refined:
        text += f"n_modes: {n_modes}\n"
    if sensors:
        text += "sensors: {kind: measured}\n"
    if reflected == "geared":
        text += geared_motor(inductance)
    elif reflected > 0.0:
        text += ("actuators:\n  kind: dc_motor\n  motor:\n"
                 f"    rotor_inertia: {reflected / 70.0**2!r}\n"
                 f"    inductance: {inductance!r}\n")
    if refined:  # the plant refined and lightly damped, the law as before
        law_modes = n_modes or load_scenario(data=f"plant: {plant}").n_modes
        text += (f"n_modes: 12\nmodel_error: {{n_modes: {law_modes}}}\n"
                 f"{plant}: {{{beams(plant, floor)}}}\n"
                 "duration: 8.0\n")
        joints = len(load_scenario(data=f"plant: {plant}").reference.target)
        text += f"reference: {{target: {[float(step)] * joints}}}\n"
    return text


def numbers(text: str, name: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v]
    except ValueError:
        values = []
    if not values or any(not (math.isfinite(v) and v >= 0) for v in values):
        raise ValueError(f"--{name} must be numbers >= 0, comma separated")
    return values


def continuous_check(law, floor: float):
    """The continuous design's margins and deviation on the refined beam
    at ``floor`` (module doc: its loop read at CONTINUOUS_H)."""
    from drake_flex.systems.controllers import design_sampled as ds
    from drake_flex.systems.controllers.ct_sampled import check_ct
    from drake_flex.systems.controllers.design_loop import refined

    if not hasattr(law, "design") or not hasattr(law.design, "mu"):
        return check_ct(law, CONTINUOUS_H, 0, floor)
    return ds.design_mu(law.design, refined(law.model), CONTINUOUS_H, 0,
                        floor, search=False,
                        acceleration=law.acceleration)[1]


def run_row(text: str, step: float = 1.0) -> str:
    """t_s and the largest |y - y_m| per rad of step after y_m settles."""
    result = run(load_scenario(data=text))
    t = result.signals["controlled_output"][0]
    r = np.ones_like(t)
    target = reference_model_response(t, r, 0 * r, 0.0, 0.0)
    t_m = t[np.flatnonzero(np.abs(target - 1.0) > 0.02)[-1] + 1]
    t_s = result.metrics["settling_time"][0]
    deviation = max(reference_model_deviation(result, after=t_m)) / step
    return (f" t_s {t_s:.3f} s (model {t_m:.3f} s), |y - y_m| "
            f"{deviation:.2e} per rad")


@interrupts.entry_point(NAME)
def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--plants", default="flex1,flex2")
    p.add_argument("--rates", default="1000,500")
    p.add_argument("--delay", type=int, default=1, choices=(0, 1))
    p.add_argument("--reflected", default="0,2.1e-3")
    p.add_argument("--geared", action="store_true")
    p.add_argument("--acceleration", choices=("none", "filter", "ct"),
                   default="none")
    p.add_argument("--floors", default="0.005")
    p.add_argument("--n-modes", type=int, default=None)
    p.add_argument("--run", action="store_true")
    p.add_argument("--step", type=float, default=1.0)
    p.add_argument("--law-at-floor", action="store_true")
    p.add_argument("--inductances", default="0")
    p.add_argument("--sensors", action="store_true")
    args = p.parse_args(argv)
    try:
        rates = numbers(args.rates, "rates")
        reflected = (["geared"] if args.geared
                     else numbers(args.reflected, "reflected"))
        floors = numbers(args.floors, "floors")
        inductances = numbers(args.inductances, "inductances")
        if any(L < 0 for L in inductances):
            raise ValueError("--inductances must be >= 0 H")
        if any(rate < 0 for rate in rates):
            raise ValueError("--rates must be >= 0 Hz (0: continuous)")
        if args.sensors and 0.0 in rates:
            raise ValueError("--sensors needs rates > 0 (a digital law "
                             "reads the sensors)")
        if any(f >= 1.0 for f in floors):
            raise ValueError("--floors must be damping ratios in [0, 1)")
        if not (math.isfinite(args.step) and 0.0 < args.step <= 3.0):
            raise ValueError("--step must be a step in (0, 3] rad")
    except ValueError as err:
        print(f"{NAME}: error: {err}", file=sys.stderr)
        return 2
    rows = [(plant, rate, J, floor, L)
            for plant in [x for x in args.plants.split(",") if x]
            for rate in rates for J in reflected for floor in floors
            for L in (inductances if J == "geared" or J > 0 else [0.0])]
    for plant, rate, J, floor, L in rows:
        text = scenario_text(plant, rate, args.delay, J, args.n_modes,
                             False, args.acceleration, floor,
                             law_at_floor=args.law_at_floor, inductance=L,
                             sensors=args.sensors)
        try:
            law = build_diagram(load_scenario(data=text)).controller
        except ValueError as err:
            print(f"{NAME}: error: {str(err).splitlines()[0]}",
                  file=sys.stderr)
            return 2
        found = (law.design.sampled if rate > 0.0
                 else continuous_check(law, floor))
        m = found.margins
        motor = f"J_m G^2 {J:7.3g}" if J != "geared" else "geared motor"
        if L > 0.0:
            motor += f" ({1e3 * L:g} mH)"
        what = (f"mu {law.mu:.3g} s" if hasattr(law, "mu")
                else "computed torque")
        where = f"{rate:6g} Hz" if rate > 0.0 else "continuous"
        line = (f"{plant:6} {where} {motor}, {100 * floor:g}%: "
                f"{what}, "
                f"{'realised' if found.realised else 'NOT realised'}")
        if m is not None:
            line += (f", {np.min(m.gain_db):.1f} dB, "
                     f"{np.min(m.phase_deg):.1f} deg")
        if found.fastest_Td is not None:
            line += f", fastest Td {found.fastest_Td:.2f} s"
        if args.run and found.realised:
            line += run_row(scenario_text(
                plant, rate, args.delay, J, args.n_modes, True,
                args.acceleration, floor, args.step, inductance=L,
                sensors=args.sensors), args.step)
        print(line, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

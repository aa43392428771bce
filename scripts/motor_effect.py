#!/usr/bin/env python3
"""What a geared motor does to the dynamic design: lambda = eig(B K0),
the fast time scale mu and the fast loop's ringing frequency
sqrt(K1 lambda) / mu, per arm, with ideal torque and with a DC motor on
every joint whose rotor's inertia J_m G^2 joins the mass matrix.

    python scripts/motor_effect.py [--plants flex1,flex2] [--K1 100]
        [--reflected 0,2.1e-3,0.02,0.2]

The motor is the SRV02 of drake_flex.models.motor with its rotor inertia
scaled so that J_m G^2 takes each ``--reflected`` value [kg m^2] (0: the
ideal actuator); the design rule runs on the arm as the motors make it.
"""

import argparse
import math
import sys

import numpy as np

from drake_flex.base import interrupts
from drake_flex.diagram import build_diagram
from drake_flex.scenario import load_scenario


def design_for(plant: str, K1: float, reflected: float):
    """The dynamic controller's design on ``plant`` with a reflected
    rotor inertia ``reflected`` on every joint (0: ideal torque)."""
    text = f"plant: {plant}\ncontroller: dynamic\ndynamic: {{K1: {K1}}}\n"
    if reflected > 0.0:
        text += ("actuators:\n  kind: dc_motor\n  motor:\n"
                 f"    rotor_inertia: {reflected / 70.0**2!r}\n")
    built = build_diagram(load_scenario(data=text))
    return built.controller.design, built.plant.model


@interrupts.entry_point("motor_effect.py")
def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--plants", default="flex1,flex2")
    p.add_argument("--K1", type=float, default=100.0)
    p.add_argument("--reflected", default="0,2.1e-3,0.02,0.2")
    args = p.parse_args(argv)
    try:
        values = [float(v) for v in args.reflected.split(",") if v]
    except ValueError:
        values = []
    if not values or any(not (math.isfinite(v) and v >= 0) for v in values):
        print("motor_effect.py: error: --reflected must be numbers >= 0 "
              "[kg m^2], comma separated", file=sys.stderr)
        return 2
    if not (math.isfinite(args.K1) and args.K1 > 0):
        print(f"motor_effect.py: error: --K1 must be > 0, got {args.K1}",
              file=sys.stderr)
        return 2
    print(f"{'arm':6} {'J_m G^2':>9} {'M_jj':>22} {'lambda':>20} "
          f"{'mu':>8} {'fast [rad/s]':>13}")
    for plant in [x for x in args.plants.split(",") if x]:
        for reflected in values:
            try:
                design, model = design_for(plant, args.K1, reflected)
            except ValueError as err:
                print(f"motor_effect.py: error: {str(err).splitlines()[0]}",
                      file=sys.stderr)
                return 2
            lam = np.sort(np.real(design.lam))
            Mjj = np.diag(np.asarray(design.K0, float))
            fast = math.sqrt(float(np.max(design.K1)) * lam[-1]) / design.mu
            print(f"{plant:6} {reflected:9.3g} "
                  f"{np.array2string(Mjj, precision=4):>22} "
                  f"{np.array2string(lam, precision=4):>20} "
                  f"{design.mu:8.4g} {fast:13.4g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

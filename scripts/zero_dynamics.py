#!/usr/bin/env python3
"""alpha* of flex1 and flex2 for 1-5 modes, with and without payload, and a
plot of the zero-dynamics eigenvalues against alpha (design 3.5).

    python scripts/zero_dynamics.py [--out results/zero_dynamics]
"""

import argparse
from pathlib import Path
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drake_flex.analysis import (  # noqa: E402
    alpha_star,
    zero_dynamics_eigenvalues,
)
from drake_flex.app.run_folder import unwritable  # noqa: E402
from drake_flex.base.errors import excerpt  # noqa: E402
from drake_flex.models.flex1 import FlexibleLinkModel  # noqa: E402
from drake_flex.models.flex2 import RigidFlexibleTwoLinkModel  # noqa: E402
from drake_flex.models.params import (  # noqa: E402
    BeamParams,
    FlexibleLinkParams,
    RigidFlexibleParams,
)


def models(plant: str, payload: bool, n: int):
    if plant == "flex1":
        beam = BeamParams(payload_mass=0.5 if payload else 0.0,
                          payload_inertia=0.005 if payload else 0.0)
        return FlexibleLinkModel(FlexibleLinkParams(beam=beam), n)
    p = RigidFlexibleParams()
    if not payload:
        p.beam.payload_mass = p.beam.payload_inertia = 0.0
    return RigidFlexibleTwoLinkModel(p, n)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0].replace("\n", " "))
    ap.add_argument("--out", default="results/zero_dynamics", metavar="DIR",
                    help="folder for zero_dynamics.png (default "
                    "results/zero_dynamics)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    why = unwritable(out, f"--out {excerpt(out)}", create=True)
    if why is not None:
        print(f"zero_dynamics.py: error: {why}", file=sys.stderr)
        return 2
    print("payloads: flex1 0.5 kg and 0.005 kg m^2 (ours); flex2 M_l = "
          "0.251 kg, J_l = 0.11e-4 kg m^2 (thesis)")
    print(f"{'plant':6} {'payload':8} {'modes':>5} {'alpha* undamped':>16} "
          f"{'alpha* damped':>14}")
    for plant in ("flex1", "flex2"):
        for payload in (False, True):
            for n in range(1, 6):
                m = models(plant, payload, n)
                print(f"{plant:6} {str(payload):8} {n:5d} "
                      f"{alpha_star(m, damped=False):16.4f} "
                      f"{alpha_star(m, damped=True):14.4f}")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    alphas = np.linspace(0.0, 1.2, 481)
    for ax, plant in zip(axes, ("flex1", "flex2"), strict=True):
        m = models(plant, plant == "flex2", 2)
        eig = np.array([np.sort(zero_dynamics_eigenvalues(m, a).real)
                        for a in alphas])
        ax.plot(alphas, eig, color="C0", lw=1)
        a_star = alpha_star(m)
        ax.axvline(a_star, color="C3", ls="--",
                   label=f"alpha* = {a_star:.4f}")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylim(-20, 20)
        ax.set_xlabel("alpha")
        ax.set_ylabel("Re(eigenvalue of A(alpha)) [1/s]")
        payload = ("flex1 without payload" if plant == "flex1" else
                   "flex2 with M_l = 0.251 kg, J_l = 1.1e-5 kg m^2")
        ax.set_title(f"{payload}\n2 modes, thesis damping: zero dynamics",
                     fontsize=10)
        ax.grid(True)
        ax.legend()
    fig.tight_layout()
    fig.savefig(out / "zero_dynamics.png", dpi=110)  # one file, replaced
    print(f"wrote {out / 'zero_dynamics.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

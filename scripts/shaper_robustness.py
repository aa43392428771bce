#!/usr/bin/env python3
"""Input shaping on flex1 under the hub PD (the flex1_shaping_pd
scenario): the tip's vibration with and without ZV, ZVD and EI shapers,
and each shaper's robustness curve, the residual vibration of the closed
loop's first flexible mode against the error of the design frequency,
measured on the loop beside Singer and Seering's formula.

    python scripts/shaper_robustness.py [--out DIR]
"""

import argparse
import json
from pathlib import Path
import sys

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0].replace("\n", " "))
    ap.add_argument("--out", metavar="DIR", default="results/shaping",
                    help="folder for robustness.json and the figures "
                    "(default results/shaping)")
    args = ap.parse_args(argv)
    out = Path(args.out)

    from drake_flex.analysis.shaping_study import modal_probe, robustness
    from drake_flex.app.run_folder import open_folder
    from drake_flex.run import run
    from drake_flex.scenario import load_scenario
    from drake_flex.scenario.catalog import resolve
    from drake_flex.scenario.overrides import set_value

    try:
        writer = open_folder(out, "shaper_robustness")
    except ValueError as err:
        print(f"shaper_robustness.py: error: {err}", file=sys.stderr)
        return 2
    scenario = load_scenario(str(resolve("flex1_shaping_pd")))
    probe = modal_probe(scenario)
    curves = robustness(probe)
    print(f"flex1 + pd, first flexible mode of the closed loop: omega = "
          f"{probe.omega:.2f} rad/s, zeta = {probe.zeta:.4f}")
    print("residual vibration / unshaped (same time), design = omega / "
          "(1 + error): measured | formula")
    print(f"{'error':>7} " + " ".join(f"{k:>17}" for k in curves))
    for i, e in enumerate(curves["zv"]["errors"]):
        cells = [f"{c['measured'][i]:8.4f} |{c['formula'][i]:7.4f}"
                 for c in curves.values()]
        print(f"{e:+7.2f} " + " ".join(f"{c:>17}" for c in cells))
    runs = {}
    for kind in ("none", "zv", "zvd", "ei"):
        result = run(set_value(scenario, "reference.shaper.kind", kind))
        t, x = result.signals["state"]
        model = result.built.plant.model
        w = model.link.phi_tip @ x[model.n_u:model.n_q] / model.link.length
        runs[kind] = (t, w, result.metrics["residual_vibration"])
    print("residual_vibration (metrics.json) [rad]: " + ", ".join(
        f"{k} {v[2]:.3g}" for k, v in runs.items()))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with writer as tmp:
        (tmp / "robustness.json").write_text(json.dumps(
            {"omega": probe.omega, "zeta": probe.zeta, "curves": curves,
             "residual_vibration": {k: v[2] for k, v in runs.items()}},
            indent=2) + "\n")
        fig, ax = plt.subplots(figsize=(7, 4))
        dense = np.linspace(-0.3, 0.3, 121)
        from drake_flex.analysis.shaping_study import same_time_ratio

        for i, (kind, c) in enumerate(curves.items()):
            ax.plot(dense, [same_time_ratio(kind, probe.omega / (1 + e),
                                            probe.omega, probe.zeta)
                            for e in dense], color=f"C{i}",
                    label=f"{kind}: formula")
            ax.plot(c["errors"], c["measured"], "o", color=f"C{i}",
                    label=f"{kind}: measured on the loop")
        ax.set(xlabel="(omega - design) / design",
               ylabel="residual vibration / unshaped",
               title="flex1 + pd: shaper robustness")
        ax.grid(True)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(tmp / "robustness.png", dpi=110)
        plt.close(fig)
        fig, ax = plt.subplots(figsize=(7, 4))
        for kind, (t, w, _) in runs.items():
            keep = t <= 0.5
            ax.plot(t[keep], 1e3 * w[keep], label=kind)
        ax.set(xlabel="time [s]", ylabel="w(l) / l [mrad]",
               title="flex1_shaping_pd: the tip's deflection")
        ax.grid(True)
        ax.legend()
        fig.tight_layout()
        fig.savefig(tmp / "tip_vibration.png", dpi=110)
        plt.close(fig)
    print(f"wrote {out}/robustness.json, robustness.png, tip_vibration.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Linear analysis of a flexible arm: natural frequencies against the
configuration and the payload, mode shapes, the transmission zeros over
alpha and alpha*, the open-loop Bode plots, and every shipped law's input
sensitivity with its margins.

    python scripts/analyze.py --plant flex2 [--n-modes N] [--out DIR]
"""

import argparse
import json
from pathlib import Path
import sys

import numpy as np

from drake_flex import kinds


def _table(result: dict) -> str:
    lines = [f"{result['plant']}, {result['n_modes']} modes: natural "
             "frequencies [rad/s]",
             f"{'q [rad]':>16} {'payload [kg]':>12}  hub free | hub clamped"]
    for row in result["frequencies"]:
        q = ", ".join(f"{v:.3f}" for v in row["q"])
        free = " ".join(f"{f:8.2f}" for f in row["free"])
        clamped = " ".join(f"{f:8.2f}" for f in row["clamped"])
        lines.append(f"{q:>16} {row['payload_mass']:12.3f}  {free} | "
                     f"{clamped}")
    lines.append(f"alpha* from the transmission zeros (every flexible "
                 f"link's alpha together): "
                 f"{result['alpha_star_zeros']:.4f} (zero dynamics: "
                 f"{result['alpha_star_zero_dynamics']:.4f}); the arm's "
                 f"alpha = {result['alpha']:g}")
    if result["alpha_star_per_link"]:
        lines.append("alpha* of one link's output, the others at the arm's "
                     "alpha: " + ", ".join(
                         f"link {j} {a:.4f}" for j, a in
                         result["alpha_star_per_link"].items()))
    lines.append("input sensitivity, loop at a time (per joint): gain "
                 "margin, phase margin [deg], peak |S|")
    for name, data in result["laws"].items():
        if "refused" in data:
            lines.append(f"  {name:>8}: not linearised: {data['refused']}")
            continue
        cells = [f"GM {g:.3g}, PM {p:.3g}, Ms {m:.3g}" for g, p, m in zip(
            data["gain_margin"], data["phase_margin_deg"],
            data["peak_sensitivity"], strict=True)]
        lines.append(f"  {name:>8}: " + "; ".join(cells))
    return "\n".join(lines)


def _numbers(result: dict) -> dict:
    """The JSON of the result: its numbers, without the figures' arrays."""
    def clean(value):
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items()
                    if not k.startswith("_") and k not in ("S", "T")}
        if isinstance(value, float) and not np.isfinite(value):
            return None if np.isnan(value) else str(value)
        if isinstance(value, list):
            return [clean(v) for v in value]
        return value
    return clean(result)


def main(argv=None) -> int:
    flexible = [k.name for k in kinds.plants().values() if k.flexible]
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0].replace("\n", " "))
    default = "flex2" if "flex2" in flexible else flexible[-1]
    ap.add_argument("--plant", choices=flexible, default=default,
                    help=f"the arm (default {default})")
    ap.add_argument("--n-modes", type=int, metavar="N",
                    help="assumed modes of the flexible link (default: "
                    "the arm's)")
    ap.add_argument("--out", metavar="DIR", help="folder for analysis.json "
                    "and the figures (default results/analysis_PLANT)")
    args = ap.parse_args(argv)
    out = Path(args.out or f"results/analysis_{args.plant}")
    name = f"analysis_{args.plant}"

    from drake_flex.analysis.figures import FIGURES
    from drake_flex.analysis.study import study
    from drake_flex.app.run_folder import open_folder
    from drake_flex.base.errors import first_line

    try:
        writer = open_folder(out, name)
        result = study(args.plant, args.n_modes)
    except ValueError as err:
        print(f"analyze.py: error: {first_line(err)}", file=sys.stderr)
        return 2
    print(_table(result))
    import matplotlib.pyplot as plt

    with writer as tmp:
        (tmp / "analysis.json").write_text(
            json.dumps(_numbers(result), indent=2) + "\n")
        for figure, make in FIGURES.items():
            fig = make(result)
            fig.savefig(tmp / f"{figure}.png", dpi=110)
            plt.close(fig)
    print(f"wrote {out}/analysis.json and {', '.join(FIGURES)} (.png)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
